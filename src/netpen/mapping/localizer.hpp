#pragma once
// Map-based localization: one DetectionFrame + the fixed TagMap -> X_WG with covariance.
//
// Per frame:
//  1. Observations with non-finite corners, too high a Hamming distance or too low a decision
//     margin are dropped (counted); tags absent from the map are ignored (counted).
//  2. Hypotheses: each known tag gives two rig poses (its two IPPE solutions through the map and
//     X_GC); the recent previous estimate is a hypothesis too. Each hypothesis is scored by
//     how many tags reproject within `consensus_px` (ideal pixels). The best-supported one wins;
//     ties break on (a) closeness to the previous estimate when it is recent, else (b) tilt against
//     the gravity hint (the vehicle is passively level), else (c) total error. Tags outside the
//     consensus are rejected (counted) — a moved or spoofed tag does not move the estimate.
//     With a single tag this is the planar-flip decision, made by the previous estimate or gravity
//     (which only helps when the flip tilts the rig: a wall tag seen from the side flips in yaw).
//     If neither decides and the other solution's chi2 exceeds the best one's by less than
//     `min_flip_chi2_gap`, the frame gives no pose (counted) rather than a coin-flip pose. The
//     previous estimate only votes between the two IPPE branches; the refinement starts from the
//     chosen branch, so a single-tag estimate cannot drift from one basin into the other.
//  3. Refinement: a small Ceres problem over all consensus corners (8 residuals per tag, whitened
//     through the distortion Jacobian, see internal/pinhole.hpp) with a robust loss; a tag whose RMS
//     after the solve exceeds `reject_px` is dropped and the solve repeated.
//  4. Covariance: (J^T J)^-1 of the refinement in the tangent space, 6x6 [rotation error (rad,
//     right-multiplied), position (m)] as core/msgs.hpp documents; J is Ceres' robustified Jacobian
//     at the solution (the quantity ceres::Covariance computes; see internal::refine_rig_pose for why
//     the 6x6 inverse is done directly). With `chi2_inflation_min_dof` > 0, at least that many
//     degrees of freedom (8 per tag - 6), and a fit the noise model rejects (chi2 above its
//     `chi2_inflation_quantile` for those dof: noise larger than corner_sigma_px, or a map error),
//     this corner part is multiplied by the reduced chi-square chi2/dof. A fit the model explains is
//     left alone, so a right noise model keeps its NEES of about 6. With `map_uncertainty`, the
//     map's own error is added: sum_j A_j Sigma_tag_j A_j^T from each used tag's sigmas in the map
//     (internal/pose_uncertainty.hpp). The sum is then scaled by `covariance_scale`.
// Warm start: with two or more tags and a recent previous estimate that every tag reproduces within
// `consensus_px`, step 2's search would pick the previous estimate anyway, so its per-tag IPPE is
// skipped and the refinement starts there (stats().frames_warm_started).
// No I/O, no clock: time comes from the frame. One instance per vehicle, frames in time order.
#include <optional>
#include <string>
#include <vector>

#include "netpen/core/msgs.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::io {
class YamlNode;
}
namespace netpen::mapping::internal {
struct RigCornersResidual;
struct RigSolveResult;
struct TagPrior;
}

