#pragma once
// Batch tag-map building from a survey recording, on Ceres (TagSLAM's problem, solved differently).
//
// Pipeline (docs/mapping.md, "Map builder"):
//  1. Observations: gated (finite corners, Hamming, decision margin, minimum size in pixels), then
//     per-tag IPPE (both solutions) and the distortion whitening of every corner.
//  2. Rig epochs: detection frames with the same capture stamp (one per camera) share one rig pose.
//  3. Keyframes: an epoch is kept if it sees a tag no keyframe has seen yet, if its tag set differs
//     from the last keyframe's, or if the rig moved by `min_translation_m` / `min_rotation_deg`
//     (measured through a commonly seen tag) or `max_interval_s` passed. This bounds the problem
//     by the survey's motion rather than its frame count.
//  4. Initialisation, best observations first: from the anchor (reference tag, else the first
//     keyframe), a priority queue over keyframe<->tag edges ordered by observation quality (image
//     size and IPPE ambiguity ratio) alternately places unknown keyframes (robust multi-tag solve,
//     flip resolved by IMU gravity) and unknown tags (from their best observation).
//  5. Consistency check before the graph (TagSLAM's subgraph check, done per observation): each
//     observation must reproject within `init_reject_px` against the initialised keyframe and tag;
//     an observation that does not (wrong id, moved tag, the wrong flip) never enters the graph.
//  6. Batch solve: variables rig poses at keyframes, tag poses, optionally the extrinsics of cameras
//     1..N-1 (camera 0 defines the rig). Residuals: 8 corner reprojections per observation, whitened
//     through the distortion Jacobian, with a Huber or Cauchy loss at `loss_scale` sigmas. Priors:
//     depth sensor on rig z, IMU gravity on roll/pitch. Gauge: the reference tag held at its given
//     pose, or the first keyframe held at its initial pose. Schur elimination of the rig poses.
//     Odometry (when the recording has a DVL stream): a relative-pose residual between consecutive
//     keyframes from gyro + DVL dead reckoning, with a piecewise-constant gyro bias (segments tied
//     by its random walk; priors from stationary spans); it also initialises, incrementally in
//     step 4, keyframes and tags that no co-visibility reaches. A final consistency check of the
//     odometry residuals falls back to the vision-only map when the chain disagrees with the tags.
//  7. Post-solve gate: observations with corner RMS above `reject_px` are removed, solve again.
//  8. Report per tag: observations used, reprojection RMS; tag covariance (internal/marginal_covariance.hpp: the rig poses marginalised; ceres::Covariance's quantity).
// No I/O, no threads beyond Ceres' own (num_threads), no clock.
#include <optional>
#include <string>
#include <vector>

#include "netpen/core/pose.hpp"
#include "netpen/mapping/localizer.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/mapping/tag_map.hpp"

namespace netpen::io {
class YamlNode;
}
namespace netpen::mapping::internal {
struct PreparedObsCache;
}

namespace netpen::mapping {

struct MapBuilderParams {
  // Tag sizes: tag_sizes_m, else the recording's setup.tag_sizes_m, else default_tag_size_m.
  double default_tag_size_m = 0.1;
  std::vector<std::pair<int, double>> tag_sizes_m;
  // Gauge: the reference tag's id and pose in the map (NED). id < 0: the recording's
  // setup.reference_tag if it states one, else the first keyframe anchors the map.
  int reference_tag_id = -1;
  Pose3 T_map_reference_tag = Pose3::Identity();

  double corner_sigma_px = 0.5;
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale = 2.0;  // sigmas
  int max_hamming = 0;
  double min_decision_margin = 0.0;
  double min_tag_size_px = 12.0;   // shortest tag edge in the image

  double min_translation_m = 0.05;
  double min_rotation_deg = 5.0;
  double max_interval_s = 2.0;

  double init_reject_px = 15.0;    // pre-graph consistency gate
  double reject_px = 3.0;          // post-solve gate
  double max_tilt_deg = 30.0;      // keyframe initialisation: hypotheses tilted beyond this vs IMU are dropped
  // Keyframe initialisation: the placed keyframe nearest in time within this votes on a single tag's
  // planar flip (as the localizer's previous estimate); 0: off (decided by gravity, then chi2).
  double flip_neighbour_max_s = 0.0;
  // Re-placement by consensus draws each tag's candidate poses from at most this many of its best
  // placed views (0: all; the scoring is quadratic in a tag's views).
  int consensus_candidate_views = 0;

  bool use_depth_prior = true;
  double depth_sigma_m = 0.003;
  Eigen::Vector3d depth_sensor_in_rig_m = Eigen::Vector3d::Zero();
  double depth_max_gap_s = 0.2;

