# Onboard profile "tank": everything the vehicle BELIEVES in the paper's tank (Ge et al., sec. 3),
# loaded by onboard::load_onboard_profile (docs/onboard.md documents every key). It is the whole
# configuration of the onboard stack and of the offline map builder, and it never reads the
# simulated world (config/worlds/tank.yaml): the net is the design polygon a crew has, the tag sizes
# the printed ones, the reference tag's pose the surveyed one, the camera the calibration and the
# vehicle the nominal model. Today every number equals the world's; make them differ to measure what
# a calibration error or a deformed net costs. Shared by the scenarios tank-line (which flies the
# mission below) and tank-loop (which replaces it). Paths are relative to this file.
name: tank

vehicle: ../vehicles/bluerov2.yaml          # nominal model: thrust allocation, the controller's wrench limiter
camera: ../cameras/sim-640x480.yaml         # the camera calibration (intrinsics, distortion)
installation: ../installations/bluerov2.yaml  # the frame tree as measured: camera, IMU, depth and DVL mounts on the body
controller: ../controllers/nfc-paper.yaml   # the default controller (`netpen run --controller` overrides)
estimator: ../estimators/ekf.yaml           # the EKF's noise model and gates
localizer: ../mapping/localizer.yaml        # tag-map localizer (a file with a top-level `localizer:`, or the section inline)
map_builder: ../mapping/map-builder.yaml    # offline map builder (a file with `map_builder:`, or inline); map_setup below overrides its tag sizes and reference tag
vehicle_link: ../vehicle_links/ardusub-bluerov2.yaml  # netpen vehicle: what netpen believes about ArduSub (docs/vehicle.md)

# Facts of the installation that the map needs and the sensors cannot measure. Applied to the map
# builder (tag_size_m -> its default tag size, tag_sizes_m -> per-id sizes, reference_tag -> its
# gauge) and written by `netpen survey` into the recording's setup.
map_setup:
  tag_size_m: 0.08              # every tag's printed black-square edge (m), unless listed in tag_sizes_m: {id: m}
  # The gauge: a tag whose pose was surveyed when the tags were mounted (NED map frame). Tag 4: upper
  # row, 0.15 m from the middle of the first long net edge; faced head-on, the best-observed gauge.
  # `rotation` is R_map_tag, 3x3 row-major (exact to the bit, unlike rpy_deg: [r, p, y], also accepted).
  # The numbers are the world's placement of this tag to the last bit (17 significant digits; the
  # -0 is the sign its construction gives), so that the map is the one built before the split.
  reference_tag:
    id: 4
    position_m: [1.4450000000000001, 0.055, 0.17000000000000001]
    rotation: [[1, 0, -0], [0, 0, 1], [0, -1, 0]]
  # The tags the crew mounted on the net (the map builder's optional net-mount prior) and how far
  # their centres stand in front of the net panel (m). The survey also states the printed size of
  # each of these tags in the recording.
  net_tag_ids: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19,
                20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39,
                40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51]
  # The offset is the mean distance of those tags from the net as the world places them (5 mm
  # mounts; the digits beyond are its rounding, kept so that the map builder's prior is unchanged).
  net_tag_offset_m: 0.0049999999999999472

# AprilTag front end (docs/vision-frontend.md). A camera stream, so region-of-interest tracking:
# search around last frame's tags, the whole frame every 10 frames or as soon as a tag is lost.
detector:
  family: tag36h11
  decimate: 2.0
  sigma: 0.0
  refine_edges: true
  threads: 1
  roi_tracking: {enabled: true, full_frame_every: 10, margin_px: 4.0, margin_tag_fraction: 0.05, max_motion_px: 8.0}
  # Re-fit each tag edge to sub-pixel intensity profiles: removes libapriltag 3.3's -0.125 px
  # refine_edges bias, which shrinks every tag and so the whole map (tank-loop survey: map scale
  # 0.9974 -> 0.9998, position RMS on tag 4 12.2 -> 4.9 mm). Costs ~0.5 ms per frame.
  subpixel_refine: true
  # Clear tank water: the net mesh's local contrast is ~36 grey levels, the tags' ~180, so regions
  # below 60 are left out of the quad search (config/detectors/fast.yaml). On tank-line this halves
  # the detector's time with the same detections; in turbid water lower it (harbour: 30-40).
  quad: {min_white_black_diff: 60}

