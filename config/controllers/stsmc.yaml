# Beyond the paper: super-twisting sliding-mode control on the nominal 4-DoF model (docs/control.md).
#   s = eps_dot + lambda eps;  a = eta_ddot_d - lambda eps_dot - k1 sqrt|s| sat(s/phi) + w;  w' = -k2 sat(s/phi)
#   tau_eta = M_eta a + [C_eta + D_eta] eta_dot + g_eta,   tau = J^T tau_eta
type: stsmc
description: "Super-twisting SMC with boundary layer, consistent nominal model"
saturation: allocator
nominal_model:
  mass_diag: [17.0, 24.2, 26.07, 0.28]
  coriolis_m11_kg: 17.0
  coriolis_m22_kg: 24.2
  linear_damping: [4.03, 6.22, 5.18, 0.07]
  quadratic_damping: [18.18, 21.66, 36.99, 1.55]
  weight_N: 112.8
  buoyancy_N: 114.8
gains:
  lambda: [1.0, 1.0, 1.5, 1.0]            # 1/s, surface slope (the error decays as exp(-lambda t) on s = 0)
  k1: [0.5, 0.5, 0.6, 0.5]                # m/s^2 / sqrt(m/s)
  k2: [0.1, 0.1, 0.15, 0.1]               # m/s^3
  boundary_layer: [0.02, 0.02, 0.02, 0.05] # phi in m/s (rad/s): sat(s/phi) replaces sign(s)
  w_limit: [1.0, 1.0, 1.0, 5.0]           # |w| bound, m/s^2 (rad/s^2)
