# The BlueROV2's installation as the ONBOARD side believes it: where the crew measured each sensor
# to be (io::Installation, docs/frames.md). The onboard profile names it with `installation:`; the
# camera mount, the EKF's IMU, depth and DVL mounts, and the survey recording's sensor frames all
# come from here (the rig of the localizer is the body B itself).
#
# A frame tree rooted at the body B (FRD, the vehicle's reference point). Each frame: `parent` and its
# pose in the parent, X_parent_frame: `position_m` (its origin in the parent, m) and `rpy_deg`
# (ZYX roll, pitch, yaw) or `rotation` (3x3 row-major, exact); neither = identity.
#
# The simulated world has its own installation file (config/worlds/installations/), the truth: today
# the two hold the same numbers. The IMU, the depth sensor and the DVL are taken at the body origin,
# aligned with it, on both sides.
frames:
  body: {}
  # The low-light camera, OpenCV optical frame C (x right, y down, z forward): C's z is the body's
  # x (forward), C's x the body's y (right), C's y the body's z (down). 5 cm ahead of the origin.
  camera0: {parent: body, position_m: [0.05, 0.0, 0.0], rotation: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}
  imu: {parent: body, position_m: [0.0, 0.0, 0.0]}      # the flight controller's IMU
  depth: {parent: body, position_m: [0.0, 0.0, 0.0]}    # the Bar30's pressure port (a point)
  dvl: {parent: body, position_m: [0.0, 0.0, 0.0]}      # the DVL, boresight along its +z (down)
