# The map builder for TagSLAM projects (netpen map --tagslam-project, netpen tagslam-compare; docs/tagslam.md):
# map-builder.yaml with every epoch a keyframe and the neighbour vote on single-tag flips. One configuration
# for every project.
# netpen map builder (mapping::MapBuilder, `netpen map`). Every key is required unless marked.
# Frames: the map is NED (x north, y east, z down, origin at the water surface when depth priors
# are on); the written poses.yaml is ENU. Pixel values are distorted (as-detected) pixels.
map_builder:
  tags:
    default_size_m: 0.1           # black-square edge of every tag not listed below
    sizes_m: {}                   # optional per-id sizes, e.g. {0: 0.16, 7: 0.08}
  reference_tag:                  # the gauge: this tag is held at this pose (NED)
    id: -1                        # -1: no reference tag, the first keyframe anchors the map instead
    position_m: [0.0, 0.0, 0.0]
    rpy_deg: [0.0, 0.0, 0.0]      # ZYX roll, pitch, yaw of R_map_tag
  observations:
    corner_sigma_px: 0.5          # 1-sigma corner noise
    robust_loss: huber            # none | huber | cauchy
    loss_scale: 2.0               # threshold on each observation's 8-residual block norm (sigmas): most inlier
                                  # blocks are in the linear zone (chi2_8 mean 8 > 2^2); docs/mapping.md says why
    max_hamming: 0
    min_decision_margin: 0.0
    min_tag_size_px: 12.0         # shortest tag edge in the image; smaller detections are unreliable
    init_reject_px: 15.0          # pre-graph consistency gate against the initial estimate
    reject_px: 3.0                # post-solve gate; survivors are solved again
    max_tilt_deg: 30.0            # keyframe initialisation: pose hypotheses beyond this vs IMU gravity are dropped
    flip_neighbour_max_s: 0.5     # optional: the placed keyframe nearest in time within this votes on a single tag's flip (0: off)
    consensus_candidate_views: 24   # optional: re-placement draws a tag's candidates from its best N placed views (0: all)
  keyframes:
    min_translation_m: 0.0        # every epoch is a keyframe: TagSLAM keeps every frame in its graph, and the
    min_rotation_deg: 0.0         # rig trajectory is written for every frame
    max_interval_s: 2.0           # ...or this long
  depth_prior:
    enabled: true
    sigma_m: 0.003                # depth sensor 1-sigma incl. quantisation (Bar30: ~2 mm); the prior that holds the map level
    sensor_in_rig_m: [0.0, 0.0, 0.0]  # depth sensor position in the rig (FRD)
    max_gap_s: 0.2                # no prior if the nearest depth samples are further apart
  gravity_prior:
    enabled: true
    sigma_deg: 1.0                # floor; each window adds its own standard error and |f|-g (acceleration) in quadrature
    window_s: 0.1                 # accelerometer samples averaged within +-window of the keyframe
    max_deviation_m_s2: 0.3       # skip if |mean specific force| departs from g by more (accelerating)
    gravity_m_s2: 9.81
  odometry:                       # optional section (and every key in it): defaults as listed
    enabled: true                 # relative-pose links between consecutive keyframes from gyro + DVL dead
                                  # reckoning; skipped when the recording has no DVL stream (the tanks)
    gyro_noise_density: 1.7e-4    # rad/s/sqrt(Hz), angle random walk (Pixhawk-class MEMS)
    gyro_bias_random_walk: 2.0e-5 # rad/s^2/sqrt(Hz); ties the bias segments (0: one constant bias)
    gyro_bias_sigma_rad_s: 5.0e-3 # weak prior on the first bias segment (the only one without a stationary span)
    bias_segment_s: 60.0          # the gyro bias is piecewise constant over segments this long (0: one constant bias)
    stationary_min_s: 5.0         # a stationary span at least this long (after the trim) gives a bias prior (mean gyro)
    stationary_max_speed_m_s: 0.03  # stationary = every valid DVL speed below this (anywhere: the survey's hold at depth)
    stationary_trim_s: 1.0        # dropped from both ends of a span (motion begins before the DVL shows it; settling)
    dvl_noise_density: 1.8e-3     # m/s/sqrt(Hz), white velocity noise (5 mm/s per sample at 8 Hz)
    dvl_bias_m_s: 2.0e-3          # per-axis systematic velocity error (scale, misalignment); grows linearly in time
    dvl_max_gap_s: 1.0            # no link across a DVL (or IMU) dropout longer than this
    pose_max_gap_s: 600.0         # pose odometry (a TagSLAM project's odom_topic; used without a DVL chain):
                                  # no link across a gap in its stream longer than this. TagSLAM links two
                                  # consecutive messages (or fake-odometry frames) whatever the gap: as max_link_s
    max_link_s: 600.0             # consecutive keyframes further apart in time are not linked
    relinearize_bias_rad_s: 1.0e-4  # re-integrate the links at the solved bias while it moves more than this
    max_relinearizations: 3
    init_solve_every: 150         # incremental initialisation: solve the graph placed so far after this many
                                  # keyframes placed by dead reckoning...
    init_solve_iterations: 10     # ...with this many solver iterations
    loop_closure_min_s: 10.0      # a chained keyframe that sees a placed tag no placed keyframe within this time
                                  # has seen closes a loop: placed from vision, graph solved at once
    max_residual_rms: 3.0         # consistency check: final whitened odometry residual RMS above this means the
                                  # chain disagrees with the tags; the map is rebuilt without odometry (reported)
    max_rejected_fraction: 0.1    # ...as it is when the pre-graph gate drops more than this fraction of the usable
                                  # observations (a bent chain sheds the views that contradict it)
  net_prior:                      # optional section: tags mounted on the net (recording setup.net) stay on it
    enabled: true                 # applies only when the recording states the net (netpen survey writes it)
    position_sigma_m: 0.05        # across the panel plane: a real net bulges and its mounts tilt
    normal_sigma_deg: 3.0         # the tag's face normal against the panel's normal
    max_distance_m: 0.5           # a tag is held to the nearest panel within this horizontal distance
    depth_margin_m: 0.5           # ...and within the net's depth range widened by this
  priors:                         # optional section: pose priors of static bodies (TagSLAM projects, docs/tagslam.md)
    align_gate_m: 0.1             # aligning the unanchored map onto the priors: a prior tag agrees within this
    tag_warn_ratio: 3.0           # a prior tag reprojecting worse than this x the median tag RMS is reported
    tag_min_px: 0.5               # ...and worse than this
  extrinsics_init:                # optional section: cameras without a known mount, placed from the data
    support_m: 0.03               # two views' proposals of X_rig_cam agree within this...
    support_deg: 3.0              # ...and this
    min_support: 3                # proposals that must agree before the camera is placed
  solver:
    optimize_extrinsics: false    # refine T_rig_camera of cameras 1..N-1 (camera 0 defines the rig)
    compute_covariance: true      # tag covariance (ceres::Covariance) -> position/rotation_noise
    max_iterations: 100
    num_threads: 2
