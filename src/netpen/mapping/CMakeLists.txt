# mapping: tag map + TagSLAM-compatible YAML, survey recordings, Ceres map builder, localizer.
# Onboard: depends on vision and io, never on sim.
netpen_add_library(mapping
  SOURCES tag_map.cpp recording.cpp detail.cpp localizer.cpp map_builder.cpp
  DEPS netpen::vision netpen::io Ceres::ceres)
