#pragma once
// control::NfcDob: the paper's NFC law with tau_e estimated online by a disturbance observer
// instead of the paper's fixed tau_e0 = 0 (beyond the paper; design and tuning in docs/control.md).
//
// Observer (body frame, generalized-momentum form). The nominal body model is
//   d/dt(M nu) = tau - C(nu) nu - D(nu) nu - g - tau_d,
// so with I_dot = tau - C nu - D nu - g - tau_d_hat and tau_d_hat = -L (M nu - M nu_0 - I) the
// estimate obeys d/dt tau_d_hat = L (tau_d - tau_d_hat): a first-order lag of bandwidth L per axis
// on everything the nominal model leaves out (current drag, model error, buoyancy), without
// differentiating the velocity. tau is the previous step's limited wrench, i.e. what was applied.
// The law then uses tau_e = J tau_d_hat (world frame) in place of tau_e0, so a steady current is
// cancelled instead of being fought by the position error. |tau_d_hat_j| <= estimate_limit_j.
// Because the offset is removed by the observer, the feedback gains can be far softer than the
// paper's, which is what cuts the noise-driven thruster chatter.
#include "netpen/control/nfc.hpp"

namespace netpen::control {

struct NfcDobParams {
  NfcParams nfc;                                         // nominal model + (softer) gains; tau_e0 unused
  Vector4d observer_bandwidth_rad_s = Vector4d(1.0, 1.0, 1.0, 1.0);  // L, per body axis
  Vector4d estimate_limit = Vector4d(40.0, 40.0, 40.0, 5.0);         // N, N, N, N*m
};

// Throws std::invalid_argument (NFC checks plus L in (0, 50] and finite positive limits).
void validate_nfc_dob(const NfcDobParams& p);

class NfcDob final : public Controller {
 public:
  NfcDob(const NfcDobParams& params, WrenchLimiter limiter);

  ControlOutput compute(const NavState& state, const Reference& ref, double dt_s) override;
  void reset() override;
  void reset_axes(const std::array<bool, 4>& axes) override;
  std::string name() const override { return "nfc_dob"; }

  const NfcDobParams& params() const { return params_; }
  // The current body-frame estimate of tau_d.
  const Vector4d& disturbance_estimate_B() const { return tau_d_hat_; }

 private:
  NfcDobParams params_;
  model::Rov4Dof model_;
  Vector4d integral_ = Vector4d::Zero();
  Vector4d p0_ = Vector4d::Zero();
  Vector4d tau_d_hat_ = Vector4d::Zero();
  Vector4d last_nu_ = Vector4d::Zero();
  Wrench4 last_tau_ = Wrench4::Zero();
  bool have_last_ = false;
};

}  // namespace netpen::control
