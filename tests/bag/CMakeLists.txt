find_package(BZip2 REQUIRED)
netpen_add_test(test_bag SOURCES test_ros1.cpp test_mcap_source.cpp test_map_cli.cpp test_approximate_sync.cpp
  DEPS netpen::bag netpen::vision netpen::mapping BZip2::BZip2 yaml-cpp)
# Runs the real `netpen bag-info` and `netpen detect`.
add_dependencies(test_bag netpen)
# netpen's decode of every message against python3-rosbag's (skipped, exit 77, without python3-rosbag).
add_executable(bag_dump bag_dump.cpp)
target_link_libraries(bag_dump PRIVATE netpen::bag nlohmann_json::nlohmann_json netpen_options)
add_test(NAME bag.compare_rosbag
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_rosbag.py $<TARGET_FILE:bag_dump>
          ${NETPEN_SOURCE_DIR}/../shared/testdata/tagslam ${CMAKE_CURRENT_BINARY_DIR}/compare_rosbag)
set_tests_properties(bag.compare_rosbag PROPERTIES SKIP_RETURN_CODE 77)
# netpen replay --bag on a rendered trajectory (tests/common/rendered_stream.hpp renders with the
# simulator, so this test links mission; the ROS 1 copy needs python3-rosbag, else that case skips).
netpen_add_test(test_replay_bag SOURCES test_replay_bag.cpp DEPS netpen::bag netpen::mission netpen::mcap BZip2::BZip2
  DEFINITIONS NETPEN_TO_ROS1_BAG="${CMAKE_CURRENT_SOURCE_DIR}/to_ros1_bag.py")
add_dependencies(test_replay_bag netpen)
