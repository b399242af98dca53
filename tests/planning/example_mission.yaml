# Example `mission:` section (tank-loop style). Every key is documented in docs/planning.md.
mission:
  mode: loop                 # loop | line
  standoff_m: 0.5
  speed_m_s: 0.1
  sway: right                # right | left
  depths_m: [0.2, 0.4]
  laps_per_layer: 1
  start_edge: 0
  start_fraction: 0.3
  end_fraction: 1.0
  corner_mode: stop_rotate   # stop_rotate | blend
  blend_radius_m: 0.2
  reflex_join: round         # round | miter
  max_accel_m_s2: 0.05
  max_yaw_rate_rad_s: 0.2
  max_yaw_accel_rad_s2: 0.2
  transit_speed_m_s: 0.2
  vertical_speed_m_s: 0.1
  surface_depth_m: 0.0
  return_to_launch: true
  arrival_position_tolerance_m: 0.15
  arrival_yaw_tolerance_rad: 0.15
  arrival_timeout_s: 120
  hold_ramp_s: 2.0
  auto_start: true
  localization:
    max_pose_age_s: 1.0
    max_position_cov_trace_m2: 0.05
    resume_position_cov_trace_m2: 0.02
    resume_after_s: 1.0
    abort_after_lost_s: 30
    wait_timeout_s: 120
  saturation:
    threshold_fraction: 0.5
    abort_after_s: 10
  geofence:
    min_net_distance_m: 0.3
    min_wall_distance_m: 0.3
    max_depth_m: 0.55
