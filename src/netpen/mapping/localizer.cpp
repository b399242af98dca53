#include "netpen/mapping/localizer.hpp"

#include <cmath>
#include <stdexcept>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/internal/pose_uncertainty.hpp"
#include "netpen/mapping/internal/rig_pose_solver.hpp"

namespace netpen::mapping {

namespace {

// The search's and the refinement's options, from the localizer's parameters.
internal::RigSolveOptions rig_solve_options(const LocalizerParams& p, const Eigen::Vector3d& up_rig,
                                          const std::optional<Pose3>& previous) {
  internal::RigSolveOptions opt;
  opt.loss = static_cast<internal::RobustLossKind>(p.loss);
  opt.loss_scale = p.loss_scale;
  opt.sigma_px = p.corner_sigma_px;
  opt.consensus_px = p.consensus_px;
  opt.reject_px = p.reject_px;
  opt.max_iterations = p.max_iterations;
  opt.prev_max_rotation_rad = deg_to_rad(p.prev_max_rotation_deg);
  opt.max_tilt_rad = deg_to_rad(p.max_tilt_deg);
  opt.up_rig = up_rig;
  opt.min_flip_chi2_gap = p.min_flip_chi2_gap;
  opt.previous = previous;
  return opt;
}

// Each observation's tag pose and its 1-sigma from the map (diagonal: the map file holds sigmas).
std::vector<internal::TagPrior> tag_priors(const TagMap& map, const std::vector<internal::RigObs>& obs) {
  std::vector<internal::TagPrior> out;
  out.reserve(obs.size());
  for (const internal::RigObs& o : obs) {
    internal::TagPrior p;
    p.X_WT = o.X_WT;
    if (const MapTag* t = map.find(o.id)) {
      p.covariance.diagonal().head<3>() = t->rotation_sigma_rad.cwiseAbs2();
      p.covariance.diagonal().tail<3>() = t->position_sigma_m.cwiseAbs2();
    }
    out.push_back(p);
  }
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
  p.map_uncertainty = node.get_bool("map_uncertainty");
  p.chi2_inflation_min_dof = node.get_int("chi2_inflation_min_dof", io::Range::closed(0, 100000));
  p.chi2_inflation_quantile = node.get_double("chi2_inflation_quantile", io::Range::closed(0.5, 0.999999));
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
      !(params_.reject_px > 0) || params_.max_iterations < 1 || !(params_.covariance_scale > 0) ||
      params_.chi2_inflation_min_dof < 0 ||
      !(params_.chi2_inflation_quantile >= 0.5 && params_.chi2_inflation_quantile < 1.0)) {
    throw std::invalid_argument("Localizer: invalid parameters");
  }
  // The standard normal quantile z with Phi(z) = chi2_inflation_quantile, by bisection on erfc.
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < params_.chi2_inflation_quantile ? lo : hi) = mid;
  }
  chi2_quantile_z_ = 0.5 * (lo + hi);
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
  std::vector<internal::RigObs> obs;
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
    internal::RigObs o;
    o.camera = frame.camera_index;
    o.X_WT = mt->X_WT;
    o.size_m = mt->size_m;
    if (!internal::prepare_rig_corners(cam, t, params_.corner_sigma_px, &o)) {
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
    previous = last_->X_WG;
  }

  // Warm start (two or more tags, a recent previous estimate that every tag agrees with): this is
  // the hypothesis the full search below would pick — it has the most support, and among fully
  // supported hypotheses the one closest to the previous estimate wins — so the per-tag IPPE
  // candidates, which only serve that search, are not computed. Single-tag frames never take this
  // path: there the previous estimate only votes between the IPPE branches (see localizer.hpp).
  if (previous && obs.size() >= 2 &&
      internal::tilt_rad(previous->linear(), up_rig_) <= deg_to_rad(params_.max_tilt_deg)) {
    std::vector<internal::RigCornersResidual> res;
    res.reserve(obs.size());
    bool all_agree = true;
    for (const auto& o : obs) {
      res.push_back(internal::make_rig_residual(o, cam));
      all_agree = all_agree && internal::whitened_rms_px(res.back(), *previous, params_.corner_sigma_px) < params_.consensus_px;
    }
    if (all_agree) {
      if (auto m = refine_with_rejection(res, tag_priors(map_, obs), *previous, frame)) return m;
    }
  }

  // Full search: every tag's two IPPE solutions (vision::estimate_tag_pose) as hypotheses.
  std::vector<internal::RigObs> cand_obs;
  cand_obs.reserve(obs.size());
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (!internal::tag_pose_candidates(cam, *src[i], obs[i].size_m, &obs[i].cand)) {
      ++stats_.observations_invalid;
      continue;
    }
    cand_obs.push_back(obs[i]);
  }
  if (cand_obs.empty()) {
    ++stats_.frames_failed;
    return std::nullopt;
  }
  const internal::RigSolveOptions opt = rig_solve_options(params_, up_rig_, previous);
  const internal::RigSolveResult r = internal::solve_rig_pose(cand_obs, cameras_, opt);
  if (cand_obs.size() == 1) ++stats_.single_tag_frames;
  if (r.flip == internal::FlipRule::kAmbiguous) {
    ++stats_.frames_ambiguous;
    return std::nullopt;
  }
  if (!r.ok) {
    ++stats_.frames_failed;
    stats_.tags_rejected += static_cast<long>(cand_obs.size());
    return std::nullopt;
  }
  switch (r.flip) {
    case internal::FlipRule::kPrevious: ++stats_.flips_by_previous; break;
    case internal::FlipRule::kGravity: ++stats_.flips_by_gravity; break;
    case internal::FlipRule::kError: ++stats_.flips_by_error; break;
    case internal::FlipRule::kNotSingle:
    case internal::FlipRule::kAmbiguous:
      break;
  }
  stats_.tags_used += r.used_count;
  stats_.tags_rejected += static_cast<long>(cand_obs.size()) - r.used_count;
  ++stats_.frames_localized;
  ++stats_.frames_full_search;
  RigPoseMeasurement m;
  m.capture_stamp = frame.capture_stamp;
  m.delivery_stamp = frame.delivery_stamp;
  m.X_WG = r.X_WG;
  {
    std::vector<internal::RigCornersResidual> res;
    res.reserve(cand_obs.size());
    for (const auto& o : cand_obs) res.push_back(internal::make_rig_residual(o, cam));
    m.covariance = reported_covariance(r, res, tag_priors(map_, cand_obs));
  }
  m.tags_used = r.used_count;
  m.reprojection_rms_px = r.rms_px;
  last_ = m;
  return m;
}

