add_executable(netpen
  main.cpp cmd_plant.cpp cmd_render.cpp cmd_detect.cpp cmd_inspect.cpp cmd_survey.cpp cmd_map.cpp cmd_tagslam.cpp cmd_plan.cpp cmd_run.cpp
  cmd_experiment.cpp cmd_ekf_study.cpp cmd_replay.cpp cmd_mavlink.cpp cmd_score_flight.cpp cmd_vehicle.cpp cmd_dvl.cpp
  cmd_sim_vehicle.cpp cmd_campaign.cpp signals.cpp run_support.cpp)
target_sources(netpen PRIVATE cmd_ros2_localize.cpp)
target_sources(netpen PRIVATE cmd_camera.cpp)
target_sources(netpen PRIVATE cmd_bag_info.cpp)
target_sources(netpen PRIVATE cmd_report.cpp)
target_link_libraries(netpen PRIVATE netpen::tagslam netpen::simvehicle netpen::mission netpen::replay netpen::mavlink netpen::net
  netpen::video netpen::dvl netpen::vehicle netpen::campaign netpen::findings netpen::io netpen::bag netpen::inspect CLI11::CLI11 netpen_options)
# The source's `git describe` when CMake configured the build (recorded in a campaign's campaign.yaml;
# empty outside a git checkout). It is not refreshed by a rebuild without a re-configure.
execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE NETPEN_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set_source_files_properties(cmd_campaign.cpp PROPERTIES COMPILE_DEFINITIONS NETPEN_GIT_DESCRIBE="${NETPEN_GIT_DESCRIBE}")
target_compile_definitions(netpen PRIVATE NETPEN_VERSION="${PROJECT_VERSION}"
  NETPEN_CONFIG_DIR="${NETPEN_CONFIG_DIR}")
set_target_properties(netpen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
