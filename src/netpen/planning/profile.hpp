#pragma once
// Rest-to-rest motion profile along one coordinate: the speed rises from 0 to v_peak on a
// smoothstep, s_dot = v (3u^2 - 2u^3) with u = t / T_ramp, cruises, and falls symmetrically.
// Position, speed and acceleration are continuous (acceleration is zero at both ends and at the
// cruise boundaries); the peak acceleration is 1.5 v_peak / T_ramp = accel_limit. A distance too
// short to reach the cruise speed lowers v_peak so the two ramps meet.
#include <algorithm>
#include <cmath>

#include "netpen/planning/net_boundary.hpp"

namespace netpen::planning {

struct ProfileSample {
  double s = 0.0, s_dot = 0.0, s_ddot = 0.0;
};

class SmoothProfile {
 public:
  SmoothProfile() = default;
  // length >= 0; speed_limit, accel_limit > 0.
  SmoothProfile(double length, double speed_limit, double accel_limit) : length_(length) {
    if (!(length >= 0.0) || !(speed_limit > 0.0) || !(accel_limit > 0.0) || !std::isfinite(length)) {
      throw PlanningError("motion profile needs length >= 0 and positive speed and acceleration limits");
    }
    if (length == 0.0) return;
    v_ = speed_limit;
    if (1.5 * v_ * v_ / accel_limit > length) v_ = std::sqrt(length * accel_limit / 1.5);
    t_ramp_ = 1.5 * v_ / accel_limit;
    t_cruise_ = (length - v_ * t_ramp_) / v_;
    t_cruise_ = std::max(0.0, t_cruise_);
  }

  double length() const { return length_; }
  double peak_speed() const { return v_; }
  double ramp_s() const { return t_ramp_; }
  double cruise_s() const { return t_cruise_; }
  double duration_s() const { return length_ == 0.0 ? 0.0 : 2.0 * t_ramp_ + t_cruise_; }
  bool cruising(double t) const { return t >= t_ramp_ && t <= t_ramp_ + t_cruise_ && t_cruise_ > 0.0; }

  ProfileSample at(double t) const {
    if (length_ == 0.0 || t <= 0.0) return {0.0, 0.0, 0.0};
    const double T = duration_s();
    if (t >= T) return {length_, 0.0, 0.0};
    if (t < t_ramp_) {
      const double u = t / t_ramp_;
      return {v_ * t_ramp_ * (u * u * u - 0.5 * u * u * u * u), v_ * (3 * u * u - 2 * u * u * u),
              v_ / t_ramp_ * 6.0 * u * (1.0 - u)};
    }
    if (t <= t_ramp_ + t_cruise_) return {0.5 * v_ * t_ramp_ + v_ * (t - t_ramp_), v_, 0.0};
    const double u = (T - t) / t_ramp_;
    return {length_ - v_ * t_ramp_ * (u * u * u - 0.5 * u * u * u * u), v_ * (3 * u * u - 2 * u * u * u),
            -v_ / t_ramp_ * 6.0 * u * (1.0 - u)};
  }

 private:
  double length_ = 0.0;
  double v_ = 0.0;
  double t_ramp_ = 0.0;
  double t_cruise_ = 0.0;
};

// Smoothstep 3u^2 - 2u^3 on [0, 1] and its derivative, for blending a scalar (time-scale ramps).
inline double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3.0 - 2.0 * u);
}
inline double smoothstep_deriv(double u) {
  if (u <= 0.0 || u >= 1.0) return 0.0;
  return 6.0 * u * (1.0 - u);
}

}  // namespace netpen::planning