  bool use_gravity_prior = true;
  double gravity_sigma_deg = 1.0;
  double gravity_window_s = 0.1;       // IMU samples averaged either side of the keyframe stamp
  double gravity_max_deviation_m_s2 = 0.3;  // skip windows where |f| departs from g by more (accelerating)
  double gravity_m_s2 = 9.81;

  // Odometry (dead reckoning) links between consecutive keyframes: gyro-integrated rotation and
  // DVL velocity (rig frame) rotated along and integrated for translation. Skipped when the
  // recording has no DVL stream. Noise figures are those of the sensors' datasheets (the sim's
  // defaults); the link covariance grows with the integrated time and distance (docs/mapping.md).
  struct Odometry {
    bool enabled = true;  // skipped anyway without a DVL stream
    double gyro_noise_density = 1.7e-4;     // rad/s/sqrt(Hz) (angle random walk)
    double gyro_bias_random_walk = 2.0e-5;  // rad/s^2/sqrt(Hz)
    double gyro_bias_sigma_rad_s = 5.0e-3;  // prior on the constant bias without a stationary start
    double stationary_min_s = 5.0;          // a stationary start at least this long gives a bias estimate
    double stationary_max_speed_m_s = 0.03; // "stationary": every valid DVL speed below this
    double stationary_trim_s = 1.0;         // dropped from its end: motion starts before the DVL shows it
    double dvl_noise_density = 1.8e-3;      // m/s/sqrt(Hz) (white velocity noise: 5 mm/s at 8 Hz)
    double dvl_bias_m_s = 2.0e-3;           // per-axis systematic velocity error (scale, alignment)
    double dvl_max_gap_s = 1.0;             // no link across a DVL (or IMU) gap longer than this
    // Pose odometry (the recording's rig_odometry, used when there is no DVL chain): no link across
    // a gap in its stream longer than this; its links carry their own sigmas (recording.hpp).
    double pose_max_gap_s = 1.0;
    double max_link_s = 600.0;              // keyframes further apart are not linked
    double relinearize_bias_rad_s = 1.0e-4; // re-integrate at the solved bias while it moves more than this
    int max_relinearizations = 3;
    // The gyro bias is piecewise constant over segments of this length, consecutive segments tied by
    // the random-walk prior from gyro_bias_random_walk (0, or a zero random walk: one constant bias).
    double bias_segment_s = 60.0;
    // Incremental initialisation: after this many keyframes placed by dead reckoning, the graph
    // placed so far is solved (this many iterations) so that poses and bias are re-estimated
    // before chaining further.
    int init_solve_every = 150;
    int init_solve_iterations = 10;
    // A keyframe reached by the chain that sees a placed tag which no placed keyframe within this
    // time has seen closes a loop: it is placed from vision (the chain only decides the planar
    // flip) and the graph is solved at once, spreading the loop's error over the chain.
    double loop_closure_min_s = 10.0;
    // Consistency check: the final odometry links' whitened residual RMS above this means the
    // chain does not agree with the tags (a folded solution); the map is then rebuilt without
    // odometry (only what vision alone connects to the anchor) and the report says so.
    double max_residual_rms = 3.0;
    // ...or the pre-graph consistency gate dropping more than this fraction of the usable
    // observations (a bent chain sheds the views that contradict it instead of showing residuals).
    double max_rejected_fraction = 0.1;
  } odometry;

  // Net-mount prior (when the recording's setup states the net): a tag on the net (the setup's
  // net tag ids; any tag if it lists none) within max_distance_m of a net panel and inside the
  // net's depth range is taken as fixed to that panel, its centre the setup's tag offset in front
  // of the panel plane and its face normal along the panel's normal. With
  // sparse tags no frame sees two, so only dead reckoning links them; the prior keeps every tag
  // on the net the mission plans on, which bounds the chain's heading drift (docs/mapping.md).
  // The sigmas stand for how far a real net and its tag mounts depart from the design polygon.
  struct NetPrior {
    bool enabled = false;
    double position_sigma_m = 0.05;  // across the panel plane
    double normal_sigma_deg = 3.0;   // face normal against the panel normal
    double max_distance_m = 0.5;     // association gate: nearest panel within this (horizontal) distance
    double depth_margin_m = 0.5;     // ...and the tag within the net's depths widened by this
  } net_prior;

