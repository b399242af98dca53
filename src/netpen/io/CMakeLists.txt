# io: YAML validation, CSV, atomic files, plots, progress. Depends only on core.
netpen_add_library(io
  SOURCES yaml_node.cpp atomic_file.cpp csv.cpp plot.cpp progress.cpp
  DEPS netpen::core yaml-cpp nlohmann_json::nlohmann_json)
