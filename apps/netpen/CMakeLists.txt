add_executable(netpen
  main.cpp cmd_plant.cpp cmd_render.cpp cmd_detect.cpp cmd_survey.cpp cmd_map.cpp cmd_plan.cpp cmd_run.cpp
  cmd_experiment.cpp cmd_ekf_study.cpp cmd_replay.cpp cmd_mavlink.cpp cmd_score_flight.cpp cmd_vehicle.cpp cmd_dvl.cpp
  cmd_sim_vehicle.cpp signals.cpp run_support.cpp)
target_sources(netpen PRIVATE cmd_camera.cpp)
target_sources(netpen PRIVATE cmd_bag_info.cpp)
target_link_libraries(netpen PRIVATE netpen::simvehicle netpen::mission netpen::replay netpen::mavlink netpen::net
  netpen::video netpen::dvl netpen::vehicle netpen::io netpen::bag CLI11::CLI11 netpen_options)
target_compile_definitions(netpen PRIVATE NETPEN_VERSION="${PROJECT_VERSION}"
  NETPEN_CONFIG_DIR="${NETPEN_CONFIG_DIR}")
set_target_properties(netpen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
