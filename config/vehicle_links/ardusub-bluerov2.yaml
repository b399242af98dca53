# Vehicle link "ardusub-bluerov2": how `netpen vehicle` talks to a BlueROV2 (vectored frame) running
# ArduSub 4.x behind BlueOS, and what it BELIEVES about that firmware (vehicle/link_config.hpp,
# docs/vehicle.md). Named by the onboard profiles' `vehicle_link:` key; `netpen vehicle --link FILE`
# replaces it. Check every `firmware:` number against the vehicle's parameters before a dive
# (JS_GAIN_DEFAULT, JS_THR_GAIN, MOT_FV_CPLNG_K, MOT_n_DIRECTION, FRAME_CONFIG = 1 vectored).
vehicle_link:
  # wrench: the controller's tau_B -> MANUAL_CONTROL through the inverted ArduSub chain (MANUAL mode).
  # rc_override: tau_B -> RC_CHANNELS_OVERRIDE in us (no joystick gain on that path).
  control_mode: wrench
  firmware:
    # ArduSub SUB_FRAME_VECTORED (AP_Motors6DOF): per motor the yaw, throttle, forward and lateral
    # factors, MOT_n_DIRECTION, and the forward/vertical decoupling side (-1: limited when the
    # forward demand is negative, +1: when positive, 0: never).
    motors:
      - {name: M1, yaw: 1, throttle: 0, forward: -1, lateral: 1, direction: 1, forward_coupling: -1}
      - {name: M2, yaw: -1, throttle: 0, forward: -1, lateral: -1, direction: 1, forward_coupling: -1}
      - {name: M3, yaw: -1, throttle: 0, forward: 1, lateral: 1, direction: 1, forward_coupling: 1}
      - {name: M4, yaw: 1, throttle: 0, forward: 1, lateral: -1, direction: 1, forward_coupling: 1}
      - {name: M5, yaw: 0, throttle: -1, forward: 0, lateral: 0, direction: 1}
      - {name: M6, yaw: 0, throttle: -1, forward: 0, lateral: 0, direction: 1}
    joystick_gain: 1.0     # JS_GAIN_DEFAULT: MANUAL_CONTROL full scale gives +-gain on each input. ArduSub ships 0.5,
                           # which halves the thrust the controller can command: set JS_GAIN_DEFAULT = 1 (and
                           # JS_GAIN_MAX >= 1) on the vehicle, and keep this equal to it (docs/vehicle.md)
    throttle_gain: 1.0     # JS_THR_GAIN
    yaw_scale: 1.0         # ACRO_YAW_P over its default (MANUAL multiplies the yaw input by it)
    fv_coupling_k: 1.0     # MOT_FV_CPLNG_K
    pwm: {neutral_us: 1500, half_range_us: 400, min_us: 1100, max_us: 1900}
  ids: {vehicle_sysid: 1, vehicle_compid: 1, gcs_sysid: 255, gcs_compid: 190}
  command_rate_hz: 200     # MANUAL_CONTROL (or RC override) at most this often; the stack's control steps in between are skipped
  imu_message: scaled_imu2 # or raw_imu (ArduPilot fills RAW_IMU with the same mG and mrad/s)
  streams_hz: {imu: 100, pressure: 50, attitude: 20, sys_status: 2, servo_output: 10, system_time: 1}
  failsafe:
    heartbeat_timeout_s: 3.0   # no vehicle heartbeat, or no GCS heartbeat sent, for this long -> Hold
    hold_s: 5.0                # Hold this long, then Surface
    surface_s: 30.0            # Surface this long, then stop commanding (ArduSub's pilot-input failsafe takes over)
    camera_timeout_s: 2.0      # no frame this long: counted and logged; the mission FSM holds on its own loc_lost
    hold: alt_hold             # neutral (sticks only) | alt_hold (neutral sticks and ArduSub ALT_HOLD)
    surface: surface_mode      # surface_mode (ArduSub SURFACE) | heave (MANUAL, upward throttle surface_heave)
    surface_heave: 0.3
    abort_disarm: after_ascent # after_ascent (when the mission's Abort reached the surface) | immediately
  commands: {timeout_s: 1.0, retries: 3}
  timesync: {period_s: 1.0, startup_period_s: 0.1, window_s: 20.0, max_rtt_s: 0.5}
  camera_latency_s: 0.08       # capture = arrival - this, when the stream carries no time
  depth:
    water_density_kg_m3: 997.0     # fresh water; ~1025 at sea
    surface_pressure_hpa: 1013.25  # hPa at the surface on the day, or `calibrate`: the mean of the first samples, which
                                   # must then be taken AT the surface (the tank scenarios start 10 cm under it, where
                                   # calibrating would put every depth 10 cm too shallow). Read it from
                                   # `netpen mavlink-inspect` (SCALED_PRESSURE2) with the vehicle floating
    # calibration_samples: 20    # with surface_pressure_hpa: calibrate, the samples averaged
