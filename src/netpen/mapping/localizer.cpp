#include "netpen/mapping/localizer.hpp"

#include <algorithm>
#include <limits>
#include <memory>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <ceres/autodiff_cost_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/detail.hpp"

namespace netpen::mapping {

namespace {

// The corner part of detail::prepare_rig_obs (finite corners, lens whitening, degenerate quads),
// without the per-tag IPPE: a warm-started frame does not need the tag's own pose candidates.
bool prepare_corners(const vision::CameraModel& camera, const TagObservation& t, double sigma_px, detail::RigObs* o) {
  for (int i = 0; i < 4; ++i) {
    if (!t.corners_px[i].allFinite() || !t.corners_undistorted_px[i].allFinite()) return false;
  }
  o->ideal_px = t.corners_undistorted_px;
  o->id = t.id;
  for (int i = 0; i < 4; ++i) {
    if (!detail::corner_whitening(camera, o->ideal_px[i], sigma_px, &o->W[i])) return false;
  }
  const Eigen::Vector2d d1 = o->ideal_px[2] - o->ideal_px[0];
  const Eigen::Vector2d d2 = o->ideal_px[3] - o->ideal_px[1];
  return std::abs(d1.x() * d2.y() - d1.y() * d2.x()) >= 4.0;
}

struct Refined {
  bool ok = false;
  Pose3 T = Pose3::Identity();
  Matrix6d cov = Matrix6d::Identity();
};

// Ceres refinement of the rig pose over the used observations, and its covariance.
//
// Covariance: the same quantity ceres::Covariance (DENSE_SVD, loss applied) returns for this
// problem, (J^T J)^-1 in the tangent space [dtheta (right), dp], with J the robustified Jacobian at
// the solution. J comes from Ceres (Problem::EvaluateResidualBlock, manifold and loss applied); only
// the 6x6 inverse is done here with Eigen, because ceres::Covariance's set-up (block structure,
// sparse bookkeeping, an SVD through its generic path) cost more than the whole solve of this
// 6-unknown problem. As with DENSE_SVD's default, a reciprocal condition number below 1e-14 is a
// rank-deficient problem: no covariance, no pose.
Refined refine(const std::vector<detail::RigCornersResidual>& res, const std::vector<bool>& use, const Pose3& T0,
               const LocalizerParams& params, const ceres::Solver::Options& so) {
  Refined out;
  auto q = detail::to_qstore(T0.linear());
  Eigen::Vector3d p = T0.translation();
  ceres::Problem::Options popt;
  // The manifold and the loss outlive the problem (declared first); the problem owns the costs.
  detail::RightQuaternionManifold manifold;
  std::unique_ptr<ceres::LossFunction> loss(
      detail::make_loss(static_cast<detail::RobustLossKind>(params.loss), params.loss_scale));
  popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  problem.AddParameterBlock(q.data(), 4, &manifold);
  problem.AddParameterBlock(p.data(), 3);
  using Cost = ceres::AutoDiffCostFunction<detail::RigCornersResidual, 8, 4, 3>;
  std::vector<ceres::ResidualBlockId> blocks;
  for (std::size_t i = 0; i < res.size(); ++i) {
    if (!use[i]) continue;
    blocks.push_back(problem.AddResidualBlock(new Cost(new detail::RigCornersResidual(res[i])), loss.get(), q.data(),
                                              p.data()));
  }
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return out;
  out.T = make_pose(detail::from_qstore(q.data()), p);
  if (!out.T.matrix().allFinite()) return out;
  Matrix6d H = Matrix6d::Zero();
  for (ceres::ResidualBlockId b : blocks) {
    Eigen::Matrix<double, 8, 3, Eigen::RowMajor> Jq, Jp;
    double* jac[2] = {Jq.data(), Jp.data()};
    double cost = 0;
    if (!problem.EvaluateResidualBlock(b, /*apply_loss_function=*/true, &cost, nullptr, jac)) return out;
    Eigen::Matrix<double, 8, 6> J;
    J << Jq, Jp;
    H.noalias() += J.transpose() * J;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(H);
  if (eig.info() != Eigen::Success) return out;
  const Vector6d lambda = eig.eigenvalues();
  if (!(lambda(0) > 1e-14 * lambda(5))) return out;
  out.cov = eig.eigenvectors() * lambda.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  if (!out.cov.allFinite()) return out;
  out.ok = true;
  return out;
}

}  // namespace

LocalizerParams parse_localizer_params(const io::YamlNode& node) {
  LocalizerParams p;
  p.corner_sigma_px = node.get_double("corner_sigma_px", io::Range::positive());
  const std::string loss = node.get_enum("robust_loss", {"none", "huber", "cauchy"});
  p.loss = loss == "huber" ? RobustLoss::kHuber : loss == "cauchy" ? RobustLoss::kCauchy : RobustLoss::kNone;
  p.loss_scale = node.get_double("loss_scale", io::Range::positive());
  p.max_hamming = node.get_int("max_hamming", io::Range::closed(0, 10));
  p.min_decision_margin = node.get_double("min_decision_margin", io::Range::non_negative());
  p.consensus_px = node.get_double("consensus_px", io::Range::positive());
  p.reject_px = node.get_double("reject_px", io::Range::positive());
  p.prev_max_age_s = node.get_double("prev_max_age_s", io::Range::non_negative());
  p.prev_max_rotation_deg = node.get_double("prev_max_rotation_deg", io::Range::closed(0, 180));
  p.max_tilt_deg = node.get_double("max_tilt_deg", io::Range::closed(0, 180));
  p.min_flip_chi2_gap = node.get_double("min_flip_chi2_gap", io::Range::non_negative());
  p.max_iterations = node.get_int("max_iterations", io::Range::closed(1, 1000));
  p.covariance_scale = node.get_double("covariance_scale", io::Range::positive());
  node.expect_done();
  return p;
}

LocalizerParams load_localizer_params(const std::string& path) {
  const io::YamlNode root = io::YamlNode::load_file(path);
  const LocalizerParams p = parse_localizer_params(root.at("localizer"));
  root.expect_done();
  return p;
}

Localizer::Localizer(const TagMap& map, std::vector<vision::CameraModel> cameras, LocalizerParams params)
    : map_(map), cameras_(std::move(cameras)), params_(params) {
  map_.validate();
  if (cameras_.empty()) throw std::invalid_argument("Localizer: at least one camera is required");
  if (!(params_.corner_sigma_px > 0) || !(params_.loss_scale > 0) || !(params_.consensus_px > 0) ||
      !(params_.reject_px > 0) || params_.max_iterations < 1 || !(params_.covariance_scale > 0)) {
    throw std::invalid_argument("Localizer: invalid parameters");
  }
}

void Localizer::set_gravity_hint(const Eigen::Vector3d& f) {
  // A bad IMU value must not poison the flip decision: keep the last good hint.
  if (f.allFinite() && f.norm() > 1.0) up_rig_ = f.normalized();
}

void Localizer::reset() { last_.reset(); }

std::optional<RigPoseMeasurement> Localizer::localize(const DetectionFrame& frame) {
  ++stats_.frames;
  if (frame.camera_index < 0 || frame.camera_index >= static_cast<int>(cameras_.size())) {
    stats_.observations_invalid += static_cast<long>(frame.tags.size());
    ++stats_.frames_failed;
    return std::nullopt;
  }
  const vision::CameraModel& cam = cameras_[static_cast<std::size_t>(frame.camera_index)];
  std::vector<detail::RigObs> obs;
  std::vector<const TagObservation*> src;  // the detection behind each obs (for its IPPE, if needed)
  obs.reserve(frame.tags.size());
  src.reserve(frame.tags.size());
  for (const TagObservation& t : frame.tags) {
    if (t.hamming > params_.max_hamming || !(t.decision_margin >= params_.min_decision_margin)) {
      ++stats_.observations_invalid;
      continue;
    }
    const MapTag* mt = map_.find(t.id);
    if (!mt) {
      ++stats_.tags_unknown;
      continue;
    }
    detail::RigObs o;
    o.camera = frame.camera_index;
    o.T_map_tag = mt->T_map_tag;
    o.size_m = mt->size_m;
    if (!prepare_corners(cam, t, params_.corner_sigma_px, &o)) {
      ++stats_.observations_invalid;
      continue;
    }
    obs.push_back(o);
    src.push_back(&t);
  }
  if (obs.empty()) {
    ++stats_.frames_without_known_tags;
    return std::nullopt;
  }
  std::optional<Pose3> previous;
  if (last_ && frame.capture_stamp >= last_->capture_stamp &&
      to_seconds(frame.capture_stamp - last_->capture_stamp) <= params_.prev_max_age_s) {
    previous = last_->T_map_rig;
  }

  // Warm start (two or more tags, a recent previous estimate that every tag agrees with): this is
  // the hypothesis the full search below would pick — it has the most support, and among fully
  // supported hypotheses the one closest to the previous estimate wins — so the per-tag IPPE
  // candidates, which only serve that search, are not computed. Single-tag frames never take this
  // path: there the previous estimate only votes between the IPPE branches (see localizer.hpp).
  if (previous && obs.size() >= 2 &&
      detail::tilt_rad(previous->linear(), up_rig_) <= deg_to_rad(params_.max_tilt_deg)) {
    std::vector<detail::RigCornersResidual> res;
    res.reserve(obs.size());
    bool all_agree = true;
    for (const auto& o : obs) {
      res.push_back(detail::make_rig_residual(o, cam));
      all_agree = all_agree && detail::whitened_rms_px(res.back(), *previous, params_.corner_sigma_px) < params_.consensus_px;
    }
    if (all_agree) {
      if (auto m = refine_with_rejection(res, *previous, frame)) return m;
    }
  }

  // Full search: every tag's two IPPE solutions (vision::estimate_tag_pose) as hypotheses.
  std::vector<detail::RigObs> cand_obs;
  cand_obs.reserve(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (!detail::tag_pose_candidates(cam, *src[i], obs[i].size_m, &obs[i].cand)) {
      ++stats_.observations_invalid;
      continue;
    }
    cand_obs.push_back(obs[i]);
  }
  if (cand_obs.empty()) {
    ++stats_.frames_failed;
    return std::nullopt;
  }
  detail::RigSolveOptions opt;
  opt.loss = static_cast<detail::RobustLossKind>(params_.loss);
  opt.loss_scale = params_.loss_scale;
  opt.sigma_px = params_.corner_sigma_px;
  opt.consensus_px = params_.consensus_px;
  opt.reject_px = params_.reject_px;
  opt.max_iterations = params_.max_iterations;
  opt.prev_max_rotation_rad = deg_to_rad(params_.prev_max_rotation_deg);
  opt.max_tilt_rad = deg_to_rad(params_.max_tilt_deg);
  opt.up_rig = up_rig_;
  opt.min_flip_chi2_gap = params_.min_flip_chi2_gap;
  opt.previous = previous;
  // The search's own pose and covariance are replaced by refine_with_rejection's below only for
  // multi-tag frames; single-tag frames keep solve_rig_pose's whole decision.
  const detail::RigSolveResult r = detail::solve_rig_pose(cand_obs, cameras_, opt);
  if (cand_obs.size() == 1) ++stats_.single_tag_frames;
  if (r.flip == detail::FlipRule::kAmbiguous) {
    ++stats_.frames_ambiguous;
    return std::nullopt;
  }
  if (!r.ok) {
    ++stats_.frames_failed;
    stats_.tags_rejected += static_cast<long>(cand_obs.size());
    return std::nullopt;
  }
  switch (r.flip) {
    case detail::FlipRule::kPrevious: ++stats_.flips_by_previous; break;
    case detail::FlipRule::kGravity: ++stats_.flips_by_gravity; break;
    case detail::FlipRule::kError: ++stats_.flips_by_error; break;
    case detail::FlipRule::kNotSingle:
    case detail::FlipRule::kAmbiguous:
      break;
  }
  stats_.tags_used += r.used_count;
  stats_.tags_rejected += static_cast<long>(cand_obs.size()) - r.used_count;
  ++stats_.frames_localized;
  ++stats_.frames_full_search;
  RigPoseMeasurement m;
  m.capture_stamp = frame.capture_stamp;
  m.delivery_stamp = frame.delivery_stamp;
  m.T_map_rig = r.T_map_rig;
  m.covariance = r.covariance * params_.covariance_scale;
  m.tags_used = r.used_count;
  m.reprojection_rms_px = r.rms_px;
  last_ = m;
  return m;
}

std::optional<RigPoseMeasurement> Localizer::refine_with_rejection(
    const std::vector<detail::RigCornersResidual>& res, const Pose3& T0, const DetectionFrame& frame) {
  // As detail::solve_rig_pose after its hypothesis: refine over the tags in consensus, drop those
  // above reject_px, repeat until the set settles (at most 3 rounds, then one last solve).
  const ceres::Solver::Options so = detail::rig_solver_options(params_.max_iterations);
  const std::size_t n = res.size();
  std::vector<bool> use(n, true);
  Pose3 T = T0;
  Refined r;
  bool settled = false;
  for (int round = 0; round < 3 && !settled; ++round) {
    r = refine(res, use, T, params_, so);
    if (!r.ok) return std::nullopt;
    T = r.T;
    std::vector<bool> keep(n, false);
    for (std::size_t j = 0; j < n; ++j) keep[j] = detail::whitened_rms_px(res[j], T, params_.corner_sigma_px) < params_.reject_px;
    settled = keep == use;
    use = keep;
    if (std::none_of(use.begin(), use.end(), [](bool b) { return b; })) return std::nullopt;
  }
  if (!settled) {
    r = refine(res, use, T, params_, so);
    if (!r.ok) return std::nullopt;
    T = r.T;
  }
  double sum = 0;
  int used = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (!use[j]) continue;
    const double e = detail::whitened_rms_px(res[j], T, params_.corner_sigma_px);
    sum += e * e;
    ++used;
  }
  stats_.tags_used += used;
  stats_.tags_rejected += static_cast<long>(n) - used;
  ++stats_.frames_localized;
  ++stats_.frames_warm_started;
  RigPoseMeasurement m;
  m.capture_stamp = frame.capture_stamp;
  m.delivery_stamp = frame.delivery_stamp;
  m.T_map_rig = T;
  m.covariance = r.cov * params_.covariance_scale;
  m.tags_used = used;
  m.reprojection_rms_px = used ? std::sqrt(sum / used) : 0.0;
  last_ = m;
  return m;
}

}  // namespace netpen::mapping
