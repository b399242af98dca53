# vision: camera model, AprilTag detector wrapper, per-tag pose. Onboard: never depends on sim.
netpen_add_library(vision
  SOURCES camera_model.cpp tag_detector.cpp tag_pose.cpp internal/pose_refine.cpp
  DEPS netpen::core netpen::io ${OpenCV_LIBS} apriltag::apriltag apriltag::apriltag-utils)