Matrix6d Localizer::reported_covariance(const internal::RigSolveResult& r,
                                        const std::vector<internal::RigCornersResidual>& res,
                                        const std::vector<internal::TagPrior>& tags) {
  Matrix6d cov = r.covariance;
  const int dof = 8 * r.used_count - 6;
  if (params_.chi2_inflation_min_dof > 0 && dof >= params_.chi2_inflation_min_dof) {
    // The chi2 quantile by Wilson-Hilferty: (chi2/k)^(1/3) is about normal, mean 1 - 2/(9k),
    // variance 2/(9k) (within 1 % of the exact quantile from k = 10 on).
    const double k = dof, v = 2.0 / (9.0 * k);
    const double quantile = k * std::pow(1.0 - v + chi2_quantile_z_ * std::sqrt(v), 3);
    const double c2 = internal::chi2(res, r.used, r.X_WG);
    if (std::isfinite(c2) && c2 > quantile) {
      cov *= c2 / k;
      ++stats_.frames_chi2_inflated;
    }
  }
  if (params_.map_uncertainty) {
    Matrix6d S;
    if (internal::map_covariance(res, r.used, tags, r.X_WG, &S)) {
      cov += S;
    } else {
      ++stats_.map_covariance_failures;
    }
  }
  return cov * params_.covariance_scale;
}

std::optional<RigPoseMeasurement> Localizer::refine_with_rejection(
    const std::vector<internal::RigCornersResidual>& res, const std::vector<internal::TagPrior>& tags, const Pose3& T0,
    const DetectionFrame& frame) {
  const internal::RigSolveResult r =
      internal::refine_rig_pose(res, std::vector<bool>(res.size(), true), T0, rig_solve_options(params_, up_rig_, std::nullopt));
  if (!r.ok) return std::nullopt;
  stats_.tags_used += r.used_count;
  stats_.tags_rejected += static_cast<long>(res.size()) - r.used_count;
  ++stats_.frames_localized;
  ++stats_.frames_warm_started;
  RigPoseMeasurement m;
  m.capture_stamp = frame.capture_stamp;
  m.delivery_stamp = frame.delivery_stamp;
  m.X_WG = r.X_WG;
  m.covariance = reported_covariance(r, res, tags);
  m.tags_used = r.used_count;
  m.reprojection_rms_px = r.rms_px;
  last_ = m;
  return m;
}

}  // namespace netpen::mapping
