# io: YAML validation, CSV, atomic files, plots, progress. Depends only on core.
netpen_add_library(io
  SOURCES yaml_node.cpp atomic_file.cpp csv.cpp plot.cpp progress.cpp world_io.cpp config_paths.cpp tum.cpp installation.cpp atomic_stream.cpp
  DEPS netpen::core yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(netpen_io PRIVATE NETPEN_CONFIG_DIR="${NETPEN_CONFIG_DIR}")
