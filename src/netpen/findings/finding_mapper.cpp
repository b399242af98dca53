#include "netpen/findings/finding_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

namespace netpen::findings {

bool kinds_compatible(NetDamageKind a, NetDamageKind b) {
  const bool fa = a == NetDamageKind::kFouling;
  const bool fb = b == NetDamageKind::kFouling;
  return fa == fb;
}

FindingMapper::FindingMapper(const FindingsParams& params, const vision::CameraModel& camera, const NetFrame& net,
                             double band_top_m, double band_bottom_m)
    : params_(params),
      camera_(camera),
      net_(net),
      coverage_(net, params.coverage, band_top_m, band_bottom_m),
      fouling_(net.panel_count()) {}

std::vector<Finding> FindingMapper::confirmed() const {
  std::vector<Finding> out;
  for (const Finding& f : findings_)
    if (f.confirmed) out.push_back(f);
  return out;
}

cv::Mat crop_detection(const cv::Mat& image, const inspect::ImageDetection& d, const MergingParams& params,
                       Eigen::Vector2i* origin_px) {
  if (image.empty()) return {};
  double u0 = d.centroid_px.x(), u1 = u0, v0 = d.centroid_px.y(), v1 = v0;
  for (const Eigen::Vector2d& q : d.outline_px) {
    if (!q.allFinite()) continue;
    u0 = std::min(u0, q.x());
    u1 = std::max(u1, q.x());
    v0 = std::min(v0, q.y());
    v1 = std::max(v1, q.y());
  }
  const double mu = params.crop_margin * (u1 - u0);
  const double mv = params.crop_margin * (v1 - v0);
  u0 -= mu;
  u1 += mu;
  v0 -= mv;
  v1 += mv;
  const double half_min = 0.5 * params.crop_min_side_px;
  const double cu = 0.5 * (u0 + u1), cv_ = 0.5 * (v0 + v1);
  u0 = std::min(u0, cu - half_min);
  u1 = std::max(u1, cu + half_min);
  v0 = std::min(v0, cv_ - half_min);
  v1 = std::max(v1, cv_ + half_min);
  const int x0 = std::clamp(static_cast<int>(std::floor(u0)), 0, image.cols - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(v0)), 0, image.rows - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(u1)), x0 + 1, image.cols);
  const int y1 = std::clamp(static_cast<int>(std::ceil(v1)), y0 + 1, image.rows);
  cv::Mat crop = image(cv::Rect(x0, y0, x1 - x0, y1 - y0)).clone();
  const int side = std::max(crop.cols, crop.rows);
  if (side > params.crop_max_side_px) {
    const double s = static_cast<double>(params.crop_max_side_px) / side;
    cv::Mat small;
    cv::resize(crop, small, cv::Size(std::max(1, static_cast<int>(std::lround(crop.cols * s))),
                                     std::max(1, static_cast<int>(std::lround(crop.rows * s)))),
               0.0, 0.0, cv::INTER_AREA);
    crop = small;
  }
  if (origin_px) *origin_px = {x0, y0};
  return crop;
}

void FindingMapper::expire(Time now) {
  const Time timeout = from_seconds(params_.merging.candidate_timeout_s);
  const auto before = findings_.size();
  findings_.erase(std::remove_if(findings_.begin(), findings_.end(),
                                 [&](const Finding& f) { return !f.confirmed && now - f.last_seen > timeout; }),
                  findings_.end());
  counters_.candidates_expired += static_cast<int>(before - findings_.size());
}

void FindingMapper::count_looks(const CameraPoseEstimate& pose, Time stamp) {
  const Pose3 X_CW = pose.X_WC.inverse();
  const double focal_px = 0.5 * (camera_.intrinsics().fx + camera_.intrinsics().fy);
  for (Finding& f : findings_) {
    bool look = f.last_seen == stamp;  // seen in this frame
    if (!look) {
      const Eigen::Vector3d p_C = X_CW * net_.point_W_m(f.arc_m, f.depth_m);
      Eigen::Vector2d px;
      // A hole or a tear is measured only when its opening is wholly in view (openings touching the
      // border are not measured); fouling is graded cell by cell, so any part of it will do.
      const double half_px = f.kind == NetDamageKind::kFouling || !(p_C.z() > 0.0)
                                 ? 0.0
                                 : 0.5 * f.size_max_m * focal_px / p_C.z();
      look = p_C.z() > 0.0 && p_C.norm() <= params_.placement.max_range_m && camera_.project(p_C, &px) &&
             camera_.in_image(px, params_.merging.look_margin_px + half_px);
    }
    if (!look) continue;
    ++f.looks;
    if (f.recent_looks.empty() || f.recent_looks.back() != stamp) f.recent_looks.push_back(stamp);
  }
}

