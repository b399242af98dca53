# BlueROV2 (standard 6-thruster vectored frame): the ONBOARD NOMINAL MODEL the onboard profiles
# (config/onboard/) allocate thrust and limit the controller's wrench with. The simulator's plant
# integrates its own copy, config/worlds/vehicles/bluerov2.yaml (the truth, same numbers today).
# Rigid body and hydrodynamics: C.-J. Wu, "6-DoF modelling and control of a remotely operated
# vehicle", Master's thesis, Flinders University, 2018 (the set most BlueROV2 work cites).
# Hydrodynamic coefficients are MAGNITUDES (>= 0): the negated Fossen derivatives, e.g.
# added_mass[0] = -X_udot, linear_damping[0] = -X_u, quadratic_damping[0] = -X_u|u|.
# Order of 6-vectors: surge, sway, heave, roll, pitch, yaw (FRD body frame about the origin O).
# Every key is documented in docs/model.md.
name: bluerov2
citation: "Wu 2018, 6-DoF modelling and control of a remotely operated vehicle (Flinders University)"

rigid_body:
  mass_kg: 11.5                  # Wu 2018
  weight_N: 112.8                # W = m g (Wu 2018)
  buoyancy_N: 114.8              # B (Wu 2018): 2 N positively buoyant
  inertia_kg_m2: [0.16, 0.16, 0.16]  # I_x, I_y, I_z about the CG (Wu 2018)
  r_g_m: [0.0, 0.0, 0.02]        # CG 2 cm below the origin (Wu 2018)
  r_b_m: [0.0, 0.0, 0.0]         # CB at the origin (Wu 2018)

hydrodynamics:
  added_mass: [5.5, 12.7, 14.57, 0.12, 0.12, 0.12]        # -X_udot -Y_vdot -Z_wdot -K_pdot -M_qdot -N_rdot (Wu 2018)
  linear_damping: [4.03, 6.22, 5.18, 0.07, 0.07, 0.07]     # -X_u -Y_v -Z_w -K_p -M_q -N_r (Wu 2018)
  quadratic_damping: [18.18, 21.66, 36.99, 1.55, 1.55, 1.55]  # -X_u|u| ... -N_r|r| (Wu 2018)
  # The Munk moment (Z_wdot - X_udot) u w etc. in C_A turns a body broadside to the flow. These
  # parameter sets carry no lift terms to balance it, so with it the model loops in pitch above
  # ~0.6 m/s, which the real vehicle does not. netpen drops it from the moment rows (docs/model.md).
  munk_moment: false

# ArduSub vectored frame, in motor order M1..M6 (NOTES.md). rpy_deg orients each thruster's frame in
# the body; the force of a POSITIVE command points along that frame's x axis. Positions are the
# published approximate mounts (+-0.14, +-0.092, 0) m and (0, +-0.109, 0) m.
thrusters:
  - {name: M1, position_m: [0.14, 0.092, 0.0], rpy_deg: [0, 0, 135]}    # front right
  - {name: M2, position_m: [0.14, -0.092, 0.0], rpy_deg: [0, 0, -135]}  # front left
  - {name: M3, position_m: [-0.14, 0.092, 0.0], rpy_deg: [0, 0, 45]}    # rear right
  - {name: M4, position_m: [-0.14, -0.092, 0.0], rpy_deg: [0, 0, -45]}  # rear left
  - {name: M5, position_m: [0.0, 0.109, 0.0], rpy_deg: [0, -90, 0]}     # right vertical, + = down
  - {name: M6, position_m: [0.0, -0.109, 0.0], rpy_deg: [0, -90, 0]}    # left vertical, + = down

# Blue Robotics T200 at 16 V (public performance data, Sept 2019). The zero span is the deadband.
t200:
  pwm_us:     [1100, 1200, 1300, 1400, 1472, 1528, 1600, 1700, 1800, 1900]
  thrust_kgf: [-4.07, -2.71, -1.44, -0.48, 0.0, 0.0, 0.60, 1.82, 3.42, 5.25]
  pwm_neutral_us: 1500
  pwm_half_range_us: 400          # command +-1 <-> 1100 / 1900 us
  time_constant_s: 0.1            # spin-up lag (assumption; not published)
  voltage_V: 16.0
  full_thrust_current_A: 24.0     # ~24 A at full thrust, 16 V (Blue Robotics data)
  idle_current_A: 0.0

allocation:
  saturation_policy: prioritise_depth_yaw   # or preserve_direction (docs/model.md)
  weights: [1, 1, 1, 1, 1, 1]
