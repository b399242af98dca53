# Beyond the paper: the NFC law with tau_e estimated online by a disturbance observer (docs/control.md).
# Same structure as nfc-paper.yaml; the fixed tau_e0 is replaced by the observer's estimate, which
# cancels a steady current, so the feedback gains can be soft (about 2 rad/s instead of ~100 rad/s),
# and estimate noise no longer becomes thruster chatter.
type: nfc_dob
description: "NFC + momentum disturbance observer, soft gains, consistent nominal model"
saturation: allocator
nominal_model:                            # consistent with the vehicle (see nfc-consistent.yaml)
  mass_diag: [17.0, 24.2, 26.07, 0.28]
  coriolis_m11_kg: 17.0
  coriolis_m22_kg: 24.2
  linear_damping: [4.03, 6.22, 5.18, 0.07]
  quadratic_damping: [18.18, 21.66, 36.99, 1.55]
  weight_N: 112.8
  buoyancy_N: 114.8
gains:                                    # error acceleration = k1 eps + k2 eps_dot (1/s^2, 1/s)
  k1: [-4.0, -4.0, -6.0, -4.0]
  k2: [-4.0, -4.0, -5.0, -4.0]
observer:
  bandwidth_rad_s: [1.0, 1.0, 1.0, 1.0]   # L per body axis: tau_d_hat lags tau_d by 1/L seconds
  estimate_limit: [40.0, 40.0, 40.0, 5.0] # |tau_d_hat| bound, N and N m
