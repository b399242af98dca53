netpen_add_library(mapping
  SOURCES
  DEPS netpen::vision netpen::io Ceres::ceres)
