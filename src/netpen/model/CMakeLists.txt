# model: 4-DoF (paper) and 6-DoF (Fossen) vehicle models, T200 thruster, thrust allocation, vehicle YAML.
netpen_add_library(model
  SOURCES rov4dof.cpp rigid_body6dof.cpp t200.cpp thruster_allocation.cpp vehicle_params.cpp
  DEPS netpen::core netpen::io)
