# ros2msg: ROS 2 message types as plain structs, their CDR (XCDR1) encoding and ros2msg schema text.
# Depends on nothing else of netpen.
netpen_add_library(ros2msg SOURCES cdr.cpp)
