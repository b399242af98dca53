#include "netpen/control/nfc_dob.hpp"

#include <cmath>
#include <stdexcept>

#include "netpen/model/rov4dof.hpp"

namespace netpen::control {

void validate_nfc_dob(const NfcDobParams& p) {
  validate_nfc(p.nfc.nominal, p.nfc.gains);
  for (int j = 0; j < 4; ++j) {
    const double L = p.observer_bandwidth_rad_s[j];
    if (!std::isfinite(L) || L <= 0.0 || L > 50.0) throw std::invalid_argument("NFC-DOB observer bandwidth must be in (0, 50] rad/s");
    if (!std::isfinite(p.estimate_limit[j]) || p.estimate_limit[j] <= 0.0) {
      throw std::invalid_argument("NFC-DOB estimate_limit must be finite and > 0");
    }
  }
}

NfcDob::NfcDob(const NfcDobParams& params, WrenchLimiter limiter)
    : Controller(std::move(limiter)), params_(params), model_((validate_nfc_dob(params), params.nfc.nominal)) {}

void NfcDob::reset() {
  integral_.setZero();
  p0_.setZero();
  tau_d_hat_.setZero();
  last_nu_.setZero();
  last_tau_.setZero();
  have_last_ = false;
  reset_stats();
}

void NfcDob::reset_axes(const std::array<bool, 4>& axes) {
  const Vector4d& m = params_.nfc.nominal.mass_diag;
  for (int j = 0; j < 4; ++j) {
    if (!axes[static_cast<std::size_t>(j)]) continue;
    // Restart that axis's momentum observer from the last momentum: zero estimate, no history.
    p0_[j] = m[j] * last_nu_[j];
    integral_[j] = 0.0;
    tau_d_hat_[j] = 0.0;
  }
}

ControlOutput NfcDob::compute(const NavState& state, const Reference& ref, double dt_s) {
  ControlOutput out;
  if (!accept_inputs(state, ref, dt_s, out)) return out;
  const Vector4d eta = state.eta();
  const Vector4d nu = state.nu();
  const Vector4d& m = params_.nfc.nominal.mass_diag;
  if (!have_last_) {
    p0_ = m.cwiseProduct(nu);
    integral_.setZero();
    tau_d_hat_.setZero();
  } else {
    // Explicit Euler over the last interval, with the wrench that was applied during it.
    const Vector4d rhs = last_tau_ - model_.C(last_nu_) * last_nu_ - model_.D(last_nu_) * last_nu_ - model_.g() - tau_d_hat_;
    integral_ += dt_s * rhs;
    tau_d_hat_ = -params_.observer_bandwidth_rad_s.cwiseProduct(m.cwiseProduct(nu) - p0_ - integral_);
    const Vector4d& lim = params_.estimate_limit;
    const Vector4d clamped = tau_d_hat_.cwiseMax(-lim).cwiseMin(lim);
    if (clamped != tau_d_hat_) {
      // Keep the observer state consistent with the clamped estimate (no observer wind-up).
      integral_ += clamped.cwiseQuotient(params_.observer_bandwidth_rad_s) - tau_d_hat_.cwiseQuotient(params_.observer_bandwidth_rad_s);
      tau_d_hat_ = clamped;
    }
  }
  const Vector4d tau_e_W = model::Rov4Dof::world_from_body_wrench(eta[3], tau_d_hat_);
  nfc_law(model_, params_.nfc.gains, eta, nu, ref, tau_e_W, out);
  finish(out, dt_s);
  last_tau_ = out.tau_B;
  last_nu_ = nu;
  have_last_ = true;
  return out;
}

}  // namespace netpen::control
