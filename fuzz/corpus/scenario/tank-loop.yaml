# tank-loop: the tank of tank-line, but a full lap of the inward offset of the net polygon with the
# paper's corner handling (stop, rotate in place, continue), at two depth layers.
#
# A scenario names what the vehicle believes (an onboard profile, config/onboard/) and what is true
# (a simulated world, config/worlds/), and adds what only a simulated run has: the seed, the
# duration, the true start pose, evaluation options and the scripted mapping survey.
name: tank-loop
description: A full lap of the inward offset of the tank net, corner turns in place, at two depths.
seed: 1                 # the run's random streams (sensors, current, disturbances, camera noise)
duration_s: 240         # simulated time (s)

onboard: ../onboard/tank.yaml   # belief: vehicle model, calibration, stack, design net (paths relative to this file)
world: ../worlds/tank.yaml      # truth: the tank, net, tags, plant, current, disturbances, sensors, renderer

# The task flown: replaces the profile's (line) mission (planning::parse_mission_params,
# docs/planning.md). One lap per layer, 0.5 m off the net at 0.1 m/s, corners turned in place.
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

# The TRUE start pose (NED m, yaw in degrees): the middle of the tank, just below the surface.
initial_state: {position_m: [1.30, 0.85, 0.10], yaw_deg: -90}

# The scripted mapping pass of `netpen survey`: laps of the net at each stand-off (m) and depth (m),
# at speed_m_s, with a sinusoidal yaw sweep (amplitude in degrees, period in s).
survey:
  standoffs_m: [0.5]
  depths_m: [0.22, 0.38]
  speed_m_s: 0.15
  yaw_sweep_deg: 15
  yaw_sweep_period_s: 10
