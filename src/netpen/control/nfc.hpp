#pragma once
// control::Nfc: the paper's Nominal Feedback Controller (Ge et al., section 2), in the world frame:
//
//   tau_eta = M_eta (K e + eta_ddot_d) + [C_eta + D_eta] eta_dot_d + g_eta + tau_e,   tau = J^T tau_eta
//
// with e = [eps; eps_dot], eps = eta - eta_d (yaw wrapped), all model terms from the NOMINAL
// parameters and the velocity-dependent ones (C_eta, D_eta, J_dot) at the current estimated state.
//
// Sign of K (NOTES.md item 1). The paper writes K = [-K1, -K2] and prints K1, K2 as negative
// diagonals; read literally that is positive feedback. netpen uses K = [K1, K2] with the printed
// values, i.e. the commanded error acceleration is K1 eps + K2 eps_dot = -300 eps_x - 100 eps_dot_x,
// and so on per axis. With model matching the closed loop is eps_ddot = K1 eps + (N + K2) eps_dot,
// N = -M_eta^-1 (C_eta + D_eta), i.e. e_dot = A1 e with A1 = [[0, I], [K1, N + K2]].
// Gains for which A1 (at hover, nu = 0) is not Hurwitz are rejected at construction.
#include <Eigen/Core>

#include "netpen/control/controller.hpp"
#include "netpen/model/rov4dof.hpp"

namespace netpen::control {

using Matrix8d = Eigen::Matrix<double, 8, 8>;

// Feedback gains of the law: error acceleration = k1 .* eps + k2 .* eps_dot (both diagonal).
struct NfcGains {
  Vector4d k1 = Vector4d(-300.0, -350.0, -1500.0, -250.0);
  Vector4d k2 = Vector4d(-100.0, -70.0, -300.0, -60.0);
};

struct NfcParams {
  model::Rov4DofParams nominal;           // M0, C0 masses, D0, g0
  Vector4d tau_e0_W = Vector4d::Zero();   // the law's fixed disturbance term (paper: 0)
  NfcGains gains;
};

// A1 = [[0, I], [K1, N(nu, psi) + K2]] for the nominal model.
Matrix8d nfc_A1(const model::Rov4Dof& nominal, const NfcGains& gains, const Vector4d& nu, double psi);

// Throws std::invalid_argument with a readable message if a gain is non-finite, the nominal mass
// matrix is singular, or A1 at hover is not Hurwitz (the message lists the offending eigenvalues).
void validate_nfc(const model::Rov4DofParams& nominal, const NfcGains& gains);

// The law itself (shared with NfcDob). Fills out.tau_B_unsaturated, error_eta, error_eta_dot and
// disturbance_W; eta/nu are the current estimate, tau_e_W the disturbance term to compensate.
void nfc_law(const model::Rov4Dof& nominal, const NfcGains& gains, const Vector4d& eta, const Vector4d& nu,
             const Reference& ref, const Vector4d& tau_e_W, ControlOutput& out);

class Nfc final : public Controller {
 public:
  Nfc(const NfcParams& params, WrenchLimiter limiter);

  ControlOutput compute(const NavState& state, const Reference& ref, double dt_s) override;
  void reset() override { reset_stats(); }
  void reset_axes(const std::array<bool, 4>&) override {}  // the law has no state
  std::string name() const override { return "nfc"; }

  const NfcParams& params() const { return params_; }
  const model::Rov4Dof& nominal_model() const { return model_; }
  Matrix8d A1(const Vector4d& nu = Vector4d::Zero(), double psi = 0.0) const {
    return nfc_A1(model_, params_.gains, nu, psi);
  }

 private:
  NfcParams params_;
  model::Rov4Dof model_;
};

}  // namespace netpen::control
