# tank-loop: the tank of tank-line, but a full lap of the inward offset of the net polygon with the
# paper's corner handling (stop, rotate in place, continue), at two depth layers.
# (The comment below describes the shared tank.)
# A 2.59 x 1.70 x 0.61 m tank (world NED origin at a top corner: x along the long side, y across,
# z down from the surface). A net lines the walls; AprilTags (tag36h11, 8 cm) are mounted on it in
# two rows. The vehicle makes one straight net-facing pass along the long wall at y = 0.05 m,
# 0.5 m off the net, at mid-depth, at 0.1 m/s along body y (sway), then returns and surfaces.
#
# Everything a real tank adds to a calm simulation is on (docs/paper-reproduction.md): tether drag as
# a slowly varying force, a weak slosh current, the T200 deadband and spin-up lag, ~100 ms camera
# latency, the vehicle's net buoyancy (vehicle file), and every sensor's noise.
name: tank-loop
description: A full lap of the inward offset of the tank net, corner turns in place, at two depths.
seed: 1
duration_s: 240

vehicle: ../vehicles/bluerov2.yaml
camera: ../cameras/sim-640x480.yaml
controller: ../controllers/nfc-paper.yaml
estimator: ../estimators/ekf.yaml
localizer: ../mapping/localizer.yaml
map_builder: ../mapping/map-builder.yaml
map_reference_tag: {id: 4}   # upper row, 0.15 m from the middle of the first long net edge: faced head-on, the best-observed gauge

world:
  tank: {length_m: 2.59, width_m: 1.70, depth_m: 0.61}
  net:
    polygon_m: [[0.05, 0.05], [2.54, 0.05], [2.54, 1.65], [0.05, 1.65]]
    top_depth_m: 0.0
    bottom_depth_m: 0.61
  net_appearance: {mesh_size_m: 0.0275, twine_diameter_m: 0.002, reflectance: 0.55}
  tag_grids:
    - {on: net, first_id: 0, size_m: 0.08, spacing_m: 0.3, depths_m: [0.17, 0.43], facing: inward, offset_m: 0.005}

plant: {rate_hz: 1000, thruster_dynamics: true}

# A tank has no steady current; the slosh below is its only water motion.
current: {mean_speed_m_s: 0.0}

disturbances:
  # The tether pulls toward its entry point, slowly varying (Gauss-Markov, 30 s).
  tether: {enabled: true, mean_force_N: [-0.6, 0.4], stddev_N: 0.5, time_constant_s: 30.0, attach_m: [-0.2, 0.0, -0.05]}
  # Weak slosh: the tank's seiche after the vehicle's own motion and the pump.
  slosh: {enabled: true, amplitude_m_s: 0.01, period_s: 6.5, direction_deg: 90.0, phase_deg: 0.0}

sensors:
  imu:                      # Pixhawk-class MEMS IMU (config/sensors/bluerov2-sensors.yaml figures)
    rate_hz: 200
    gyro_noise_density: 1.7e-4
    gyro_bias_random_walk: 2.0e-5
    accel_noise_density: 2.0e-3
    accel_bias_random_walk: 3.0e-4
    gyro_bias_initial_rad_s: [0.002, -0.001, 0.0015]
    accel_bias_initial_m_s2: [0.02, -0.01, 0.03]
  depth: {rate_hz: 50, noise_m: 0.002, resolution_m: 0.0002}
  dvl: {enabled: false, rate_hz: 8, noise_m_s: 0.005, max_range_m: 50.0}

camera_sim:
  rate_hz: 20
  latency_s: 0.07
  processing_delay_s: 0.03
  water: {type: clear, backscatter: 0.03}
  lighting: {ambient: 0.8, lamp_power: 0.05, lamp_beam_sigma_deg: 35}
  blur: {defocus_sigma_px: 0.4, exposure_s: 0.01}
  sensor: {vignetting_exponent: 2.0, gain_e_per_dn: 4.0, read_noise_dn: 1.5}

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
  # Clear tank water: the net mesh's local contrast is ~36 grey levels, the tags' ~180, so regions
  # below 60 are left out of the quad search (config/detectors/fast.yaml). On tank-line this halves
  # the detector's time with the same detections; in turbid water lower it (harbour: 30-40).
  quad: {min_white_black_diff: 60}

mission:
  mode: loop
  standoff_m: 0.5
  speed_m_s: 0.1
  sway: right
  depths_m: [0.22, 0.38]
  laps_per_layer: 1
  start_edge: 0
  start_fraction: 0.0
  corner_mode: stop_rotate
  return_to_launch: true
  geofence: {min_net_distance_m: 0.3, min_wall_distance_m: 0.25}
  # The paper's stiff NFC saturates the thrusters on estimate noise much of the time
  # (docs/control.md); the experiment measures that rather than aborting it after 10 s.
  saturation: {threshold_fraction: 0.5, abort_after_s: 120.0}

# The paper's NFC depth gains are unstable when sampled at 50 Hz (k2 * dt = -6; docs/control.md),
# so the tank runs mission and control at the EKF's 200 Hz output rate.
rates: {control_hz: 200}

initial_state: {position_m: [1.30, 0.85, 0.10], yaw_deg: -90}

survey:
  standoffs_m: [0.5]
  depths_m: [0.22, 0.38]
  speed_m_s: 0.15
  yaw_sweep_deg: 15
  yaw_sweep_period_s: 10
