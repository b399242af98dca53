#include "netpen/control/stsmc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "netpen/core/angles.hpp"

namespace netpen::control {

void validate_stsmc(const StsmcParams& p) {
  for (int j = 0; j < 4; ++j) {
    if (!std::isfinite(p.nominal.mass_diag[j]) || p.nominal.mass_diag[j] <= 0.0) {
      throw std::invalid_argument("STSMC nominal mass matrix is singular: every mass_diag entry must be > 0");
    }
  }
  model::validate(p.nominal);
  const auto positive = [](const Vector4d& v) { return v.allFinite() && (v.array() > 0.0).all(); };
  if (!positive(p.lambda) || !positive(p.k1) || !positive(p.k2) || !positive(p.boundary_layer) || !positive(p.w_limit)) {
    throw std::invalid_argument("STSMC lambda, k1, k2, boundary_layer and w_limit must be finite and > 0");
  }
}

Stsmc::Stsmc(const StsmcParams& params, WrenchLimiter limiter)
    : Controller(std::move(limiter)), params_(params), model_((validate_stsmc(params), params.nominal)) {}

void Stsmc::reset() {
  w_.setZero();
  reset_stats();
}

void Stsmc::reset_axes(const std::array<bool, 4>& axes) {
  for (int j = 0; j < 4; ++j) {
    if (axes[static_cast<std::size_t>(j)]) w_[j] = 0.0;
  }
}

ControlOutput Stsmc::compute(const NavState& state, const Reference& ref, double dt_s) {
  ControlOutput out;
  if (!accept_inputs(state, ref, dt_s, out)) return out;
  const Vector4d eta = state.eta();
  const Vector4d nu = state.nu();
  const double psi = eta[3];
  const Matrix4d J = model::Rov4Dof::J(psi);
  const Vector4d eta_dot = J * nu;
  Vector4d eps = eta - ref.eta_d;
  eps[3] = angle_diff(eta[3], ref.eta_d[3]);
  const Vector4d eps_dot = eta_dot - ref.eta_dot_d;
  const Vector4d s = eps_dot + params_.lambda.cwiseProduct(eps);
  Vector4d sat, a;
  for (int j = 0; j < 4; ++j) {
    sat[j] = std::clamp(s[j] / params_.boundary_layer[j], -1.0, 1.0);
    a[j] = ref.eta_ddot_d[j] - params_.lambda[j] * eps_dot[j] - params_.k1[j] * std::sqrt(std::abs(s[j])) * sat[j] + w_[j];
  }
  const Vector4d tau_eta = model_.M_eta(psi) * a + (model_.C_eta(nu, psi) + model_.D_eta(nu, psi)) * eta_dot +
                           model_.g_eta(psi);
  out.tau_B_unsaturated = J.transpose() * tau_eta;
  out.error_eta = eps;
  out.error_eta_dot = eps_dot;
  out.disturbance_W = model_.M_eta(psi) * w_;  // the tau_e that w currently compensates (as in the NFC law)
  finish(out, dt_s);
  // Integrate after the output: skip the step while the command is limited (conditional integration).
  if (!out.saturated) {
    w_ -= dt_s * params_.k2.cwiseProduct(sat);
    w_ = w_.cwiseMax(-params_.w_limit).cwiseMin(params_.w_limit);
  }
  return out;
}

}  // namespace netpen::control
