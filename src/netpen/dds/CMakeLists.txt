# dds: ROS 2 topics on the wire over Cyclone DDS 0.10 (the middleware of rmw_cyclonedds_cpp), carrying
# ros2msg's own CDR bytes through a raw serialised-data sertype (one encoder for MCAP and DDS).
# Onboard-side: links ros2msg and core only.
netpen_add_library(dds
  SOURCES names.cpp raw_type.cpp participant.cpp endpoint.cpp
  DEPS netpen::ros2msg netpen::core CycloneDDS::ddsc)
