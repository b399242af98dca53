#pragma once
// The paper's 4-DoF Fossen model (eq. 1-8), in the body frame and in the world frame.
//
//   body:   M nu_dot + C(nu) nu + D(nu) nu + g + tau_d = tau,     eta_dot = J(psi) nu
//   world:  M_eta eta_ddot + C_eta eta_dot + D_eta eta_dot + g_eta + tau_e = tau_eta
// with nu = [u v w r] (FRD), eta = [x y z psi] (NED), and
//   M_eta = J^-T M J^-1,  C_eta = J^-T [C - M J^-1 J_dot] J^-1,  D_eta = J^-T D J^-1,
//   g_eta = J^-T g,  tau_eta = J^-T tau,  tau_e = J^-T tau_d.
// Paper errata settled here (NOTES.md): eq. 7 multiplies C and D by eta_dot (not eta); tau is the
// control wrench and tau_d the disturbance. The Coriolis masses in C are separate parameters
// (the paper's NFC uses m11 = m22 = 12.5 in C while M has 25.2).
// Damping is given as magnitudes: D(nu) = diag(dl_i + dq_i |nu_i|), all entries >= 0.
#include <Eigen/Core>

#include "netpen/core/msgs.hpp"

namespace netpen::model {

struct Rov4DofParams {
  Vector4d mass_diag = Vector4d(25.2, 25.2, 25.2, 0.402);  // m11..m44 of M (kg, kg, kg, kg m^2)
  double coriolis_m11_kg = 12.5;                          // the m11, m22 used inside C(nu)
  double coriolis_m22_kg = 12.5;
  Vector4d linear_damping = Vector4d(5.5, 7.0, 8.0, 1.0);    // |X_u|, |Y_v|, |Z_w|, |N_r| (N s/m, N m s)
  Vector4d quadratic_damping = Vector4d::Zero();             // |X_u|u||, ... (N s^2/m^2, N m s^2)
  double weight_N = 0.0;    // W = m g
  double buoyancy_N = 0.0;  // B = rho g V
};

// Throws std::invalid_argument if a mass is not > 0 or a damping term is negative or non-finite.
void validate(const Rov4DofParams& p);

class Rov4Dof {
 public:
  explicit Rov4Dof(const Rov4DofParams& params);

  const Rov4DofParams& params() const { return params_; }

  // ---- body frame (eq. 1, 3-5) ----
  Matrix4d M() const;
  Matrix4d C(const Vector4d& nu) const;
  Matrix4d D(const Vector4d& nu) const;
  Vector4d g() const;  // [0, 0, B - W, 0]: positive buoyancy pushes up (-z), hence +g on the LHS

  // ---- kinematics (eq. 2, 6) ----
  static Matrix4d J(double psi);
  static Matrix4d J_inv(double psi);  // = J^T (J is orthogonal)
  static Matrix4d J_dot(double psi, double r_rad_s);

  // ---- world frame (eq. 7-8); nu is needed by C and D, psi by J ----
  Matrix4d M_eta(double psi) const;
  Matrix4d C_eta(const Vector4d& nu, double psi) const;
  Matrix4d D_eta(const Vector4d& nu, double psi) const;
  Vector4d g_eta(double psi) const;
  // tau_eta = J^-T tau and back: tau = J^T tau_eta.
  static Vector4d world_from_body_wrench(double psi, const Vector4d& tau);
  static Vector4d body_from_world_wrench(double psi, const Vector4d& tau_eta);

  // nu_dot = M^-1 (tau - tau_d - C nu - D nu - g).
  Vector4d body_acceleration(const Vector4d& nu, const Wrench4& tau, const Vector4d& tau_d) const;
  // eta_ddot = M_eta^-1 (tau_eta - tau_e - C_eta eta_dot - D_eta eta_dot - g_eta), nu = J^-1 eta_dot.
  Vector4d world_acceleration(const Vector4d& eta, const Vector4d& eta_dot, const Vector4d& tau_eta,
                              const Vector4d& tau_e) const;

 private:
  Rov4DofParams params_;
};

}  // namespace netpen::model
