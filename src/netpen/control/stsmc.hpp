#pragma once
// control::Stsmc: a super-twisting sliding-mode controller on the nominal 4-DoF model (beyond the
// paper; the model assumptions are those the paper cites from Haugaloekken et al. 2023: decoupled
// 4-DoF Fossen model, roll and pitch passively stable). Per world axis j:
//   s = eps_dot + lambda eps
//   a = eta_ddot_d - lambda eps_dot - k1 sqrt(|s|) sat(s/phi) + w,   w_dot = -k2 sat(s/phi)
//   tau_eta = M_eta a + [C_eta + D_eta] eta_dot + g_eta,   tau = J^T tau_eta
// The super-twisting term w integrates and so cancels a slowly varying disturbance (the current)
// without a model of it; the boundary layer phi (sat instead of sign) trades the finite-time
// convergence inside |s| < phi for a continuous, low-chatter command under measurement noise.
// |w_j| <= w_limit_j; w stops integrating while the output is saturated (anti-windup).
#include "netpen/control/controller.hpp"
#include "netpen/model/rov4dof.hpp"

namespace netpen::control {

struct StsmcParams {
  model::Rov4DofParams nominal;
  Vector4d lambda = Vector4d(1.0, 1.0, 1.0, 1.0);          // 1/s, sliding-surface slope
  Vector4d k1 = Vector4d(0.5, 0.5, 0.5, 0.5);              // m/s^2 per sqrt(m/s) (rad for yaw)
  Vector4d k2 = Vector4d(0.1, 0.1, 0.1, 0.1);              // m/s^3
  Vector4d boundary_layer = Vector4d(0.02, 0.02, 0.02, 0.05);  // phi, m/s (rad/s for yaw), like s
  Vector4d w_limit = Vector4d(1.0, 1.0, 1.0, 5.0);         // m/s^2 (rad/s^2 for yaw)
};

// Throws std::invalid_argument for non-finite values, k1/k2/lambda/phi/w_limit <= 0, or a
// singular nominal mass matrix.
void validate_stsmc(const StsmcParams& p);

class Stsmc final : public Controller {
 public:
  Stsmc(const StsmcParams& params, WrenchLimiter limiter);

  ControlOutput compute(const NavState& state, const Reference& ref, double dt_s) override;
  void reset() override;
  void reset_axes(const std::array<bool, 4>& axes) override;
  std::string name() const override { return "stsmc"; }

  const StsmcParams& params() const { return params_; }
  const Vector4d& twisting_state() const { return w_; }

 private:
  StsmcParams params_;
  model::Rov4Dof model_;
  Vector4d w_ = Vector4d::Zero();
};

}  // namespace netpen::control
