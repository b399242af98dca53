#pragma once
// Fossen's 6-DoF rigid-body model about the body origin O (FRD), with added mass, linear plus
// quadratic damping and restoring forces (Fossen 2011, ch. 3, 6-8):
//
//   M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(q) = tau
//
// nu = [v_B; w_B], nu_r = nu - [R^T v_c_W; 0] for a current v_c that is constant in W, whose body
// rate is nu_c_dot = [-w x v_c_B; 0]. C_RB uses the lever-arm-independent form (Fossen 3.60) and
// C_A the Kirchhoff form for diagonal M_A; both are skew-symmetric, so with D = 0 and tau = 0 the
// energy 0.5 nu^T M nu + V(p, q) is conserved (a test checks it). RigidBodyParams::munk_moment = false
// drops the v x (M_A11 v) moment from C_A (then C_A is no longer skew; see vehicle_params.hpp).
// The plant (sim/plant.hpp) owns the kinematics (quaternion) and the integrator.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netpen/core/pose.hpp"
#include "netpen/model/vehicle_params.hpp"

namespace netpen::model {

class RigidBody6Dof {
 public:
  // Throws std::invalid_argument on a non-positive mass or inertia, or negative hydrodynamics.
  explicit RigidBody6Dof(const RigidBodyParams& params, bool damping_enabled = true);

  const RigidBodyParams& params() const { return params_; }
  const Matrix6d& M_RB() const { return M_RB_; }
  const Matrix6d& M_A() const { return M_A_; }
  const Matrix6d& M() const { return M_; }
  const Matrix6d& M_inv() const { return M_inv_; }

  // Matrix forms (for tests and analysis); the *_vector forms below are what the plant uses.
  Matrix6d C_RB(const Vector6d& nu) const;
  Matrix6d C_A(const Vector6d& nu_r) const;
  Matrix6d D(const Vector6d& nu_r) const;

  Vector6d coriolis_rb_vector(const Vector6d& nu) const;  // C_RB(nu) nu
  Vector6d coriolis_a_vector(const Vector6d& nu_r) const;  // C_A(nu_r) nu_r
  Vector6d damping_vector(const Vector6d& nu_r) const;     // D(nu_r) nu_r
  Vector6d restoring(const Eigen::Matrix3d& R_WB) const;   // g(q)

  // nu_dot for body velocity nu, attitude R_WB, current v_c_W (constant in W) and wrench tau (B, at O).
  Vector6d acceleration(const Vector6d& nu, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& v_c_W_m_s,
                        const Vector6d& tau) const;

  double kinetic_energy_J(const Vector6d& nu) const { return 0.5 * nu.dot(M_ * nu); }
  // Gravity and buoyancy potential (z down): V = -W z_G + B z_B with z_G, z_B the world depths of CG, CB.
  double potential_energy_J(const Eigen::Vector3d& p_WB_m, const Eigen::Matrix3d& R_WB) const;

 private:
  RigidBodyParams params_;
  bool damping_enabled_;
  Eigen::Matrix3d I_O_;  // inertia about O
  Matrix6d M_RB_, M_A_, M_, M_inv_;
};

}  // namespace netpen::model
