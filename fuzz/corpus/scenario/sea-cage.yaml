# sea-cage: a real-scale net pen (the SINTEF SOLAQUA site, NOTES.md): a 50 m diameter cage, net from
# the surface to 15 m. The vehicle follows the net at a 1.0 m stand-off at 0.15 m/s on layers at 2 m
# and 5 m, under a Gauss-Markov current around 0.1 m/s. Tags are sparse (one every 3 m on each
# layer), so between tags the EKF dead-reckons on the IMU and the DVL (bottom lock on the seabed at
# 30 m).
#
# A scenario names what the vehicle believes (an onboard profile, config/onboard/) and what is true
# (a simulated world, config/worlds/), and adds what only a simulated run has: the seed, the
# duration, the true start pose, evaluation options and the scripted mapping survey.
name: sea-cage
description: Real-scale 50 m cage, 1 m stand-off, layers at 2 m and 5 m, 0.1 m/s current, sparse tags, DVL.
seed: 7                 # the run's random streams (sensors, current, disturbances, camera noise)
duration_s: 3000        # simulated time (s): the two-layer mission plans ~2775 s (one lap ~1370 s with the corner turns)

onboard: ../onboard/sea-cage.yaml   # belief: vehicle model, calibration, stack, design net, mission (paths relative to this file)
world: ../worlds/sea-cage.yaml      # truth: the net, seabed, tags, plant, current, disturbances, sensors, renderer

# The TRUE start pose (NED m, yaw in degrees): 3 m inside the net, near the surface.
initial_state: {position_m: [22.0, 0.0, 0.3], yaw_deg: 0}

# The scripted mapping pass of `netpen survey`: laps of the net at each stand-off (m) and depth (m),
# at speed_m_s, with a sinusoidal yaw sweep (amplitude in degrees, period in s).
survey:
  standoffs_m: [1.0]
  depths_m: [2.0, 5.0]
  speed_m_s: 0.3
  yaw_sweep_deg: 10
  yaw_sweep_period_s: 20