# The design net the mission plans on (NED map frame, metres): the polygon lining the tank walls
# (closing edge implied) and its depth range. Written out, not taken from the world.
net:
  polygon_m: [[0.05, 0.05], [2.54, 0.05], [2.54, 1.65], [0.05, 1.65]]
  top_depth_m: 0.0
  bottom_depth_m: 0.61

# The tank's walls (the map frame's origin at a top corner) that the geofence keeps clear of.
tank: {length_m: 2.59, width_m: 1.70, depth_m: 0.61}

# The task (planning::parse_mission_params, docs/planning.md): one straight net-facing pass along
# the first long edge, 0.5 m off the net, at mid-depth, at 0.1 m/s along body y (sway), then return
# and surface. A scenario's own `mission:` replaces this section (tank-loop).
mission:
  mode: line
  standoff_m: 0.5
  speed_m_s: 0.1
  sway: right
  depths_m: [0.30]
  start_edge: 0
  start_fraction: 0.0
  end_fraction: 1.0
  corner_mode: stop_rotate
  return_to_launch: true
  geofence: {min_net_distance_m: 0.3, min_wall_distance_m: 0.25}
  # The paper's stiff NFC saturates the thrusters on estimate noise much of the time
  # (docs/control.md); the experiment measures that rather than aborting it after 10 s.
  saturation: {threshold_fraction: 0.5, abort_after_s: 120.0}

# The stack's own glue (onboard::StackParams).
stack:
  # Mission FSM + controller + allocation rate (Hz). The paper's NFC depth gains are unstable when
  # sampled at 50 Hz (k2 * dt = -6; docs/control.md), so the tank runs them at the EKF's 200 Hz: a
  # labelled DEVIATION from the paper, whose ROS -> RC chain runs at 25-50 Hz. `netpen run
  # --control-hz 50` flies the paper's rate (docs/control.md reports what happens).
  control_hz: 200
  # How the controller's output reaches the thrusters: allocator (a wrench in N and N m, allocated
  # with the nominal 16 V T200 table) or ardusub_rc (read as RC stick offsets in us through ArduSub's
  # MANUAL mixer, the paper's PID path; needs health.thrusters.enabled: false). `netpen run
  # --actuation ardusub-rc` overrides it.
  actuation: allocator
  rc_full_stick_us: 400
  gravity_hint_time_constant_s: 0.5   # low-pass (s) of the accelerometer for the localizer's gravity hint; 0 = raw
  saturation_time_constant_s: 1.0     # memory (s) of the saturation guard's fraction of saturated steps
  saturation_level: 0.999             # a thruster command at or beyond this (normalised) counts as saturated
  max_pending_frames: 64              # detection frames waiting for their delivery stamp; the oldest is dropped beyond

# The net inspection (onboard::InspectionSettings; docs/inspection.md, docs/onboard.md): the net
# inspector on each camera frame, its detections placed on the believed net with the EKF's camera
# pose, merged into findings, and the coverage map. Off by default: it feeds nothing back into the
# navigation, and `netpen run` writes findings.json, coverage.json, findings.geojson and crops/ only
# when it is on.
inspection:
  enabled: false
  inspector: ../inspect/default.yaml   # inspect::NetInspectorParams (`inspector:` section)
  findings: ../inspect/findings.yaml   # findings::FindingsParams
  mesh_pitch_m: 0.0275                 # believed twine pitch, centre to centre (the sites' 27.5 mm mesh): the inspector's hint
  tag_mask_scale: 1.4                  # each detected tag's quad grown by this about its centre is masked out
  map_tag_margin_m: 0.02               # map tags are masked where the pose estimate puts them, grown by this more per side
  net_mask_cell_px: 16                 # image cells whose centre ray misses the believed net are masked out; 0 = off
  net_mask_margin_m: 0.05              # ... or meets it within this of its top or bottom depth
  camera_index: 0
