#include "netpen/model/rov4dof.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace netpen::model {

void validate(const Rov4DofParams& p) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(p.mass_diag[i]) || p.mass_diag[i] <= 0.0) {
      throw std::invalid_argument("Rov4DofParams: mass_diag[" + std::to_string(i) + "] must be > 0");
    }
    if (!std::isfinite(p.linear_damping[i]) || p.linear_damping[i] < 0.0 || !std::isfinite(p.quadratic_damping[i]) ||
        p.quadratic_damping[i] < 0.0) {
      throw std::invalid_argument("Rov4DofParams: damping magnitudes must be finite and >= 0");
    }
  }
  if (!std::isfinite(p.coriolis_m11_kg) || !std::isfinite(p.coriolis_m22_kg) || !std::isfinite(p.weight_N) ||
      !std::isfinite(p.buoyancy_N)) {
    throw std::invalid_argument("Rov4DofParams: non-finite Coriolis mass, weight or buoyancy");
  }
}

Rov4Dof::Rov4Dof(const Rov4DofParams& params) : params_(params) { validate(params_); }

Matrix4d Rov4Dof::M() const { return params_.mass_diag.asDiagonal(); }

Matrix4d Rov4Dof::C(const Vector4d& nu) const {
  const double m11 = params_.coriolis_m11_kg, m22 = params_.coriolis_m22_kg;
  Matrix4d c = Matrix4d::Zero();
  c(0, 3) = -m22 * nu[1];
  c(1, 3) = m11 * nu[0];
  c(3, 0) = m22 * nu[1];
  c(3, 1) = -m11 * nu[0];
  return c;
}

Matrix4d Rov4Dof::D(const Vector4d& nu) const {
  return (params_.linear_damping + params_.quadratic_damping.cwiseProduct(nu.cwiseAbs())).asDiagonal();
}

Vector4d Rov4Dof::g() const { return {0.0, 0.0, params_.buoyancy_N - params_.weight_N, 0.0}; }

Matrix4d Rov4Dof::J(double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  Matrix4d j = Matrix4d::Identity();
  j(0, 0) = c;
  j(0, 1) = -s;
  j(1, 0) = s;
  j(1, 1) = c;
  return j;
}

Matrix4d Rov4Dof::J_inv(double psi) { return J(psi).transpose(); }

Matrix4d Rov4Dof::J_dot(double psi, double r_rad_s) {
  const double c = std::cos(psi), s = std::sin(psi);
  Matrix4d j = Matrix4d::Zero();
  j(0, 0) = -s * r_rad_s;
  j(0, 1) = -c * r_rad_s;
  j(1, 0) = c * r_rad_s;
  j(1, 1) = -s * r_rad_s;
  return j;
}

// J^-T = J for a rotation; the expressions below keep the paper's form for readability.
Matrix4d Rov4Dof::M_eta(double psi) const {
  const Matrix4d Ji = J_inv(psi);
  return Ji.transpose() * M() * Ji;
}

Matrix4d Rov4Dof::C_eta(const Vector4d& nu, double psi) const {
  const Matrix4d Ji = J_inv(psi);
  return Ji.transpose() * (C(nu) - M() * Ji * J_dot(psi, nu[3])) * Ji;
}

Matrix4d Rov4Dof::D_eta(const Vector4d& nu, double psi) const {
  const Matrix4d Ji = J_inv(psi);
  return Ji.transpose() * D(nu) * Ji;
}

Vector4d Rov4Dof::g_eta(double psi) const { return J_inv(psi).transpose() * g(); }

Vector4d Rov4Dof::world_from_body_wrench(double psi, const Vector4d& tau) { return J_inv(psi).transpose() * tau; }

Vector4d Rov4Dof::body_from_world_wrench(double psi, const Vector4d& tau_eta) { return J(psi).transpose() * tau_eta; }

Vector4d Rov4Dof::body_acceleration(const Vector4d& nu, const Wrench4& tau, const Vector4d& tau_d) const {
  const Vector4d rhs = tau - tau_d - C(nu) * nu - D(nu) * nu - g();
  return rhs.cwiseQuotient(params_.mass_diag);
}

Vector4d Rov4Dof::world_acceleration(const Vector4d& eta, const Vector4d& eta_dot, const Vector4d& tau_eta,
                                     const Vector4d& tau_e) const {
  const double psi = eta[3];
  const Vector4d nu = J_inv(psi) * eta_dot;
  const Vector4d rhs = tau_eta - tau_e - C_eta(nu, psi) * eta_dot - D_eta(nu, psi) * eta_dot - g_eta(psi);
  return M_eta(psi).ldlt().solve(rhs);
}

}  // namespace netpen::model
