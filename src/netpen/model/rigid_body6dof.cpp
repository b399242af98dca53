#include "netpen/model/rigid_body6dof.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

namespace netpen::model {

RigidBody6Dof::RigidBody6Dof(const RigidBodyParams& params, bool damping_enabled)
    : params_(params), damping_enabled_(damping_enabled) {
  const auto& p = params_;
  if (!(p.mass_kg > 0.0) || !(p.inertia_diag_kg_m2.array() > 0.0).all()) {
    throw std::invalid_argument("RigidBody6Dof: mass and inertia must be > 0");
  }
  if (!(p.added_mass.array() >= 0.0).all() || !(p.linear_damping.array() >= 0.0).all() ||
      !(p.quadratic_damping.array() >= 0.0).all() || !p.r_g_B_m.allFinite() || !p.r_b_B_m.allFinite() ||
      !std::isfinite(p.weight_N) || !std::isfinite(p.buoyancy_N)) {
    throw std::invalid_argument("RigidBody6Dof: hydrodynamic magnitudes must be finite and >= 0");
  }
  const Eigen::Matrix3d S = skew(p.r_g_B_m);
  I_O_ = Eigen::Matrix3d(p.inertia_diag_kg_m2.asDiagonal()) - p.mass_kg * S * S;  // parallel axes
  M_RB_.setZero();
  M_RB_.topLeftCorner<3, 3>() = p.mass_kg * Eigen::Matrix3d::Identity();
  M_RB_.topRightCorner<3, 3>() = -p.mass_kg * S;
  M_RB_.bottomLeftCorner<3, 3>() = p.mass_kg * S;
  M_RB_.bottomRightCorner<3, 3>() = I_O_;
  M_A_ = p.added_mass.asDiagonal();
  M_ = M_RB_ + M_A_;
  M_inv_ = M_.inverse();
}

Matrix6d RigidBody6Dof::C_RB(const Vector6d& nu) const {
  const double m = params_.mass_kg;
  const Eigen::Vector3d w = nu.tail<3>();
  const Eigen::Matrix3d Sw = skew(w);
  const Eigen::Matrix3d Sg = skew(params_.r_g_B_m);
  Matrix6d C;
  C.topLeftCorner<3, 3>() = m * Sw;
  C.topRightCorner<3, 3>() = -m * Sw * Sg;
  C.bottomLeftCorner<3, 3>() = m * Sg * Sw;
  C.bottomRightCorner<3, 3>() = -skew(I_O_ * w);
  return C;
}

Matrix6d RigidBody6Dof::C_A(const Vector6d& nu_r) const {
  const Eigen::Vector3d p1 = params_.added_mass.head<3>().cwiseProduct(nu_r.head<3>());
  const Eigen::Vector3d p2 = params_.added_mass.tail<3>().cwiseProduct(nu_r.tail<3>());
  Matrix6d C;
  C.topLeftCorner<3, 3>().setZero();
  C.topRightCorner<3, 3>() = -skew(p1);
  C.bottomLeftCorner<3, 3>() = params_.munk_moment ? Eigen::Matrix3d(-skew(p1)) : Eigen::Matrix3d::Zero();
  C.bottomRightCorner<3, 3>() = -skew(p2);
  return C;
}

Matrix6d RigidBody6Dof::D(const Vector6d& nu_r) const {
  if (!damping_enabled_) return Matrix6d::Zero();
  return (params_.linear_damping + params_.quadratic_damping.cwiseProduct(nu_r.cwiseAbs())).asDiagonal();
}

Vector6d RigidBody6Dof::coriolis_rb_vector(const Vector6d& nu) const {
  const double m = params_.mass_kg;
  const Eigen::Vector3d v = nu.head<3>(), w = nu.tail<3>();
  const Eigen::Vector3d wxv = w.cross(v);
  Vector6d out;
  out.head<3>() = m * (wxv + w.cross(w.cross(params_.r_g_B_m)));
  out.tail<3>() = m * params_.r_g_B_m.cross(wxv) + w.cross(I_O_ * w);
  return out;
}

Vector6d RigidBody6Dof::coriolis_a_vector(const Vector6d& nu_r) const {
  const Eigen::Vector3d v = nu_r.head<3>(), w = nu_r.tail<3>();
  const Eigen::Vector3d p1 = params_.added_mass.head<3>().cwiseProduct(v);
  const Eigen::Vector3d p2 = params_.added_mass.tail<3>().cwiseProduct(w);
  Vector6d out;
  out.head<3>() = w.cross(p1);
  out.tail<3>() = w.cross(p2);
  if (params_.munk_moment) out.tail<3>() += v.cross(p1);
  return out;
}

Vector6d RigidBody6Dof::damping_vector(const Vector6d& nu_r) const {
  if (!damping_enabled_) return Vector6d::Zero();
  return (params_.linear_damping + params_.quadratic_damping.cwiseProduct(nu_r.cwiseAbs())).cwiseProduct(nu_r);
}

Vector6d RigidBody6Dof::restoring(const Eigen::Matrix3d& R_WB) const {
  const Eigen::Vector3d down_B = R_WB.transpose().col(2);  // world +z (down) in body
  const Eigen::Vector3d f_g = params_.weight_N * down_B;
  const Eigen::Vector3d f_b = -params_.buoyancy_N * down_B;
  Vector6d g;
  g.head<3>() = -(f_g + f_b);
  g.tail<3>() = -(params_.r_g_B_m.cross(f_g) + params_.r_b_B_m.cross(f_b));
  return g;
}

Vector6d RigidBody6Dof::acceleration(const Vector6d& nu, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& v_c_W_m_s,
                                     const Vector6d& tau) const {
  const Eigen::Vector3d v_c_B = R_WB.transpose() * v_c_W_m_s;
  Vector6d nu_r = nu;
  nu_r.head<3>() -= v_c_B;
  // M_A acts on nu_r_dot = nu_dot - nu_c_dot, nu_c_dot = [-w x v_c_B; 0]: move the known part right.
  const Eigen::Vector3d nu_c_dot = -nu.tail<3>().cross(v_c_B);
  Vector6d rhs = tau - coriolis_rb_vector(nu) - coriolis_a_vector(nu_r) - damping_vector(nu_r) - restoring(R_WB);
  rhs.head<3>() += params_.added_mass.head<3>().cwiseProduct(nu_c_dot);
  return M_inv_ * rhs;
}

double RigidBody6Dof::potential_energy_J(const Eigen::Vector3d& p_WB_m, const Eigen::Matrix3d& R_WB) const {
  const double z_g = p_WB_m.z() + R_WB.row(2).dot(params_.r_g_B_m);
  const double z_b = p_WB_m.z() + R_WB.row(2).dot(params_.r_b_B_m);
  return -params_.weight_N * z_g + params_.buoyancy_N * z_b;
}

}  // namespace netpen::model
