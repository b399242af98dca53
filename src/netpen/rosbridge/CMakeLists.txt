# rosbridge: netpen's messages as ROS 2 messages (NED/FRD -> ENU/FLU through core/frames.hpp, REP-105
# frames, the continuous odom frame), built once per run (RosRunLog) and written to run.mcap (the
# logger `netpen run`, `survey` and `replay` write) or published over DDS (`--ros2`, dds_sink.hpp).
# RosLocalizer (ros_localizer.hpp) runs the onboard stack on ROS sensor messages (`netpen ros2-localize`,
# `netpen replay --bag`). Onboard-side: it links the onboard stack's types and never sim (truth is given
# to it by mission as plain poses).
netpen_add_library(rosbridge
  SOURCES conversions.cpp run_log.cpp dds_sink.cpp ros_localizer.cpp
  DEPS netpen::onboard netpen::bag netpen::ros2msg netpen::mcap netpen::dds netpen::io)
