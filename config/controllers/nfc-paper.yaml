# The paper's Nominal Feedback Controller (Ge et al., section 3.2), with the published numbers.
#   tau_eta = M_eta (K e + eta_ddot_d) + [C_eta + D_eta] eta_dot_d + g_eta + tau_e,  tau = J^T tau_eta
# Units: SI (kg, kg m^2, N s/m, N m s, N). Axes [x/surge, y/sway, z/heave, yaw]. See docs/control.md.
type: nfc
description: "Paper NFC: M0 = diag(25.2, 25.2, 25.2, 0.402), C0 masses 12.5, linear D0, g0 = 0, tau_e0 = 0"
# allocator: the output is limited to what the vehicle's thrust allocator can deliver; none: unlimited.
saturation: allocator
nominal_model:
  mass_diag: [25.2, 25.2, 25.2, 0.402]   # M0 = diag(m11..m44)
  coriolis_m11_kg: 12.5                  # m11, m22 inside C0(nu) (the paper's values, != M0: NOTES.md item 4)
  coriolis_m22_kg: 12.5
  linear_damping: [5.5, 7.0, 8.0, 1.0]   # D0 = -diag(Xu, Yv, Zw, Nr), Xu = -5.5, Yv = -7.0, Zw = -8.0, Nr = -1.0
  quadratic_damping: [0, 0, 0, 0]        # the paper's D0 is linear only
  weight_N: 0                            # g0 = [0, 0, B - W, 0] = 0 (near-neutral buoyancy)
  buoyancy_N: 0
tau_e0_W: [0, 0, 0, 0]                   # the fixed disturbance term tau_e0 (world frame N, N, N, N m)
# Error acceleration = k1 .* eps + k2 .* eps_dot: the paper's K1, K2 as printed (negative). The paper's
# K = [-K1, -K2] read literally is positive feedback; netpen takes the only stable reading (NOTES.md
# item 1) and rejects at load any gains for which A1 = [[0, I], [K1, N + K2]] is not Hurwitz.
gains:
  k1: [-300.0, -350.0, -1500.0, -250.0]  # 1/s^2
  k2: [-100.0, -70.0, -300.0, -60.0]     # 1/s
