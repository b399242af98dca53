# tank-line: the paper's tank experiment (Ge et al., sec. 3). The vehicle makes one straight
# net-facing pass along the long wall at y = 0.05 m, 0.5 m off the net, at mid-depth, at 0.1 m/s
# along body y (sway), then returns and surfaces (the mission of the onboard profile).
#
# A scenario names what the vehicle believes (an onboard profile, config/onboard/) and what is true
# (a simulated world, config/worlds/), and adds what only a simulated run has: the seed, the
# duration, the true start pose, evaluation options and the scripted mapping survey.
name: tank-line
description: The paper's tank experiment - one straight net-facing pass at 0.1 m/s at mid-depth.
seed: 1                 # the run's random streams (sensors, current, disturbances, camera noise)
duration_s: 90          # simulated time (s)

onboard: ../onboard/tank.yaml   # belief: vehicle model, calibration, stack, design net, mission (paths relative to this file)
world: ../worlds/tank.yaml      # truth: the tank, net, tags, plant, current, disturbances, sensors, renderer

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
