#pragma once
// Derivatives of Eigen's quaternion formulas, for the analytic Jacobians of the corner residuals.
// Quaternions are 4-vectors in Eigen's (x, y, z, w) storage order, u = (x, y, z).
//
// Contract: each function is the exact derivative of the formula Eigen evaluates (not of the ideal
// rotation), so that an analytic Jacobian built from them equals Ceres' automatic derivative of the
// same templated expression in every ambient coordinate (tests/mapping/test_residuals.cpp):
//   rotate(q, v)  = v + 2 w (u x v) + 2 u x (u x v)          (QuaternionBase::_transformVector)
//   product(a, b) = (a_w b_u + b_w a_u + a_u x b_u, a_w b_w - a_u . b_u)
//   conjugate(q)  = (-u, w)
#include <Eigen/Core>

namespace netpen::mapping::internal::quat {

using Vec4 = Eigen::Vector4d;
using Mat34 = Eigen::Matrix<double, 3, 4>;

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

inline Vec4 conjugate(const Vec4& q) { return Vec4(-q.x(), -q.y(), -q.z(), q.w()); }

// d conjugate(q) / dq.
inline Eigen::Matrix4d conjugate_jacobian() { return Eigen::Vector4d(-1.0, -1.0, -1.0, 1.0).asDiagonal(); }

inline Vec4 product(const Vec4& a, const Vec4& b) {
  const Eigen::Vector3d au = a.head<3>(), bu = b.head<3>();
  Vec4 r;
  r.head<3>() = a.w() * bu + b.w() * au + au.cross(bu);
  r.w() = a.w() * b.w() - au.dot(bu);
  return r;
}

// d product(a, b) / db.
inline Eigen::Matrix4d product_jacobian_right(const Vec4& a) {
  Eigen::Matrix4d L;
  L.topLeftCorner<3, 3>() = a.w() * Eigen::Matrix3d::Identity() + skew(a.head<3>());
  L.topRightCorner<3, 1>() = a.head<3>();
  L.bottomLeftCorner<1, 3>() = -a.head<3>().transpose();
  L(3, 3) = a.w();
  return L;
}

// d product(a, b) / da.
inline Eigen::Matrix4d product_jacobian_left(const Vec4& b) {
  Eigen::Matrix4d R;
  R.topLeftCorner<3, 3>() = b.w() * Eigen::Matrix3d::Identity() - skew(b.head<3>());
  R.topRightCorner<3, 1>() = b.head<3>();
  R.bottomLeftCorner<1, 3>() = -b.head<3>().transpose();
  R(3, 3) = b.w();
  return R;
}

// d rotate(q, v) / dv (the rotation matrix when |q| = 1).
inline Eigen::Matrix3d rotate_jacobian_v(const Vec4& q) {
  const Eigen::Matrix3d U = skew(q.head<3>());
  return Eigen::Matrix3d::Identity() + 2.0 * q.w() * U + 2.0 * U * U;
}

inline Eigen::Vector3d rotate(const Vec4& q, const Eigen::Vector3d& v) { return rotate_jacobian_v(q) * v; }

// d rotate(q, v) / dq.
inline Mat34 rotate_jacobian_q(const Vec4& q, const Eigen::Vector3d& v) {
  const Eigen::Vector3d u = q.head<3>();
  Mat34 J;
  J.leftCols<3>() = -2.0 * q.w() * skew(v) +
                    2.0 * (u.dot(v) * Eigen::Matrix3d::Identity() + u * v.transpose() - 2.0 * v * u.transpose());
  J.col(3) = 2.0 * u.cross(v);
  return J;
}

}  // namespace netpen::mapping::internal::quat
