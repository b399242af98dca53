# netpen EKF (estimation::Ekf), documented in the manner of robot_localization's ekf.yaml.
# Every key is required; unknown keys, NaN/inf and out-of-range values are rejected at load time
# with file:line: key: message. Frames: world W = NED ("map"), body B = FRD. Units are in the
# key names. docs/estimation.md explains the state, the models and the choices behind them.

# Local gravity; a resting IMU reads specific force (0, 0, -g) in FRD.
gravity_m_s2: 9.81

# State + measurement history used to fuse late messages at their own stamp (camera poses
# arrive 50-150 ms after capture). When a message older than the newest one arrives, the filter
# rolls back to the history entry just before it and re-applies everything after it
# (robot_localization's smooth_lagged_data / history_length). Messages older than the history
# are rejected and counted as too_old.
history_length_s: 0.5
# Ring-buffer size in entries (all sensors together); allocated once. At 200 Hz IMU + 50 Hz depth
# + 10 Hz DVL + 20 Hz camera, 0.5 s is 140 entries.
history_capacity: 400

# How the filter starts:
#   first_pose    - from the first rig pose (position, attitude and their covariance), at rest.
#                   Messages before it are counted as before_init. The SIL default: no truth.
#   initial_state - from `initial` below at the first message of any sensor.
#   explicit      - only when the caller calls Ekf::initialize(T_W_B, t).
init_mode: first_pose

# Initial state (used by initial_state mode, and by every mode for what a pose cannot give:
# velocity, rate, biases) and its standard deviations (the diagonal of the initial covariance;
# also the covariance a health reset restarts from).
initial:
  p_WB_m: [0.0, 0.0, 0.0]
  rpy_rad: [0.0, 0.0, 0.0]
  v_B_m_s: [0.0, 0.0, 0.0]
  gyro_bias_rad_s: [0.0, 0.0, 0.0]
  accel_bias_m_s2: [0.0, 0.0, 0.0]
  std:
    position_m: [0.5, 0.5, 0.5]
    attitude_rad: [0.2, 0.2, 0.2]
    velocity_m_s: [0.2, 0.2, 0.2]
    angular_rate_rad_s: [0.2, 0.2, 0.2]
    gyro_bias_rad_s: [0.01, 0.01, 0.01]
    accel_bias_m_s2: [0.1, 0.1, 0.1]

# Which rig poses may start the filter (init_mode first_pose). One tag's planar flip can put a
# pose ~1 rad off in yaw, and a filter started there rejects the correct poses that follow. A pose
# from at least min_tags tags starts the filter at once; poses from fewer start it only once
# consistent_poses of them in a row agree: each within position_tolerance_m and
# rotation_tolerance_rad (the whole rotation angle) of the one before, or within consistency_chi2
# (squared Mahalanobis distance against the sum of the two poses' covariances; 0 = off), at most
# max_gap_s later. The tolerances cover the motion between two frames (20 Hz at 0.2 m/s: 1 cm)
# plus the noise of a near tag; the covariance test covers a distant one (the sea cage's 16 cm
# tags seen from 3 m scatter by ~0.1 m and ~0.04 rad per frame, its localizer sigma ~0.15 m),
# while a planar flip, far outside its own covariance, still breaks the run. 22.46 is the 99.9 %
# point of chi-square with 6 degrees of freedom.
initialization:
  min_tags: 2
  consistent_poses: 5
  position_tolerance_m: 0.05
  rotation_tolerance_rad: 0.05
  consistency_chi2: 22.46
  max_gap_s: 0.5

# Reset to the rig pose after sustained rejection (as ArduPilot's EKF3 resets to external
# navigation after repeated innovation failures). Rig poses rejected by the Mahalanobis gate form a
# run while each is within position_tolerance_m and rotation_tolerance_rad of the one before and
# at most max_gap_s after it; an accepted rig pose ends the run, and a rejected one that does not
# continue it starts a new one. A run of min_rejected_poses poses spanning min_duration_s resets
# position and attitude to its last pose, with that pose's covariance (body velocity, rate and
# biases are kept). attitude: yaw takes only the yaw from the pose and keeps the filter's roll and
# pitch (gravity observes them, and the accelerometer bias was estimated with them), as EKF3 resets
# yaw and position only; full takes all three angles. Inconsistent rejections (a flip that comes and goes, a spoofed tag among good
# ones) never form such a run. Counted in stats (pose_resets, last_pose_reset_stamp) and
# summary.json (ekf.pose_resets, ekf.last_pose_reset_s).
pose_reset:
  enabled: true
  attitude: yaw
  min_rejected_poses: 20
  min_duration_s: 1.0
  position_tolerance_m: 0.1
  rotation_tolerance_rad: 0.1
  max_gap_s: 0.5

# Covariance update after a correction: symmetric (P - K S K^T, then symmetrised; cheapest) or
# joseph ((I-KH) P (I-KH)^T + K R K^T; robust to a suboptimal gain, ~2x the cost).
covariance_update: symmetric

