#pragma once
// control::Pid: the paper's baseline, one PID loop per controlled axis.
//
// Axes (NOTES.md item 5): "throttle" = surge X, "lateral" = sway Y, then depth Z and yaw N. The paper
// states no units; netpen reads the outputs as force (N) and moment (N*m), so Kp is in N/m and N*m/rad.
//
// Per axis j, with the error e_B = [R(psi)^T (p - p_d)_xy, z - z_d, wrap(psi - psi_d)] rotated into the
// body frame:
//   tau_j = -(Kp e_j + Ki I_j + Kd d_j)
// d_j is the derivative ON MEASUREMENT: the measured position (world) is differenced, rotated into
// the body frame and low-pass filtered (first order, time constant derivative_filter_tau_s), so a
// reference step gives no derivative kick. It is zero on the first step after reset().
// Output: each axis is clamped to output_limit, then the wrench goes through the allocator limiter.
// Anti-windup (after the output is known): "clamping" stops integrating an axis whose output is
// limited while its error pushes further into the limit; "back_calculation" feeds the limited
// excess back, I += dt (e + (v_sat - v) / (Ki T_t)), with T_t = tracking_time_s. |Ki I| <= integral_limit.
#include <array>

#include "netpen/control/controller.hpp"

namespace netpen::control {

struct PidAxisGains {
  double kp = 0.0;
  double ki = 0.0;
  double kd = 0.0;
  double integral_limit = 0.0;  // bound on |Ki I| in N (N*m for yaw)
  double output_limit = 0.0;    // bound on |tau_j| in N (N*m), > 0
};

enum class AntiWindup { kClamping, kBackCalculation };

struct PidParams {
  std::array<PidAxisGains, 4> axes{};  // surge (throttle), sway (lateral), depth, yaw
  double derivative_filter_tau_s = 0.05;
  AntiWindup anti_windup = AntiWindup::kClamping;
  double tracking_time_s = 1.0;  // back-calculation only
};

// Throws std::invalid_argument for non-finite or negative gains, output_limit <= 0, or tau <= 0.
void validate_pid(const PidParams& p);

class Pid final : public Controller {
 public:
  Pid(const PidParams& params, WrenchLimiter limiter);

  ControlOutput compute(const NavState& state, const Reference& ref, double dt_s) override;
  void reset() override;
  void reset_axes(const std::array<bool, 4>& axes) override;
  std::string name() const override { return "pid"; }

  const PidParams& params() const { return params_; }
  const Vector4d& integral() const { return integral_; }

 private:
  PidParams params_;
  Vector4d integral_ = Vector4d::Zero();    // integral of e_B (m s, rad s)
  Vector4d derivative_ = Vector4d::Zero();  // filtered body-frame measurement rate
  Vector4d last_eta_ = Vector4d::Zero();
  bool have_last_ = false;
};

}  // namespace netpen::control