namespace netpen::mapping {

enum class RobustLoss { kNone, kHuber, kCauchy };

struct LocalizerParams {
  double corner_sigma_px = 0.5;       // 1-sigma corner noise (distorted pixels)
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale = 2.0;            // in units of sigma (whitened residual)
  int max_hamming = 0;
  double min_decision_margin = 0.0;
  double consensus_px = 5.0;          // a tag supports a hypothesis if its corner RMS is below this
  double reject_px = 2.5;             // after refinement, a tag above this RMS is dropped
  double prev_max_age_s = 0.5;        // the previous estimate is a hypothesis/tie-breaker if this recent
  double prev_max_rotation_deg = 15;  // ...and the flip candidate within this of it
  double max_tilt_deg = 30.0;         // hypotheses tilted more than this from the gravity hint are dropped
  double min_flip_chi2_gap = 16.0;    // single tag, flip undecided otherwise: needed chi2 gap between the IPPE branches
  int max_iterations = 10;
  double covariance_scale = 1.0;      // inflate the reported covariance (e.g. for unmodelled errors)
  bool map_uncertainty = true;        // add the map's tag-pose uncertainty to the covariance
  int chi2_inflation_min_dof = 10;    // scale by the reduced chi2 from this many dof; 0 = never
  double chi2_inflation_quantile = 0.95;  // ...when chi2 exceeds this quantile of its distribution
};

// Parses a `localizer:` section (config/mapping/localizer.yaml documents every key).
LocalizerParams parse_localizer_params(const io::YamlNode& node);
LocalizerParams load_localizer_params(const std::string& path);  // file with a top-level `localizer:`

struct LocalizerStats {
  long frames = 0;
  long frames_localized = 0;
  long frames_without_known_tags = 0;
  long frames_failed = 0;              // known tags but no acceptable solution
  long observations_invalid = 0;       // NaN corners, hamming/margin gates, degenerate geometry
  long tags_unknown = 0;               // id not in the map
  long tags_rejected = 0;              // disagree with the consensus or with the refined pose
  long tags_used = 0;
  long single_tag_frames = 0;
  long flips_by_previous = 0;          // single-tag flip decided by the previous estimate
  long flips_by_gravity = 0;           // ... by the gravity hint
  long flips_by_error = 0;             // ... by reprojection error alone (or both solutions agree)
  long frames_ambiguous = 0;           // single-tag frames whose flip could not be decided: no pose
  long frames_warm_started = 0;        // localized from the previous estimate without the IPPE search
  long frames_full_search = 0;         // localized through the IPPE hypotheses (frames_localized = sum)
  long frames_chi2_inflated = 0;       // covariance scaled up by the reduced chi2
  long map_covariance_failures = 0;    // the map term could not be computed (the pose is still given)
};

class Localizer {
 public:
  // cameras[i] serves DetectionFrame::camera_index == i. Throws std::invalid_argument on an
  // invalid map or params.
  Localizer(const TagMap& map, std::vector<vision::CameraModel> cameras, LocalizerParams params = {});

  // Returns nothing when no map tag is usable in the frame (see stats()).
  std::optional<RigPoseMeasurement> localize(const DetectionFrame& frame);

  // The accelerometer's specific force in the rig frame (FRD), e.g. a low-passed IMU reading; used
  // to resolve flips. Without one the rig is assumed level (f = (0, 0, -g)).
  void set_gravity_hint(const Eigen::Vector3d& specific_force_rig_m_s2);
  // Forgets the previous estimate (e.g. after a relocalisation).
  void reset();

  const LocalizerStats& stats() const { return stats_; }
  const LocalizerParams& params() const { return params_; }

 private:
  // internal::refine_rig_pose from T0 over all `res`; updates stats and last_ on success.
  std::optional<RigPoseMeasurement> refine_with_rejection(const std::vector<internal::RigCornersResidual>& res,
                                                          const std::vector<internal::TagPrior>& tags,
                                                          const Pose3& T0, const DetectionFrame& frame);
  // The reported covariance of a solution (step 4 above).
  Matrix6d reported_covariance(const internal::RigSolveResult& r, const std::vector<internal::RigCornersResidual>& res,
                               const std::vector<internal::TagPrior>& tags);

  TagMap map_;
  std::vector<vision::CameraModel> cameras_;
  LocalizerParams params_;
  LocalizerStats stats_;
  Eigen::Vector3d up_rig_ = Eigen::Vector3d(0, 0, -1);  // unit specific force in the rig
  std::optional<RigPoseMeasurement> last_;
  double chi2_quantile_z_ = 0.0;  // the standard normal quantile of chi2_inflation_quantile
};

}  // namespace netpen::mapping
