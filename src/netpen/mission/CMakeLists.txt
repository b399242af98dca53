netpen_add_library(mission
  SOURCES
  DEPS netpen::sim netpen::mapping netpen::estimation netpen::planning netpen::control)
