netpen_add_library(control
  SOURCES
  DEPS netpen::model netpen::io)