  // Pose priors and static rigid bodies (TagSLAM's bodies; docs/mapping.md, "Pose priors and bodies").
  // A pose with its 1-sigma noise in the pose's own frame (right-multiplied: R = R0 exp(dtheta),
  // p = p0 + R0 dp; GTSAM's local coordinates, TagSLAM's convention).
  struct PosePrior {
    Pose3 X = Pose3::Identity();
    Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Constant(1e-3);
    Eigen::Vector3d position_sigma_m = Eigen::Vector3d::Constant(1e-3);
  };
  // A tag fixed to a body at X_BT (its `pose` in the body, or a board layout), with that noise.
  struct BodyTag {
    int id = -1;
    PosePrior X_BT;
  };
  // A static body: one pose X_WB for all its tags; `prior` its surveyed world pose (map frame, NED).
  struct StaticBody {
    std::string name;
    std::optional<PosePrior> prior;
    std::vector<BodyTag> tags;
  };
  // With a prior on any body whose tags are observed, the gauge comes from the priors: the map is
  // built unanchored (first keyframe), moved onto the priors by the best-supported alignment, and
  // solved with every keyframe free; reference_tag_id must then be < 0.
  std::vector<StaticBody> bodies;
  // Surveyed measurements on tag points (TagSLAM's distance / coordinate / plane measurements;
  // internal/measurement_residuals.hpp): points in their tag's frame, 1-sigma in metres, each a
  // residual of the final solve (not of the initialisation). A coordinate is in the map frame, so
  // it is used only when that frame is set by the priors or a reference tag (not by the first
  // keyframe); a measurement of a tag that is not mapped is reported unused.
  struct DistanceMeasurement {
    std::string name;
    int tag_a = -1, tag_b = -1;
    Eigen::Vector3d p_Ta = Eigen::Vector3d::Zero(), p_Tb = Eigen::Vector3d::Zero();
    double distance_m = 0, sigma_m = 0;
  };
  struct CoordinateMeasurement {
    std::string name;
    int tag = -1;
    Eigen::Vector3d p_T = Eigen::Vector3d::Zero();
    Eigen::Vector3d direction_W = Eigen::Vector3d::UnitZ();  // unit, map frame (NED)
    double value_m = 0, sigma_m = 0;
  };
  std::vector<DistanceMeasurement> distance_measurements;
  std::vector<CoordinateMeasurement> coordinate_measurements;
  // Camera extrinsics prior (TagSLAM's camera_poses.yaml): X_GC with a square-root information
  // matrix S ([rotation, position] order). Cameras 1..N-1 with a prior are optimised under it (with
  // optimize_extrinsics); camera 0 is held at its X_GC as always.
  struct ExtrinsicsPrior {
    Pose3 X_GC = Pose3::Identity();
    Eigen::Matrix<double, 6, 6> sqrt_information = Eigen::Matrix<double, 6, 6>::Identity() * 1e3;
  };
  std::vector<std::optional<ExtrinsicsPrior>> extrinsics_priors;  // per camera, or empty
  // Cameras whose X_GC is unknown (not camera 0): initialised from the data (rig poses from the
  // calibrated cameras' map, consensus over the IPPE solutions of their views) and then optimised.
  std::vector<int> uncalibrated_cameras;
  double extrinsics_init_support_m = 0.03;      // a candidate X_GC supports another within this...
  double extrinsics_init_support_deg = 3.0;     // ...and this
  int extrinsics_init_min_support = 3;          // views that must agree before a camera is placed
  double prior_align_gate_m = 0.1;              // alignment onto the priors: a prior tag agrees within this
  // A prior tag is reported as contradicting its prior (MapBuildReport::suspect_prior_tags) when it
  // disagrees with the alignment onto the priors by more than prior_align_gate_m, when the gates
  // dropped most of its views, or when its reprojection RMS exceeds this many times the median of
  // the map's tags (and prior_tag_min_px).
  double prior_tag_warn_ratio = 3.0;
  double prior_tag_min_px = 0.5;

