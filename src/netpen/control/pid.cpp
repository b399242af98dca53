#include "netpen/control/pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "netpen/core/angles.hpp"
#include "netpen/model/rov4dof.hpp"

namespace netpen::control {

void validate_pid(const PidParams& p) {
  static const char* kAxis[4] = {"surge", "sway", "depth", "yaw"};
  for (int j = 0; j < 4; ++j) {
    const PidAxisGains& g = p.axes[static_cast<std::size_t>(j)];
    const std::string a = std::string("PID ") + kAxis[j] + ": ";
    if (!std::isfinite(g.kp) || !std::isfinite(g.ki) || !std::isfinite(g.kd) || g.kp < 0 || g.ki < 0 || g.kd < 0) {
      throw std::invalid_argument(a + "gains must be finite and >= 0");
    }
    if (!std::isfinite(g.integral_limit) || g.integral_limit < 0) throw std::invalid_argument(a + "integral_limit must be >= 0");
    if (std::isnan(g.output_limit) || g.output_limit <= 0) throw std::invalid_argument(a + "output_limit must be > 0");
  }
  if (!std::isfinite(p.derivative_filter_tau_s) || p.derivative_filter_tau_s <= 0) {
    throw std::invalid_argument("PID derivative_filter_tau_s must be > 0");
  }
  if (!std::isfinite(p.tracking_time_s) || p.tracking_time_s <= 0) throw std::invalid_argument("PID tracking_time_s must be > 0");
}

Pid::Pid(const PidParams& params, WrenchLimiter limiter) : Controller(std::move(limiter)), params_(params) {
  validate_pid(params_);
}

void Pid::reset() {
  integral_.setZero();
  derivative_.setZero();
  last_eta_.setZero();
  have_last_ = false;
  reset_stats();
}

void Pid::reset_axes(const std::array<bool, 4>& axes) {
  for (int j = 0; j < 4; ++j) {
    if (!axes[static_cast<std::size_t>(j)]) continue;
    integral_[j] = 0.0;
    derivative_[j] = 0.0;
  }
}

ControlOutput Pid::compute(const NavState& state, const Reference& ref, double dt_s) {
  ControlOutput out;
  if (!accept_inputs(state, ref, dt_s, out)) return out;
  const Vector4d eta = state.eta();
  const double psi = eta[3];
  const Matrix4d Jt = model::Rov4Dof::J(psi).transpose();

  Vector4d eps = eta - ref.eta_d;
  eps[3] = angle_diff(eta[3], ref.eta_d[3]);
  const Vector4d e_B = Jt * eps;  // rotates x/y into the body frame; z and yaw pass through

  if (have_last_) {
    Vector4d d_eta = eta - last_eta_;
    d_eta[3] = angle_diff(eta[3], last_eta_[3]);
    const Vector4d rate_B = Jt * (d_eta / dt_s);
    const double alpha = dt_s / (params_.derivative_filter_tau_s + dt_s);  // backward-Euler first-order filter
    derivative_ += alpha * (rate_B - derivative_);
  }
  last_eta_ = eta;
  have_last_ = true;

  Vector4d v, limit;  // v = Kp e + Ki I + Kd d; tau = -v
  for (int j = 0; j < 4; ++j) {
    const PidAxisGains& g = params_.axes[static_cast<std::size_t>(j)];
    const double i_term = std::clamp(g.ki * integral_[j], -g.integral_limit, g.integral_limit);
    v[j] = g.kp * e_B[j] + i_term + g.kd * derivative_[j];
    limit[j] = g.output_limit;
  }
  out.tau_B_unsaturated = -v;
  out.error_eta = eps;
  out.error_eta_dot = model::Rov4Dof::J(psi) * state.nu() - ref.eta_dot_d;
  finish(out, dt_s, limit);  // per-axis output limits, then the allocator limiter

  const Vector4d v_sat = -out.tau_B;
  for (int j = 0; j < 4; ++j) {
    const PidAxisGains& g = params_.axes[static_cast<std::size_t>(j)];
    if (g.ki <= 0.0) continue;
    const bool limited = v_sat[j] != v[j];
    if (params_.anti_windup == AntiWindup::kClamping) {
      if (limited && e_B[j] * v[j] > 0.0) continue;  // integrating would push deeper into the limit
      integral_[j] += dt_s * e_B[j];
    } else {
      integral_[j] += dt_s * (e_B[j] + (v_sat[j] - v[j]) / (g.ki * params_.tracking_time_s));
    }
    const double i_max = g.integral_limit / g.ki;
    integral_[j] = std::clamp(integral_[j], -i_max, i_max);
  }
  return out;
}

}  // namespace netpen::control