void FindingMapper::try_confirm(Finding& f, Time stamp) {
  const MergingParams& m = params_.merging;
  const Time window = from_seconds(m.confirm_window_s);
  while (!f.recent.empty() && stamp - f.recent.front() > window) f.recent.pop_front();
  while (!f.recent_looks.empty() && stamp - f.recent_looks.front() > window) f.recent_looks.pop_front();
  // Seen in too few of the frames that looked at it, over its whole life: not damage (or no longer).
  const bool rarely_seen = m.retract_below_rate > 0.0 && f.looks >= m.retract_min_looks &&
                           static_cast<double>(f.sightings) < m.retract_below_rate * static_cast<double>(f.looks);
  if (f.confirmed && rarely_seen) {
    f.confirmed = false;
    ++f.retractions;
    ++counters_.retracted;
    return;
  }
  if (rarely_seen) return;
  if (f.confirmed || f.last_seen != stamp || static_cast<int>(f.recent.size()) < m.confirm_sightings) return;
  const double looks = static_cast<double>(std::max(f.recent.size(), f.recent_looks.size()));
  if (static_cast<double>(f.recent.size()) < m.confirm_min_detection_rate * looks) {
    ++counters_.confirm_held_by_rate;
    return;
  }
  f.confirmed = true;
  f.confirmed_at = stamp;
  ++counters_.confirmed;
}

void FindingMapper::add_sighting(const inspect::ImageDetection& d, const Placement& p, Time stamp, const cv::Mat& image) {
  const MergingParams& m = params_.merging;
  // The gate: nearest compatible finding in Mahalanobis distance, with a floor on each axis' sigma.
  const Eigen::Matrix2d floor = m.gate_min_sigma_m * m.gate_min_sigma_m * Eigen::Matrix2d::Identity();
  Finding* best = nullptr;
  double best_d2 = m.gate_mahalanobis * m.gate_mahalanobis;
  for (Finding& f : findings_) {
    if (!kinds_compatible(f.kind, d.kind)) continue;
    const Eigen::Vector2d r(net_.arc_difference_m(p.at.arc_m, f.arc_m), p.at.depth_m - f.depth_m);
    const Eigen::Matrix2d S = f.covariance + p.covariance + floor;
    const double d2 = r.dot(S.inverse() * r);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = &f;
    }
  }
  const double w_size = 1.0 / (p.metres_per_px * p.metres_per_px);
  const int kind_index = static_cast<int>(d.kind);
  if (best == nullptr) {
    Finding f;
    f.id = next_id_++;
    f.kind = d.kind;
    f.panel = p.at.panel;
    f.arc_m = p.at.arc_m;
    f.depth_m = p.at.depth_m;
    f.covariance = p.covariance;
    f.size_m = p.size_m;
    f.size_max_m = p.size_m;
    f.area_m2 = p.area_m2;
    f.size_weight = w_size;
    f.first_seen = stamp;
    f.last_seen = stamp;
    f.best_score = d.score;
    f.min_range_m = p.range_m;
    findings_.push_back(f);
    best = &findings_.back();
    ++counters_.candidates_created;
  } else {
    // Information-form fusion; the sighting's arc is taken relative to the finding's (the seam).
    Finding& f = *best;
    const Eigen::Matrix2d I_f = f.covariance.inverse();
    const Eigen::Matrix2d I_s = p.covariance.inverse();
    const Eigen::Matrix2d P = (I_f + I_s).inverse();
    const Eigen::Vector2d x_s(f.arc_m + net_.arc_difference_m(p.at.arc_m, f.arc_m), p.at.depth_m);
    const Eigen::Vector2d x = P * (I_f * Eigen::Vector2d(f.arc_m, f.depth_m) + I_s * x_s);
    f.arc_m = net_.wrap_arc_m(x.x());
    f.depth_m = x.y();
    f.covariance = 0.5 * (P + P.transpose());
    f.panel = net_.at_arc(f.arc_m, f.depth_m).panel;
    const double w = f.size_weight + w_size;
    f.size_m = (f.size_weight * f.size_m + w_size * p.size_m) / w;
    f.area_m2 = (f.size_weight * f.area_m2 + w_size * p.area_m2) / w;
    f.size_weight = w;
    f.size_max_m = std::max(f.size_max_m, p.size_m);
    f.best_score = std::max(f.best_score, d.score);
    f.min_range_m = std::min(f.min_range_m, p.range_m);
    ++counters_.merged;
  }
  Finding& f = *best;
  ++f.detections;
  ++f.kind_votes[static_cast<std::size_t>(kind_index)];
  if (f.kind != NetDamageKind::kFouling) {
    f.kind = f.kind_votes[static_cast<std::size_t>(NetDamageKind::kTornTwine)] >
                     f.kind_votes[static_cast<std::size_t>(NetDamageKind::kHole)]
                 ? NetDamageKind::kTornTwine
                 : NetDamageKind::kHole;
  }
  if (f.recent.empty() || f.recent.back() != stamp) {
    ++f.sightings;
    f.recent.push_back(stamp);
  }
  f.last_seen = stamp;
  const double quality = d.score / std::max(p.range_m, 0.1);
  if (!image.empty() && quality > f.crop.quality) {
    Eigen::Vector2i origin = Eigen::Vector2i::Zero();
    cv::Mat crop = crop_detection(image, d, m, &origin);
    if (!crop.empty()) {
      f.crop.pixels = crop;
      f.crop.stamp = stamp;
      f.crop.score = d.score;
      f.crop.range_m = p.range_m;
      f.crop.quality = quality;
      f.crop.origin_px = origin;
    }
  }
}

