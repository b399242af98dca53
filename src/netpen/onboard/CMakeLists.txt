# onboard: the navigation stack (vision front end + navigator: EKF, mission FSM, controller,
# allocation) and its profile (what the vehicle believes). Never depends on sim: the include views
# (top-level CMakeLists.txt) make a sim/ header unreachable from here.
netpen_add_library(onboard
  SOURCES profile.cpp scenario_profile.cpp navigation_stack.cpp sensor_health.cpp step_log.cpp inspection_stage.cpp
  DEPS netpen::vision netpen::inspect netpen::findings netpen::mapping netpen::estimation netpen::planning netpen::control netpen::model netpen::io)
