# Onboard profile "sea-cage": everything the vehicle BELIEVES at a real-scale net pen (the SINTEF
# SOLAQUA site, NOTES.md), loaded by onboard::load_onboard_profile (docs/onboard.md documents every
# key). It is the whole configuration of the onboard stack and of the offline map builder, and it
# never reads the simulated world (config/worlds/sea-cage.yaml): the net is the design circle, the
# tag sizes the printed ones, the reference tag's pose the surveyed one, the camera the calibration
# and the vehicle the nominal model. Today every number equals the world's. Paths are relative to
# this file.
name: sea-cage

vehicle: ../vehicles/bluerov2.yaml          # nominal model: thrust allocation, the controller's wrench limiter
camera: ../cameras/sim-640x480.yaml         # the camera calibration (intrinsics, distortion)
installation: ../installations/bluerov2.yaml  # the frame tree as measured: camera, IMU, depth and DVL mounts on the body
controller: ../controllers/nfc-dob.yaml     # the default controller (`netpen run --controller` overrides)
estimator: ../estimators/ekf.yaml           # the EKF's noise model and gates
localizer: ../mapping/localizer.yaml        # tag-map localizer (a file with a top-level `localizer:`, or the section inline)
map_builder: ../mapping/map-builder.yaml    # offline map builder (a file with `map_builder:`, or inline); map_setup below overrides its tag sizes and reference tag
vehicle_link: ../vehicle_links/ardusub-bluerov2.yaml  # netpen vehicle: what netpen believes about ArduSub (docs/vehicle.md)

# Facts of the installation that the map needs and the sensors cannot measure. Applied to the map
# builder (tag_size_m -> its default tag size, tag_sizes_m -> per-id sizes, reference_tag -> its
# gauge) and written by `netpen survey` into the recording's setup.
map_setup:
  tag_size_m: 0.16              # every tag's printed black-square edge (m), unless listed in tag_sizes_m: {id: m}
  # The gauge: a tag whose pose was surveyed when the tags were mounted (NED map frame). Tag 0: the
  # first tag of the 2 m row, on the first panel of the cage.
  # `rotation` is R_map_tag, 3x3 row-major (exact to the bit, unlike rpy_deg: [r, p, y], also accepted).
  # The numbers are the world's placement of this tag to the last bit (17 significant digits; the
  # -0 is the sign its construction gives), so that the map is the one built before the split.
  reference_tag:
    id: 0
    position_m: [24.891453499146689, 1.5660375143585101, 2]
    rotation: [[-0.062790519529313402, 0, -0.99802672842827156], [0.99802672842827156, 0, -0.062790519529313402], [0, -1, 0]]
  # The tags the crew mounted on the net (the map builder's optional net-mount prior) and how far
  # their centres stand in front of the net panel (m). The survey also states the printed size of
  # each of these tags in the recording.
  net_tag_ids: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19,
                20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39,
                40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59,
                60, 61, 62, 63, 64, 65, 66, 67, 68, 69, 70, 71, 72, 73, 74, 75, 76, 77, 78, 79,
                80, 81, 82, 83, 84, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94, 95, 96, 97, 98, 99]
  # The offset is the mean distance of those tags from the net as the world places them (10 mm
  # mounts; the digits beyond are its rounding, kept so that the map builder's prior is unchanged).
  net_tag_offset_m: 0.0099999999999997383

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

# The design net the mission plans on (NED map frame, metres): a 50 m diameter circle, polygonised
# with the fewest vertices whose chord error is <= max_chord_error_m, from the surface to 15 m.
# Written out, not taken from the world. No `tank:` at sea: the geofence has no walls.
net:
  circle: {centre_m: [0.0, 0.0], radius_m: 25.0, max_chord_error_m: 0.05}
  top_depth_m: 0.0
  bottom_depth_m: 15.0

# The task (planning::parse_mission_params, docs/planning.md): follow the net at a 1.0 m stand-off
# at 0.15 m/s on layers at 2 m and 5 m, blended corners, no return to launch.
mission:
  mode: loop
  standoff_m: 1.0
  speed_m_s: 0.15
  sway: right
  depths_m: [2.0, 5.0]
  laps_per_layer: 1
  start_edge: 0
  start_fraction: 0.0
  corner_mode: blend
  blend_radius_m: 0.5
  transit_speed_m_s: 0.3
  vertical_speed_m_s: 0.2
  return_to_launch: false
  arrival_timeout_s: 300
  # Tags are 3.1 m apart, so at a layer change (a 3 m descent at a panel's end) no tag is in view
  # for ~30 s; the DVL and IMU carry the estimate meanwhile, and the EKF's position covariance
  # (max_position_cov_trace_m2, default 0.05 m^2) is the guard that matters, not the pose age.
  # Blind hold (no horizontal force) only when the dead reckoning is truly lost: at sea the DVL keeps
  # the velocity within mm/s, so holding position on the estimate beats drifting with a current of
  # up to 0.3 m/s; 0.25 m^2 is about 0.35 m per horizontal axis, a third of the stand-off.
  localization: {max_pose_age_s: 90.0, abort_after_lost_s: 120.0, blind_hold_position_cov_trace_m2: 0.25}
  geofence: {min_net_distance_m: 0.5}

# The stack's own glue (onboard::StackParams).
stack:
  control_hz: 50                      # mission FSM + controller + allocation rate (Hz)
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
  map_tag_margin_m: 0.05               # map tags are masked where the pose estimate puts them, grown by this more per side
  net_mask_cell_px: 16                 # image cells whose centre ray misses the believed net are masked out; 0 = off
  net_mask_margin_m: 0.05              # ... or meets it within this of its top or bottom depth
  camera_index: 0
