# SIMULATED TRUTH: the ArduSub 4.x firmware that `netpen sim-vehicle` stands in for, as a BlueROV2
# ships it (simvehicle::load_ardusub_params; docs/sim-vehicle.md documents every key). This is what
# the REAL autopilot does, not what netpen's onboard side believes. Every number is ArduSub's own
# default; the parameter names are given so a vehicle's parameter file can be copied in.
name: ardusub

identity: {sysid: 1, compid: 1, gcs_sysid: 255}        # MAV_SYSID, MAV_GCS_SYSID (SYSID_MYGCS)

# ArduSub/joystick.cpp: MANUAL_CONTROL x, y, r become 1500 + 0.4*gain*axis us; z (0..1000, 500
# neutral) becomes 1500 + 0.8*gain*throttle_gain*(z - 500) us.
joystick: {gain: 1.0, throttle_gain: 1.0}               # JS_GAIN_DEFAULT (ArduSub ships 0.5; netpen's set-up, docs/vehicle.md, sets 1), JS_THR_GAIN

# RC input channels 1..6 (pitch, roll, throttle, yaw, forward, lateral): norm_input() is
# (pwm - trim)/(max - trim) above trim, (pwm - trim)/(trim - min) below, clamped to [-1, 1].
rc: {min_us: 1100, trim_us: 1500, max_us: 1900, override_timeout_s: 3.0}   # RCn_MIN/TRIM/MAX, RC_OVERRIDE_TIME
manual_yaw_scale: 1.0                                   # ACRO_YAW_P / 3.375 (ArduSub's compiled default)

# libraries/AP_Motors/AP_Motors6DOF.cpp, FRAME_CONFIG = vectored (the BlueROV2 standard frame).
motors:
  frame: vectored
  pwm_min_us: 1100                                      # MOT_PWM_MIN
  pwm_max_us: 1900                                      # MOT_PWM_MAX
  forward_vertical_coupling: 1.0                        # MOT_FV_CPLNG_K
  # ArduSub's motor n drives the plant's thruster `thruster` (its name in the world's vehicle file)
  # with MOT_n_DIRECTION `direction`. The world's vehicle file states each thruster's force for a
  # POSITIVE ESC command (PWM above 1500) with the propeller it has, so a thruster whose propeller is
  # fitted the other way round is a direction -1 here and a flipped rpy_deg there. For the standard
  # BlueROV2 the geometry gives ArduSub's factor signs with every direction +1; the test
  # simvehicle.MotorMapping.* checks the signs and the wrench by geometry.
  outputs:
    - {motor: 1, thruster: M1, direction: 1}            # front right, yawed 135 deg
    - {motor: 2, thruster: M2, direction: 1}            # front left, -135 deg
    - {motor: 3, thruster: M3, direction: 1}            # rear right, 45 deg
    - {motor: 4, thruster: M4, direction: 1}            # rear left, -45 deg
    - {motor: 5, thruster: M5, direction: 1}            # right vertical
    - {motor: 6, thruster: M6, direction: 1}            # left vertical

# ArduSub/failsafe.cpp.
failsafe:
  pilot_input: disarm            # FS_PILOT_INPUT: disabled | warn | disarm
  pilot_input_timeout_s: 3.0     # FS_PILOT_TIMEOUT
  gcs: disarm                    # FS_GCS_ENABLE: disabled | warn | disarm | hold | surface
  gcs_timeout_s: 5.0             # FS_GCS_TIMEOUT

# Arming checks the stand-in models besides "AHRS not ready" (no IMU sample yet). ArduSub itself does
# not refuse arming for want of a GCS heartbeat (AP_Arming_Sub.cpp); true makes the stand-in do so.
arming: {require_gcs_heartbeat: false}

# Telemetry rates in Hz (0 = off), the SR0_* defaults of ArduSub (GCS_MAVLink_Parameters.cpp);
# MAV_CMD_SET_MESSAGE_INTERVAL changes them at run time.
streams_hz:
  HEARTBEAT: 1
  SYS_STATUS: 2          # SR0_EXT_STAT
  SYSTEM_TIME: 3         # SR0_EXTRA3
  ATTITUDE: 10           # SR0_EXTRA1
  SCALED_IMU2: 2         # SR0_RAW_SENS
  SCALED_PRESSURE2: 2    # SR0_RAW_SENS
  SERVO_OUTPUT_RAW: 2    # SR0_RC_CHAN

# STABILIZE, ALT_HOLD and SURFACE are APPROXIMATIONS (PD loops, not ArduSub's attitude and position
# controllers): their modes, inputs and outputs behave as ArduSub's do, their dynamics do not.
stabilized_modes:
  attitude_kp: 2.0              # roll/pitch out = -(kp*angle_rad + kd*rate_rad_s)
  attitude_kd: 0.5
  yaw_rate_max_rad_s: 1.0       # full yaw stick
  yaw_rate_kp: 1.0
  yaw_heading_kp: 1.5           # heading hold when the yaw stick is centred
  throttle_deadzone: 0.1        # normalised throttle stick around trim with no climb demand
  pilot_speed_m_s: 0.5          # PILOT_SPEED_UP / PILOT_SPEED_DN at full stick
  depth_kp: 3.0                 # throttle = kp*(z - z_d) + kd*z_dot (z down, throttle up)
  depth_kd: 2.0
  surface_depth_m: 0.10         # SURFACE_DEPTH (-10 cm): at the surface above this depth
  surface_climb_m_s: 0.25       # SURFACE mode's climb rate

# The autopilot's own attitude estimate (ATTITUDE) is the truth plus this constant error (an AHRS
# alignment residual of a few tenths of a degree; heading without a compass drifts more).
ahrs_error_rpy_deg: [0.3, -0.2, 1.0]

# The water and the battery as the Bar30 and the power module see them. Fresh water for the tank;
# use 1025 for the sea (ArduSub's BARO_SPEC_GRAV is what the firmware BELIEVES; this is the truth).
environment: {water_density_kg_m3: 997.0, atmospheric_pressure_hPa: 1013.25, water_temperature_degC: 20.0, gravity_m_s2: 9.80665}
battery: {voltage_V: 16.0, capacity_mAh: 18000}
