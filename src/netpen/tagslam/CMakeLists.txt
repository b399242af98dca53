# tagslam: TagSLAM projects (tagslam.yaml, cameras.yaml, camera_poses.yaml) read as TagSLAM reads
# them, built with netpen's map builder, and written as TagSLAM writes (poses.yaml, camera_poses.yaml,
# the rig trajectory); the comparison with TagSLAM's regression results. Onboard-side: depends on
# mapping, bag, vision, io and core, never on sim (docs/tagslam.md).
find_package(BZip2 REQUIRED)
netpen_add_library(tagslam
  SOURCES project.cpp run.cpp output.cpp compare.cpp
  DEPS netpen::mapping netpen::bag netpen::vision netpen::io netpen::core BZip2::BZip2)
