netpen_add_library(planning
  SOURCES
  DEPS netpen::core netpen::io PkgConfig::POLYCLIPPING)
