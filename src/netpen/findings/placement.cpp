#include "netpen/findings/placement.hpp"

#include <algorithm>
#include <cmath>

namespace netpen::findings {

Pose3 perturb_camera_pose(const Pose3& X_WC, const Vector6d& delta) {
  return make_pose(Eigen::Matrix3d(X_WC.linear() * so3_exp(delta.head<3>())), Eigen::Vector3d(X_WC.translation() + delta.tail<3>()));
}

PixelRay pixel_ray(const vision::CameraModel& camera, const Pose3& X_WC, const Eigen::Vector2d& px) {
  PixelRay r;
  r.origin_W_m = X_WC.translation();
  r.direction_W = (X_WC.linear() * camera.ray_C(px)).normalized();
  return r;
}

std::optional<Eigen::Vector2d> panel_plane_coordinates(const NetFrame& net, int panel, const PixelRay& ray) {
  if (panel < 0 || static_cast<std::size_t>(panel) >= net.panel_count()) return std::nullopt;
  const std::size_t i = static_cast<std::size_t>(panel);
  const Eigen::Vector2d a = net.polygon()[i];
  const Eigen::Vector2d n = net.inward_normal(i);
  const Eigen::Vector2d d = ray.direction_W.head<2>();
  const double den = n.dot(d);
  if (std::abs(den) < 1e-12) return std::nullopt;
  const double t = n.dot(a - ray.origin_W_m.head<2>()) / den;
  if (!(t > 0.0)) return std::nullopt;
  const Eigen::Vector3d p = ray.origin_W_m + t * ray.direction_W;
  const double along = (p.head<2>() - a).dot(net.tangent(i));
  return Eigen::Vector2d(net.panel_start_arc_m(i) + along, p.z());
}

const char* to_string(PlacementOutcome outcome) {
  switch (outcome) {
    case PlacementOutcome::kPlaced: return "placed";
    case PlacementOutcome::kNoHit: return "no_hit";
    case PlacementOutcome::kTooFar: return "too_far";
    case PlacementOutcome::kGrazing: return "grazing";
    case PlacementOutcome::kBadInput: return "bad_input";
  }
  return "unknown";
}

std::optional<Eigen::Matrix<double, 2, 8>> placement_jacobian(const vision::CameraModel& camera, const NetFrame& net,
                                                              int panel, const Pose3& X_WC, const Eigen::Vector2d& px,
                                                              const PlacementParams& params) {
  Eigen::Matrix<double, 2, 8> J;
  // The pose columns reuse the pixel's ray in C (one undistortion); the pixel columns need their own.
  const Eigen::Vector3d r_C = camera.ray_C(px);
  for (int k = 0; k < 8; ++k) {
    const double h = k < 3 ? params.jacobian_step_rad : (k < 6 ? params.jacobian_step_m : params.jacobian_step_px);
    std::optional<Eigen::Vector2d> side[2];
    for (int s = 0; s < 2; ++s) {
      const double sign = s == 0 ? 1.0 : -1.0;
      PixelRay ray;
      if (k < 6) {
        Vector6d delta = Vector6d::Zero();
        delta(k) = sign * h;
        const Pose3 X = perturb_camera_pose(X_WC, delta);
        ray.origin_W_m = X.translation();
        ray.direction_W = (X.linear() * r_C).normalized();
      } else {
        Eigen::Vector2d q = px;
        q(k - 6) += sign * h;
        ray = pixel_ray(camera, X_WC, q);
      }
      side[s] = panel_plane_coordinates(net, panel, ray);
      if (!side[s]) return std::nullopt;
    }
    J.col(k) = (*side[0] - *side[1]) / (2.0 * h);
  }
  return J;
}

PlacementResult place_detection(const vision::CameraModel& camera, const NetFrame& net, const CameraPoseEstimate& pose,
                                const inspect::ImageDetection& detection, const PlacementParams& params) {
  PlacementResult result;
  if (!detection.centroid_px.allFinite() || !pose.X_WC.matrix().allFinite() || !pose.covariance.allFinite()) {
    result.outcome = PlacementOutcome::kBadInput;
    return result;
  }
  const PixelRay ray = pixel_ray(camera, pose.X_WC, detection.centroid_px);
  if (!ray.direction_W.allFinite()) {
    result.outcome = PlacementOutcome::kBadInput;
    return result;
  }
  const std::optional<NetRayHit> hit = net.intersect_ray(ray.origin_W_m, ray.direction_W, 1e-6);
  if (!hit) {
    result.outcome = PlacementOutcome::kNoHit;
    return result;
  }
  if (hit->t > params.max_range_m) {
    result.outcome = PlacementOutcome::kTooFar;
    return result;
  }
  if (hit->cos_incidence < params.min_cos_incidence) {
    result.outcome = PlacementOutcome::kGrazing;
    return result;
  }
  Placement p;
  p.at = hit->at;
  p.p_W_m = hit->p_W_m;
  p.range_m = hit->t;
  p.cos_incidence = hit->cos_incidence;
  const double f = 0.5 * (camera.intrinsics().fx + camera.intrinsics().fy);
  p.metres_per_px = p.range_m / f / p.cos_incidence;

  const auto J = placement_jacobian(camera, net, p.at.panel, pose.X_WC, detection.centroid_px, params);
  if (!J) {
    result.outcome = PlacementOutcome::kGrazing;
    return result;
  }
  const Eigen::Matrix<double, 2, 6> J_pose = J->leftCols<6>();
  const Eigen::Matrix2d J_px = J->rightCols<2>();
  const double s2 = params.pixel_sigma_px * params.pixel_sigma_px;
  p.covariance = J_pose * pose.covariance * J_pose.transpose() + s2 * J_px * J_px.transpose();
  p.covariance = 0.5 * (p.covariance + p.covariance.transpose());

  // The outline on the hit panel's plane: Feret diameter and shoelace area.
  // One batch undistortion for the whole outline; rays from the ideal pixels through K.
  std::vector<Eigen::Vector2d> outline;
  outline.reserve(detection.outline_px.size());
  for (const Eigen::Vector2d& q : detection.outline_px)
    if (q.allFinite()) outline.push_back(q);
  const std::vector<Eigen::Vector2d> ideal = outline.empty() ? outline : camera.undistort_px(outline);
  const auto& k = camera.intrinsics();
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(ideal.size());
  for (const Eigen::Vector2d& q : ideal) {
    PixelRay ray;
    ray.origin_W_m = pose.X_WC.translation();
    ray.direction_W = (pose.X_WC.linear() * Eigen::Vector3d((q.x() - k.cx) / k.fx, (q.y() - k.cy) / k.fy, 1.0)).normalized();
    const auto c = panel_plane_coordinates(net, p.at.panel, ray);
    if (c && c->allFinite()) pts.push_back(*c);
  }
  double feret2 = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = i + 1; j < pts.size(); ++j) feret2 = std::max(feret2, (pts[i] - pts[j]).squaredNorm());
  p.size_m = std::sqrt(feret2);
  double twice = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d& a = pts[i];
    const Eigen::Vector2d& b = pts[(i + 1) % pts.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  p.area_m2 = pts.size() >= 3 ? 0.5 * std::abs(twice) : 0.0;

  result.outcome = PlacementOutcome::kPlaced;
  result.placement = p;
  return result;
}

}  // namespace netpen::findings
