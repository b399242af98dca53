#include "netpen/mapping/internal/sensor_priors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"

namespace netpen::mapping::internal {

std::optional<double> interpolate_depth(const std::vector<DepthSample>& d, Time t, double max_gap_s) {
  if (d.empty()) return std::nullopt;
  const auto it = std::lower_bound(d.begin(), d.end(), t, [](const DepthSample& s, Time x) { return s.stamp < x; });
  const Time gap = from_seconds(max_gap_s);
  if (it != d.end() && it->stamp == t) return it->depth_m;
  if (it == d.begin() || it == d.end()) {
    const DepthSample& s = it == d.end() ? d.back() : *it;
    if (std::llabs(s.stamp - t) <= gap / 2) return s.depth_m;
    return std::nullopt;
  }
  const DepthSample& a = *(it - 1);
  const DepthSample& b = *it;
  if (b.stamp - a.stamp > gap) return std::nullopt;
  const double w = static_cast<double>(t - a.stamp) / static_cast<double>(b.stamp - a.stamp);
  return (1 - w) * a.depth_m + w * b.depth_m;
}

std::optional<GravityFix> gravity_direction(const std::vector<ImuSample>& imu, Time t, const MapBuilderParams& p) {
  const Time w = from_seconds(p.gravity_window_s);
  auto it = std::lower_bound(imu.begin(), imu.end(), t - w, [](const ImuSample& s, Time x) { return s.stamp < x; });
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double sum_sq = 0;
  int n = 0;
  for (; it != imu.end() && it->stamp <= t + w; ++it) {
    if (!it->accel_m_s2.allFinite()) continue;
    sum += it->accel_m_s2;
    sum_sq += it->accel_m_s2.squaredNorm();
    ++n;
  }
  if (n == 0) return std::nullopt;
  const Eigen::Vector3d f = sum / n;
  if (std::abs(f.norm() - p.gravity_m_s2) > p.gravity_max_deviation_m_s2) return std::nullopt;
  // Per-axis variance of the samples (mean over the 3 axes), its standard error over n samples,
  // as an angle at |f|; added in quadrature to the configured floor (sensor bias, misalignment).
  const double var = n > 1 ? std::max(0.0, (sum_sq / n - f.squaredNorm()) / 3.0) * n / (n - 1) : 0.0;
  const double se_rad = std::sqrt(var / n) / f.norm();
  // |f| - g measures the acceleration along gravity only; one of the same size across it tilts the
  // measured direction by about |dev| / g, so that is the prior's sigma too.
  const double accel_rad = std::abs(f.norm() - p.gravity_m_s2) / p.gravity_m_s2;
  return GravityFix{f.normalized(), std::sqrt(std::pow(deg_to_rad(p.gravity_sigma_deg), 2) + se_rad * se_rad +
                                              accel_rad * accel_rad)};
}

// Orientation with the given "up" specific-force direction in the rig and zero yaw.
Eigen::Matrix3d level_from_up(const std::optional<Eigen::Vector3d>& up) {
  if (!up) return Eigen::Matrix3d::Identity();
  // f_rig = R^T (0,0,-1): roll = atan2(-f_y, -f_z), pitch = asin(f_x) for ZYX Euler.
  const Eigen::Vector3d f = *up;
  const double roll = std::atan2(-f.y(), -f.z());
  const double pitch = std::asin(std::clamp(f.x(), -1.0, 1.0));
  return rotation_from_rpy(roll, pitch, 0.0);
}

}  // namespace netpen::mapping::internal
