# planning: net boundary, Clipper offset path, reference trajectory, geofence, mission FSM.
# Onboard: never depends on sim/ and never sees ground truth.
netpen_add_library(planning
  SOURCES net_boundary.cpp offset_path.cpp trajectory.cpp geofence.cpp mission_params.cpp mission.cpp
  DEPS netpen::core netpen::io PkgConfig::POLYCLIPPING)
