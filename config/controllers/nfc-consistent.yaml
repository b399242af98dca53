# NFC with the paper's law and gains but a nominal model consistent with the simulated vehicle
# (config/vehicles, Wu 2018 BlueROV2 parameters, = model::VehicleParams::rov4dof()). Derivation:
#   m11 = m + |X_udot| = 11.5 + 5.5   = 17.0 kg
#   m22 = m + |Y_vdot| = 11.5 + 12.7  = 24.2 kg
#   m33 = m + |Z_wdot| = 11.5 + 14.57 = 26.07 kg
#   m44 = I_zz + |N_rdot| = 0.16 + 0.12 = 0.28 kg m^2  (r_g = (0, 0, 0.02): no parallel-axis term)
#   C(nu) masses = the surge/sway totals m11, m22 (rigid body + added mass: C = C_RB + C_A)
#   damping: Wu's linear |X_u|, |Y_v|, |Z_w|, |N_r| and quadratic |X_u|u||, ... coefficients
#   g = [0, 0, B - W, 0] with W = 112.8 N, B = 114.8 N (2 N net buoyancy, up)
type: nfc
description: "NFC, paper gains, nominal model = Wu 2018 4-DoF reduction (consistent with the vehicle YAML)"
saturation: allocator
nominal_model:
  mass_diag: [17.0, 24.2, 26.07, 0.28]
  coriolis_m11_kg: 17.0
  coriolis_m22_kg: 24.2
  linear_damping: [4.03, 6.22, 5.18, 0.07]
  quadratic_damping: [18.18, 21.66, 36.99, 1.55]
  weight_N: 112.8
  buoyancy_N: 114.8
tau_e0_W: [0, 0, 0, 0]
gains:
  k1: [-300.0, -350.0, -1500.0, -250.0]
  k2: [-100.0, -70.0, -300.0, -60.0]
