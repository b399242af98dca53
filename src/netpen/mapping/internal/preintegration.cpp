#include "netpen/mapping/internal/preintegration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace netpen::mapping::internal {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Eigen::Quaterniond exp_q(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a));
}

void preintegrate_step(DeadReckoning& d, const Eigen::Vector3d& w, const Eigen::Vector3d& v, double dt) {
  const Eigen::Quaterniond half = d.dR * exp_q(0.5 * dt * w);
  d.dp += half * v * dt;
  d.J_p -= d.dR.toRotationMatrix() * skew(v) * d.J_R * dt;
  const Eigen::Quaterniond inc = exp_q(dt * w);
  d.J_R = inc.toRotationMatrix().transpose() * d.J_R - Eigen::Matrix3d::Identity() * dt;
  d.dR = (d.dR * inc).normalized();
  d.distance_m += v.norm() * dt;
}

DeadReckoner::DeadReckoner(const std::vector<ImuSample>& imu, const std::vector<DvlSample>& dvl, double max_gap_s)
    : max_gap_(from_seconds(max_gap_s)) {
  for (const ImuSample& s : imu) {
    if (s.gyro_rad_s.allFinite()) imu_.push_back(s);
  }
  for (const DvlSample& s : dvl) {
    if (s.valid && s.velocity_m_s.allFinite()) dvl_.push_back(s);
  }
}

std::vector<DeadReckoner::StationarySpan> DeadReckoner::stationary_spans(double max_speed, double min_s,
                                                                         double trim_s, double gyro_noise_density,
                                                                         const std::vector<DvlSample>& all_dvl) const {
  std::vector<StationarySpan> out;
  if (all_dvl.empty() || imu_.empty()) return out;
  const Time trim = from_seconds(trim_s);
  auto consider = [&](Time start, Time end, bool at_recording_start) {
    start = at_recording_start ? std::max(start, imu_.front().stamp) : start + trim;
    end -= trim;
    if (to_seconds(end - start) < min_s) return;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    auto it = std::lower_bound(imu_.begin(), imu_.end(), start,
                               [](const ImuSample& s, Time x) { return s.stamp < x; });
    for (auto i = it; i != imu_.end() && i->stamp <= end; ++i, ++n) sum += i->gyro_rad_s;
    if (n < 2) return;
    const Eigen::Vector3d mean = sum / n;
    double scatter = 0;
    for (auto i = it; i != imu_.end() && i->stamp <= end; ++i) scatter += (i->gyro_rad_s - mean).squaredNorm();
    const double rate_hz = (n - 1) / to_seconds(end - start);
    const double white_var = 3.0 * gyro_noise_density * gyro_noise_density * rate_hz;  // 3 axes
    if (scatter / (n - 1) > 4.0 * white_var) return;
    out.push_back(StationarySpan{start, end, mean});
  };
  bool in_span = false;
  bool from_start = false;
  Time span_start = 0, span_end = 0;
  for (std::size_t k = 0; k < all_dvl.size(); ++k) {
    const DvlSample& s = all_dvl[k];
    const bool still = s.valid && s.velocity_m_s.allFinite() && s.velocity_m_s.norm() < max_speed;
    if (still) {
      if (!in_span) {
        in_span = true;
        from_start = k == 0;
        span_start = s.stamp;
      }
      span_end = s.stamp;
    } else if (in_span) {
      in_span = false;
      consider(span_start, span_end, from_start);
    }
  }
  if (in_span) consider(span_start, span_end, from_start);
  return out;
}

std::optional<DeadReckoning> DeadReckoner::integrate(Time t0, Time t1, const Eigen::Vector3d& bias) const {
  if (!(t1 > t0) || imu_.empty() || t0 < imu_.front().stamp - max_gap_ || t1 > imu_.back().stamp + max_gap_) {
    return std::nullopt;
  }
  DeadReckoning d;
  // Gyro: zero-order hold of the latest sample at or before the segment start.
  auto it = std::upper_bound(imu_.begin(), imu_.end(), t0, [](Time x, const ImuSample& s) { return x < s.stamp; });
  std::size_t i = it == imu_.begin() ? 0 : static_cast<std::size_t>(it - imu_.begin()) - 1;
  auto jt = std::lower_bound(dvl_.begin(), dvl_.end(), t0, [](const DvlSample& s, Time x) { return s.stamp < x; });
  std::size_t j = jt == dvl_.begin() ? 0 : static_cast<std::size_t>(jt - dvl_.begin()) - 1;
  const std::size_t n = imu_.size();
  Time s = t0;
  while (s < t1) {
    while (i + 1 < n && imu_[i + 1].stamp <= s) ++i;
    const Time e = i + 1 < n ? std::min(t1, imu_[i + 1].stamp) : t1;
    // The held sample must be close to the whole segment (an IMU dropout breaks the link).
    if (e - imu_[i].stamp > max_gap_ || imu_[i].stamp - s > max_gap_) return std::nullopt;
    const double dt = to_seconds(e - s);
    const Time mid = s + (e - s) / 2;
    // DVL: linear interpolation between the valid samples around the midpoint.
    while (j + 1 < dvl_.size() && dvl_[j + 1].stamp <= mid) ++j;
    if (j + 1 >= dvl_.size() || dvl_[j].stamp > mid) {
      // Outside the valid samples: hold the nearest one if it is close enough.
      const DvlSample& nd = dvl_[j];
      if (std::llabs(nd.stamp - mid) > max_gap_ / 2) return std::nullopt;
      preintegrate_step(d, imu_[i].gyro_rad_s - bias, nd.velocity_m_s, dt);
    } else {
      const DvlSample& da = dvl_[j];
      const DvlSample& db = dvl_[j + 1];
      if (db.stamp - da.stamp > max_gap_) return std::nullopt;
      const double w = static_cast<double>(mid - da.stamp) / static_cast<double>(db.stamp - da.stamp);
      preintegrate_step(d, imu_[i].gyro_rad_s - bias, (1 - w) * da.velocity_m_s + w * db.velocity_m_s, dt);
    }
    s = e;
  }
  d.duration_s = to_seconds(t1 - t0);
  return d;
}

std::pair<double, double> link_sigmas(const MapBuilderParams::Odometry& o, double T, double d,
                                      double extra_bias_rad_s) {
  const double var_rot = o.gyro_noise_density * o.gyro_noise_density * T +
                         o.gyro_bias_random_walk * o.gyro_bias_random_walk * T * T * T / 3.0 +
                         extra_bias_rad_s * extra_bias_rad_s * T * T;
  const double var_pos = o.dvl_noise_density * o.dvl_noise_density * T + std::pow(o.dvl_bias_m_s * T, 2) +
                         var_rot * d * d / 3.0;
  return {std::sqrt(var_rot), std::sqrt(var_pos)};
}

}  // namespace netpen::mapping::internal