void FindingMapper::add_fouling(const inspect::FrameInspection& in, const CameraPoseEstimate& pose) {
  if (in.fouling_rows <= 0 || in.fouling_cols <= 0 ||
      in.fouling_fraction.size() != static_cast<std::size_t>(in.fouling_rows) * static_cast<std::size_t>(in.fouling_cols))
    return;
  const double cw = static_cast<double>(camera_.width_px()) / in.fouling_cols;
  const double ch = static_cast<double>(camera_.height_px()) / in.fouling_rows;
  const double f = 0.5 * (camera_.intrinsics().fx + camera_.intrinsics().fy);
  if (fouling_rows_ != in.fouling_rows || fouling_cols_ != in.fouling_cols) {  // the cells' centre rays, once per grid
    fouling_rays_C_.clear();
    for (int r = 0; r < in.fouling_rows; ++r)
      for (int c = 0; c < in.fouling_cols; ++c)
        fouling_rays_C_.push_back(camera_.ray_C(Eigen::Vector2d((c + 0.5) * cw - 0.5, (r + 0.5) * ch - 0.5)));
    fouling_rows_ = in.fouling_rows;
    fouling_cols_ = in.fouling_cols;
  }
  for (int r = 0; r < in.fouling_rows; ++r) {
    for (int c = 0; c < in.fouling_cols; ++c) {
      const float frac = in.fouling_fraction[static_cast<std::size_t>(r * in.fouling_cols + c)];
      if (!std::isfinite(frac) || frac < 0.0f || frac > 1.0f) continue;
      const Eigen::Vector3d d = (pose.X_WC.linear() * fouling_rays_C_[static_cast<std::size_t>(r * in.fouling_cols + c)]).normalized();
      const auto hit = net_.intersect_ray(pose.X_WC.translation(), d, 1e-6);
      if (!hit || hit->t > params_.placement.max_range_m || hit->cos_incidence < params_.placement.min_cos_incidence)
        continue;
      const double mpp = hit->t / f / hit->cos_incidence;
      const double area = cw * ch * mpp * mpp;
      PanelFouling& pf = fouling_[static_cast<std::size_t>(hit->at.panel)];
      pf.observed_m2 += area;
      pf.weighted_sum += area * frac;
      ++pf.cells;
    }
  }
}

void FindingMapper::add_frame(const inspect::FrameInspection& inspection, const CameraPoseEstimate& pose,
                              const cv::Mat& image) {
  ++counters_.frames;
  const Time stamp = std::max(inspection.stamp, last_stamp_);
  last_stamp_ = stamp;
  expire(stamp);
  if (!pose.X_WC.matrix().allFinite() || !pose.covariance.allFinite()) {
    ++counters_.frames_without_pose;
    return;
  }
  if (inspection.net_resolved || !params_.coverage.require_net_resolved) {
    coverage_.add_frame(camera_, pose.X_WC);
  }
  if (!inspection.net_resolved) ++counters_.frames_not_resolved;
  add_fouling(inspection, pose);
  for (const inspect::ImageDetection& d : inspection.detections) {
    ++counters_.detections;
    const PlacementResult r = place_detection(camera_, net_, pose, d, params_.placement);
    switch (r.outcome) {
      case PlacementOutcome::kPlaced: break;
      case PlacementOutcome::kNoHit: ++counters_.not_placed_no_hit; continue;
      case PlacementOutcome::kTooFar: ++counters_.not_placed_too_far; continue;
      case PlacementOutcome::kGrazing: ++counters_.not_placed_grazing; continue;
      case PlacementOutcome::kBadInput: ++counters_.not_placed_bad_input; continue;
    }
    ++counters_.placed;
    add_sighting(d, *r.placement, stamp, image);
  }
  // Which candidates this frame looked at, then which are now confirmed. A frame that did not
  // resolve the net could not have seen damage: it is no look.
  if (inspection.net_resolved) count_looks(pose, stamp);
  for (Finding& f : findings_) try_confirm(f, stamp);
}

}  // namespace netpen::findings
