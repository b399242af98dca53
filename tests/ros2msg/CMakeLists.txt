netpen_add_test(test_ros2msg SOURCES test_cdr.cpp test_real_bags.cpp test_interop.cpp
  DEPS netpen::ros2msg netpen::mcap nlohmann_json::nlohmann_json
  DEFINITIONS NETPEN_INTEROP_DIR="${CMAKE_SOURCE_DIR}/tests/interop")
