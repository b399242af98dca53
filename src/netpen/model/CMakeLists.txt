netpen_add_library(model
  SOURCES
  DEPS netpen::core netpen::io)
