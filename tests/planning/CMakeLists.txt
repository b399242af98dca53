netpen_add_test(test_planning
  SOURCES test_offset_path.cpp test_trajectory.cpp test_mission_params.cpp test_mission.cpp
  DEPS netpen::planning netpen::io)
target_compile_definitions(test_planning PRIVATE NETPEN_PLANNING_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
