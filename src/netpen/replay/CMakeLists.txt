# replay: runs onboard::NavigationStack on a recorded sensor log, or on a ROS bag's camera, IMU and
# pressure topics (bag_replay.hpp, through rosbridge::RosLocalizer). A runner with file I/O, like the SIL
# runner, but it links the onboard stack only: never sim.
netpen_add_library(replay
  SOURCES replay.cpp bag_replay.cpp
  DEPS netpen::onboard netpen::rosbridge netpen::bag netpen::mapping netpen::io)
