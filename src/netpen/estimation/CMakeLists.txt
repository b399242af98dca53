# estimation: the error-state EKF (IMU, depth, DVL, rig pose). Onboard: never depends on sim.
netpen_add_library(estimation
  SOURCES ekf.cpp ekf_params.cpp consistency.cpp
  DEPS netpen::core netpen::io)
