# sea-cage: a real-scale net pen (the SINTEF SOLAQUA site, NOTES.md): a 50 m diameter cage,
# polygonised with a 5 cm chord error, net from the surface to 15 m. The vehicle follows the net at
# a 1.0 m stand-off at 0.15 m/s on layers at 2 m and 5 m, under a Gauss-Markov current around
# 0.1 m/s. Tags are sparse (one every 3 m on each layer), so between tags the EKF dead-reckons on
# the IMU and the DVL (bottom lock on the seabed at 30 m).
name: sea-cage
description: Real-scale 50 m cage, 1 m stand-off, layers at 2 m and 5 m, 0.1 m/s current, sparse tags, DVL.
seed: 7
duration_s: 3000              # the two-layer mission plans ~2775 s (one lap ~1370 s with the corner turns)

vehicle: ../vehicles/bluerov2.yaml
camera: ../cameras/sim-640x480.yaml
controller: ../controllers/nfc-dob.yaml
estimator: ../estimators/ekf.yaml
localizer: ../mapping/localizer.yaml
map_builder: ../mapping/map-builder.yaml
map_reference_tag: {id: 0}

world:
  net:
    circle: {centre_m: [0.0, 0.0], radius_m: 25.0, max_chord_error_m: 0.05}
    top_depth_m: 0.0
    bottom_depth_m: 15.0
  net_appearance: {mesh_size_m: 0.0275, twine_diameter_m: 0.003, reflectance: 0.5}
  seabed_depth_m: 30.0
  tag_grids:
    - {on: net, first_id: 0, size_m: 0.16, spacing_m: 3.0, depths_m: [2.0, 5.0], facing: inward, offset_m: 0.01}

plant: {rate_hz: 1000, thruster_dynamics: true}

current:
  mean_speed_m_s: 0.10
  speed_stddev_m_s: 0.03
  speed_time_constant_s: 120.0
  mean_direction_deg: 60.0
  direction_stddev_deg: 20.0
  direction_time_constant_s: 300.0

disturbances:
  tether: {enabled: true, mean_force_N: [0.0, 0.0], stddev_N: 1.0, time_constant_s: 60.0, attach_m: [-0.2, 0.0, -0.05]}

sensors:
  imu:                      # Pixhawk-class MEMS IMU (config/sensors/bluerov2-sensors.yaml figures)
    rate_hz: 200
    gyro_noise_density: 1.7e-4
    gyro_bias_random_walk: 2.0e-5
    accel_noise_density: 2.0e-3
    accel_bias_random_walk: 3.0e-4
    gyro_bias_initial_rad_s: [0.002, -0.001, 0.0015]
    accel_bias_initial_m_s2: [0.02, -0.01, 0.03]
  depth: {rate_hz: 50, noise_m: 0.003, resolution_m: 0.0002}
  dvl: {enabled: true, rate_hz: 8, noise_m_s: 0.005, min_range_m: 0.05, max_range_m: 50.0}

camera_sim:
  rate_hz: 20
  latency_s: 0.07
  processing_delay_s: 0.03
  water: {type: coastal, backscatter: 0.08}
  lighting: {ambient: 0.7, lamp_power: 0.6, lamp_beam_sigma_deg: 35}
  blur: {defocus_sigma_px: 0.5, forward_scatter_sigma_px: 2.0, forward_scatter_per_m: 0.1, exposure_s: 0.01}
  sensor: {vignetting_exponent: 2.0, gain_e_per_dn: 4.0, read_noise_dn: 2.0}

# AprilTag front end (docs/vision-frontend.md). A camera stream, so region-of-interest tracking:
# search around last frame's tags, the whole frame every 10 frames or as soon as a tag is lost.
detector:
  family: tag36h11
  decimate: 2.0
  sigma: 0.0
  refine_edges: true
  threads: 1
  roi_tracking: {enabled: true, full_frame_every: 10, margin_px: 4.0, margin_tag_fraction: 0.05, max_motion_px: 8.0}
  # Re-fit each tag edge to sub-pixel intensity profiles: removes libapriltag 3.3's -0.125 px
  # refine_edges bias, which shrinks every tag and so the whole map (tank-loop survey: map scale
  # 0.9974 -> 0.9998, position RMS on tag 4 12.2 -> 4.9 mm). Costs ~0.5 ms per frame.
  subpixel_refine: true

mission:
  mode: loop
  standoff_m: 1.0
  speed_m_s: 0.15
  sway: right
  depths_m: [2.0, 5.0]
  laps_per_layer: 1
  start_edge: 0
  start_fraction: 0.0
  corner_mode: blend
  blend_radius_m: 0.5
  transit_speed_m_s: 0.3
  vertical_speed_m_s: 0.2
  return_to_launch: false
  arrival_timeout_s: 300
  # Tags are 3.1 m apart, so at a layer change (a 3 m descent at a panel's end) no tag is in view
  # for ~30 s; the DVL and IMU carry the estimate meanwhile, and the EKF's position covariance
  # (max_position_cov_trace_m2, default 0.05 m^2) is the guard that matters, not the pose age.
  localization: {max_pose_age_s: 90.0, abort_after_lost_s: 120.0}
  geofence: {min_net_distance_m: 0.5}

rates: {control_hz: 50}

initial_state: {position_m: [22.0, 0.0, 0.3], yaw_deg: 0}

survey:
  standoffs_m: [1.0]
  depths_m: [2.0, 5.0]
  speed_m_s: 0.3
  yaw_sweep_deg: 10
  yaw_sweep_period_s: 20
