netpen_add_library(estimation
  SOURCES
  DEPS netpen::core netpen::io)