# A stamp older than the newest by more than this restarts the filter (e.g. a simulator or log
# replay restarted its clock). 0 = off: such stamps are only rejected as too_old.
# Must be longer than history_length_s.
reset_on_time_jump_s: 5.0

# Filter health. Every step checks the state and covariance for NaN/inf and a non-positive
# diagonal. The full positive-definiteness test of the covariance (a Cholesky factorisation,
# ~1/3 of a fusion step's cost) runs at most once per this period; 0 = every step. A failed
# check resets the filter (stats: resets, events).
health_check_period_s: 0.05

# Strapdown IMU: drives the prediction (it is an input, not a measurement, so it has no mask).
imu:
  enabled: true
  # The IMU's mount (T_body_imu) comes from the onboard profile's installation file.
  # Continuous-time white-noise densities and bias random walks (datasheet / Allan variance).
  gyro_noise_density_rad_s_sqrt_hz: 2.0e-4
  accel_noise_density_m_s2_sqrt_hz: 2.0e-3
  gyro_bias_random_walk_rad_s2_sqrt_hz: 2.0e-5
  accel_bias_random_walk_m_s3_sqrt_hz: 2.0e-4
  # Samples above these magnitudes are rejected as invalid (saturation or a broken sensor).
  max_gyro_rad_s: 35.0
  max_accel_m_s2: 160.0
  # Longer gaps between samples are bridged with the constant-velocity model and reported.
  max_gap_s: 0.1

# Roll and pitch from the accelerometer while the vehicle is quiet (robot_localization's
# imu0_remove_gravitational_acceleration, inverted: gravity used as a measurement). Updates
# roll, pitch and the accelerometer bias; never yaw.
gravity_alignment:
  enabled: true
  # The raw readings are averaged over windows of update_period_s; a window is quiet when the
  # bias-corrected means satisfy | |f| - g | < accel_tolerance and |w| < gyro_tolerance. After
  # quiet_duration_s of quiet windows, each further quiet window's mean specific force is one
  # correction.
  accel_tolerance_m_s2: 0.05
  gyro_tolerance_rad_s: 0.02
  quiet_duration_s: 0.5
  update_period_s: 0.1
  noise_std_m_s2: 0.05         # per axis, of the window mean; covers small unmodelled accelerations
  rejection_threshold: 5.0     # Mahalanobis distance

# Pressure depth sensor: updates z (and, through the lever arm, roll/pitch slightly).
depth:
  enabled: true
  # The sensor's position in the body frame (lever_arm_B_m) comes from the installation file.
  surface_z_m: 0.0                 # world z of the water surface (depth 0)
  noise_std_m: 0.002
  rejection_threshold: 5.0         # Mahalanobis distance
  max_depth_m: 300.0               # |depth| above this: rejected as invalid

# Doppler velocity log: velocity of the DVL in its own frame.
dvl:
  enabled: true
  # The DVL's mount (T_body_dvl) comes from the installation file.
  # Which DVL axes update the state (robot_localization's twist mask, in the DVL frame).
  mask: {x: true, y: true, z: true}
  noise_std_m_s: [0.005, 0.005, 0.005]
  rejection_threshold: 5.0
  max_speed_m_s: 5.0               # above this: rejected as invalid

# The localizer's rig pose (mapping::Localizer), fused at its capture stamp with its covariance.
rig_pose:
  enabled: true
  # The localizer's rig is the body itself (the cameras are mounted on B by the installation file),
  # so T_body_rig is the identity. Outside a profile, the four mounts may be given here as
  # T_body_imu / lever_arm_B_m / T_body_dvl / T_body_rig: {position_m: [x, y, z], rpy_deg: [r, p, y]}.
  # Which pose components update the state (robot_localization's pose mask). All three angles
  # use a rotation-vector residual; a subset uses ZYX Euler residuals (the paper's 4-DoF:
  # x, y, z, yaw, with roll/pitch from gravity).
  mask: {x: true, y: true, z: true, roll: true, pitch: true, yaw: true}
  covariance_scale: 1.0            # multiplies the reported covariance
  min_position_std_m: 0.001        # floors added in quadrature
  # The camera mount's calibration and the map's tag tilts, which the localizer's covariance does not
  # hold: a hand/CAD-measured mount is good to about 0.5 deg per axis. With a tighter floor a pose's
  # tilt error outweighs gravity in roll and pitch and leaks into the velocity (0.5 deg = 0.086
  # m/s^2); the DVL is then rejected as an outlier and the filter drifts once the tags are out of
  # view (docs/estimation.md, "The attitude floor").
  min_attitude_std_rad: 0.01
  rejection_threshold: 6.0         # Mahalanobis distance
  # delivery - capture above this (or negative): invalid. At most history_length_s (a later pose
  # could not be fused at its capture stamp); checked at load time.
  max_latency_s: 0.5

# Constant-velocity model: used without an IMU, before its first sample and across IMU gaps.
kinematic_model:
  accel_noise_density_m_s2_sqrt_hz: 1.0
  angular_accel_noise_density_rad_s2_sqrt_hz: 1.0
