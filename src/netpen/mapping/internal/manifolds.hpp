#pragma once
// Manifolds of the mapping problems, and the quaternion storage their parameter blocks use.
//
// Contract: rotations are stored as Eigen quaternions (x, y, z, w) and perturbed on the RIGHT by a
// rotation vector, R = R_hat * exp(dtheta), so that a tangent-space covariance from
// ceres::Covariance is already in the ordering core/msgs.hpp documents for RigPoseMeasurement.
// (Ceres' own EigenQuaternionManifold perturbs on the left by half a rotation vector.)
// Minus is the inverse of Plus: Minus(Plus(x, d), x) = d for |d| < pi.
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/autodiff_manifold.h>
#include <ceres/rotation.h>

namespace netpen::mapping::internal {

// Quaternion (Eigen x,y,z,w storage) times exp(delta), delta a rotation vector.
struct RightQuaternionPlus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    const T theta2 = delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2];
    T dq[4];  // x, y, z, w
    if (theta2 > T(1e-16)) {
      const T theta = sqrt(theta2);
      const T s = sin(theta * T(0.5)) / theta;
      dq[0] = s * delta[0];
      dq[1] = s * delta[1];
      dq[2] = s * delta[2];
      dq[3] = cos(theta * T(0.5));
    } else {
      dq[0] = T(0.5) * delta[0];
      dq[1] = T(0.5) * delta[1];
      dq[2] = T(0.5) * delta[2];
      dq[3] = T(1.0);
    }
    const Eigen::Map<const Eigen::Quaternion<T>> q(x);
    const Eigen::Map<const Eigen::Quaternion<T>> d(dq);
    Eigen::Map<Eigen::Quaternion<T>> out(x_plus_delta);
    out = (q * d).normalized();
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qy(y);
    const Eigen::Map<const Eigen::Quaternion<T>> qx(x);
    const Eigen::Quaternion<T> d = qx.conjugate() * qy;
    const T wxyz[4] = {d.w(), d.x(), d.y(), d.z()};
    ceres::QuaternionToAngleAxis(wxyz, y_minus_x);
    return true;
  }
};

using RightQuaternionManifold = ceres::AutoDiffManifold<RightQuaternionPlus, 4, 3>;

// A pose as one block [qx qy qz qw px py pz], tangent [dtheta (right), dp]. One block per rig pose
// keeps the rig poses an independent set for Ceres' Schur elimination.
struct PosePlus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    RightQuaternionPlus().Plus(x, delta, x_plus_delta);
    for (int i = 0; i < 3; ++i) x_plus_delta[4 + i] = x[4 + i] + delta[3 + i];
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    RightQuaternionPlus().Minus(y, x, y_minus_x);
    for (int i = 0; i < 3; ++i) y_minus_x[3 + i] = y[4 + i] - x[4 + i];
    return true;
  }
};
using PoseManifold = ceres::AutoDiffManifold<PosePlus, 7, 6>;

// Quaternion storage helpers: a rotation matrix to (x, y, z, w), and back (normalised).
inline std::array<double, 4> to_qstore(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {q.x(), q.y(), q.z(), q.w()};
}
inline Eigen::Matrix3d from_qstore(const double* q) {
  return Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
}

}  // namespace netpen::mapping::internal
