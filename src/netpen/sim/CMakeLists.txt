netpen_add_library(sim
  SOURCES
  DEPS netpen::model netpen::vision netpen::io)
