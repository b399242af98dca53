#include "netpen/control/nfc.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "netpen/core/angles.hpp"

namespace netpen::control {

using model::Rov4Dof;

Matrix8d nfc_A1(const Rov4Dof& nominal, const NfcGains& gains, const Vector4d& nu, double psi) {
  const Matrix4d N = -nominal.M_eta(psi).inverse() * (nominal.C_eta(nu, psi) + nominal.D_eta(nu, psi));
  Matrix8d A1 = Matrix8d::Zero();
  A1.topRightCorner<4, 4>() = Matrix4d::Identity();
  A1.bottomLeftCorner<4, 4>() = gains.k1.asDiagonal();
  A1.bottomRightCorner<4, 4>() = N + Matrix4d(gains.k2.asDiagonal());
  return A1;
}

void validate_nfc(const model::Rov4DofParams& nominal, const NfcGains& gains) {
  if (!gains.k1.allFinite() || !gains.k2.allFinite()) throw std::invalid_argument("NFC gains k1/k2 must be finite");
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(nominal.mass_diag[i]) || nominal.mass_diag[i] <= 0.0) {
      throw std::invalid_argument("NFC nominal mass matrix is singular or not positive definite: mass_diag[" +
                                  std::to_string(i) + "] = " + std::to_string(nominal.mass_diag[i]) + " (must be > 0)");
    }
  }
  const Rov4Dof model(nominal);  // validates damping, Coriolis masses, weight and buoyancy
  const Eigen::EigenSolver<Matrix8d> es(nfc_A1(model, gains, Vector4d::Zero(), 0.0), false);
  if (es.info() != Eigen::Success) throw std::invalid_argument("NFC: eigenvalues of A1 could not be computed");
  std::ostringstream bad;
  for (int i = 0; i < 8; ++i) {
    const auto l = es.eigenvalues()[i];
    if (!(l.real() < 0.0)) bad << " " << l.real() << (l.imag() >= 0 ? "+" : "") << l.imag() << "i";
  }
  if (!bad.str().empty()) {
    throw std::invalid_argument(
        "NFC gains make A1 = [[0, I], [K1, N + K2]] not Hurwitz (eigenvalues with Re >= 0:" + bad.str() +
        "). netpen reads the error acceleration as k1*eps + k2*eps_dot, so stable gains are negative, as the "
        "paper prints them (k1: [-300, -350, -1500, -250], k2: [-100, -70, -300, -60])");
  }
}

void nfc_law(const Rov4Dof& nominal, const NfcGains& gains, const Vector4d& eta, const Vector4d& nu,
             const Reference& ref, const Vector4d& tau_e_W, ControlOutput& out) {
  const double psi = eta[3];
  const Matrix4d J = Rov4Dof::J(psi);
  const Vector4d eta_dot = J * nu;
  Vector4d eps = eta - ref.eta_d;
  eps[3] = angle_diff(eta[3], ref.eta_d[3]);
  const Vector4d eps_dot = eta_dot - ref.eta_dot_d;
  const Vector4d a = gains.k1.cwiseProduct(eps) + gains.k2.cwiseProduct(eps_dot) + ref.eta_ddot_d;
  const Vector4d tau_eta = nominal.M_eta(psi) * a +
                           (nominal.C_eta(nu, psi) + nominal.D_eta(nu, psi)) * ref.eta_dot_d + nominal.g_eta(psi) +
                           tau_e_W;
  out.tau_B_unsaturated = J.transpose() * tau_eta;
  out.error_eta = eps;
  out.error_eta_dot = eps_dot;
  out.disturbance_W = tau_e_W;
}

Nfc::Nfc(const NfcParams& params, WrenchLimiter limiter)
    : Controller(std::move(limiter)), params_(params), model_((validate_nfc(params.nominal, params.gains), params.nominal)) {
  if (!params_.tau_e0_W.allFinite()) throw std::invalid_argument("NFC disturbance tau_e0 must be finite");
}

ControlOutput Nfc::compute(const NavState& state, const Reference& ref, double dt_s) {
  ControlOutput out;
  if (!accept_inputs(state, ref, dt_s, out)) return out;
  nfc_law(model_, params_.gains, state.eta(), state.nu(), ref, params_.tau_e0_W, out);
  finish(out, dt_s);
  return out;
}

}  // namespace netpen::control
