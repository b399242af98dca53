# The paper's PID baseline (Ge et al., section 3.1), one loop per axis, errors in the body frame.
# Axis reading (NOTES.md item 5): throttle = surge (x, toward the net), lateral = sway (y), depth, yaw.
# Units (not stated in the paper): outputs in N (N m for yaw), so kp in N/m (N m/rad), ki in N/(m s),
# kd in N s/m. tau_j = -(kp e_j + ki I_j + kd d_j), d = filtered derivative of the MEASUREMENT.
type: pid
description: "Paper PID: throttle 350/0/15, lateral 400/0/50, depth 500/0/50, yaw 150/0/15"
saturation: allocator
axes:
  surge:  {kp: 350.0, ki: 0.0, kd: 15.0, integral_limit: 20.0, output_limit: 80.0}   # "throttle"
  sway:   {kp: 400.0, ki: 0.0, kd: 50.0, integral_limit: 20.0, output_limit: 80.0}   # "lateral"
  depth:  {kp: 500.0, ki: 0.0, kd: 50.0, integral_limit: 20.0, output_limit: 80.0}
  yaw:    {kp: 150.0, ki: 0.0, kd: 15.0, integral_limit: 5.0, output_limit: 15.0}
derivative_filter_tau_s: 0.05   # first-order low-pass on the measured rate
anti_windup: clamping           # clamping | back_calculation (only acts when ki > 0)
tracking_time_s: 1.0            # back-calculation time constant