  bool optimize_extrinsics = false;    // cameras 1..N-1 only; camera 0 defines the rig
  bool compute_covariance = true;
  int max_iterations = 100;
  int num_threads = 2;
};

MapBuilderParams parse_map_builder_params(const io::YamlNode& node);
MapBuilderParams load_map_builder_params(const std::string& path);  // file with a top-level `map_builder:`

struct TagReport {
  int id = -1;
  int observations_seen = 0;     // detections in the whole recording
  int observations_used = 0;     // in the final graph (keyframes, after gates)
  double reprojection_rms_px = 0.0;
};

struct MapBuildReport {
  int reference_tag_id = -1;            // the gauge used (params, else the recording's setup); -1: first keyframe
  int frames = 0;
  int epochs = 0;
  int keyframes = 0;
  int keyframes_initialized = 0;
  int observations = 0;
  int observations_invalid = 0;
  int observations_rejected_init = 0;   // pre-graph consistency check
  int observations_rejected_solve = 0;  // post-solve gate
  int observations_used = 0;
  int depth_priors = 0;
  int gravity_priors = 0;
  int net_priors = 0;                   // tags held to a net panel (net-mount prior)
  int odometry_links = 0;               // relative-pose residuals in the final graph
  int keyframes_initialized_by_odometry = 0;  // placed by dead reckoning (no placed tag in view)
  bool gyro_bias_from_stationary_start = false;  // at least one stationary span gave a bias prior
  int stationary_spans = 0;
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();  // final estimate, mean over segments (odometry only)
  std::vector<std::pair<Time, Eigen::Vector3d>> gyro_bias_segments;  // (segment start, estimate)
  int relinearizations = 0;             // re-integrations at the solved bias
  int incremental_solves = 0;           // step 4 solves of the graph placed so far
  int loop_closures = 0;                // keyframes of the chain placed from a tag seen long before
  double odometry_residual_rms = 0.0;   // whitened, per component, final links
  bool odometry_rejected = false;       // inconsistent: the map was rebuilt without odometry
  int tags_unreached = 0;               // seen but never connected to the anchor
  double reprojection_rms_px = 0.0;
  int tags_without_covariance = 0;      // mapped tags (not the reference) without a covariance estimate:
                                        // compute_covariance off, or the marginal covariance failed
                                        // (rank-deficient, or over 1000 tags: internal/marginal_covariance.hpp)
  int solver_iterations = 0;
  double final_cost = 0.0;
  std::vector<TagReport> tags;          // by id
  std::vector<Pose3> camera_extrinsics; // final X_GC per camera
  // Per camera, for extrinsics the solve estimated (cameras 1..N-1 with optimize_extrinsics) and
  // ceres::Covariance could compute: the 6x6 covariance in [rotation (right perturbation, rad),
  // position (m, rig frame)] order; nullopt otherwise (camera 0, held cameras, compute_covariance off).
  std::vector<std::optional<Eigen::Matrix<double, 6, 6>>> camera_extrinsics_covariance;
  std::vector<std::pair<Time, Pose3>> keyframe_poses;  // X_WG at each keyframe
  std::string summary;                  // Ceres' brief report
  // Priors (MapBuilderParams::bodies): whether they set the gauge, the alignment's support, and per
  // prior tag its whitened prior error; tags that reproject far worse than the rest (see
  // prior_tag_warn_ratio), which contradict their prior.
  bool gauge_from_priors = false;
  int body_priors = 0;                   // body prior residuals in the final graph
  int tags_in_bodies = 0;                // tag-in-body residuals in the final graph
  int prior_alignment_support = 0;       // prior tags agreeing with the chosen alignment
  std::vector<int> suspect_prior_tags;
  std::vector<std::pair<std::string, Pose3>> body_poses;  // X_WB of each static body in the graph
  // Each surveyed measurement (MapBuilderParams::distance_measurements, then coordinate_measurements):
  // measured and final estimated value; unused ones with why.
  struct MeasurementReport {
    std::string name;
    bool distance = true;     // else a coordinate
    double measured_m = 0, sigma_m = 0;
    double estimated_m = 0;   // valid when used
    bool used = false;
    std::string why_unused;   // a tag not mapped; a coordinate without a map frame
  };
  std::vector<MeasurementReport> measurements;
  std::vector<int> cameras_initialized_from_data;         // uncalibrated cameras placed by consensus
  std::vector<int> cameras_unplaced;                      // uncalibrated cameras that could not be placed
};

class MapBuilder {
 public:
  explicit MapBuilder(MapBuilderParams params);
  // Throws std::runtime_error when the recording cannot give a map (no cameras, no usable
  // observations, the reference tag never seen, the solver failing).
  TagMap build(const SurveyRecording& rec, MapBuildReport* report = nullptr) const;
  const MapBuilderParams& params() const { return params_; }

 private:
  TagMap build_once(const SurveyRecording& rec, MapBuildReport* report, bool use_odometry,
                    internal::PreparedObsCache* cache = nullptr) const;
  // The recording with uncalibrated_cameras given an X_GC from the data (frames of those that could
  // not be placed removed); their indices in placed / unplaced.
  SurveyRecording place_uncalibrated_cameras(const SurveyRecording& rec, std::vector<int>* placed,
                                             std::vector<int>* unplaced, internal::PreparedObsCache* cache) const;
  MapBuilderParams params_;
};

}  // namespace netpen::mapping
