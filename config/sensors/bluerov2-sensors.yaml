# Navigation sensors of the simulated BlueROV2 (a scenario embeds this map as its `sensors:` section).
# Keys are documented in docs/simulator.md. Frames: body FRD; mount poses are X_B_sensor. A world file's
# `sensors:` states no mounts (its installation file does); this file exercises sim::parse_sensor_params.
imu:                               # Pixhawk-class MEMS IMU (ICM-20602-like figures)
  rate_hz: 200
  gyro_noise_density: 1.7e-4       # rad/s/sqrt(Hz)
  gyro_bias_random_walk: 2.0e-5    # rad/s^2/sqrt(Hz)
  accel_noise_density: 2.0e-3      # m/s^2/sqrt(Hz)
  accel_bias_random_walk: 3.0e-4   # m/s^3/sqrt(Hz)
  gyro_bias_initial_rad_s: [0.002, -0.001, 0.0015]
  accel_bias_initial_m_s2: [0.02, -0.01, 0.03]
  T_body_imu: {position_m: [0.0, 0.0, -0.05], rpy_deg: [0, 0, 0]}
depth:                             # Blue Robotics Bar30 (MS5837-30BA): 0.2 mbar resolution ~ 2 mm
  rate_hz: 50
  noise_m: 0.003
  bias_m: 0.0
  resolution_m: 0.002
  position_m: [-0.15, 0.0, 0.0]
dvl:                               # Water Linked DVL A50-like, looking down
  enabled: true
  rate_hz: 8
  noise_m_s: 0.005
  min_range_m: 0.05
  max_range_m: 50.0
  T_body_dvl: {position_m: [-0.1, 0.0, 0.1], rpy_deg: [0, 0, 0]}
