# rosbridge: netpen's messages as ROS 2 messages (NED/FRD -> ENU/FLU through core/frames.hpp, REP-105
# frames, the continuous odom frame) and the run.mcap logger that `netpen run`, `survey` and `replay`
# write. Onboard-side: it links the onboard stack's types and never sim (truth is given to it by
# mission as plain poses).
netpen_add_library(rosbridge
  SOURCES conversions.cpp run_log.cpp
  DEPS netpen::onboard netpen::ros2msg netpen::mcap netpen::io)
