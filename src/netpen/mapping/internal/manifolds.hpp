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

// The gauge keyframe of a map built without a reference tag. Tags, depth and gravity cannot fix the
// map's x, y and yaw, so those of the first keyframe are held; its roll and pitch (observed through
// every keyframe's gravity prior) and its z (observed through every depth prior) stay free, so one
// keyframe's own gravity and depth errors are not baked into the whole map. Storage as PosePlus
// ([qx qy qz qw px py pz]); tangent [droll, dpitch] if kFreeTilt, then [dz] if kFreeDepth, with
// roll/pitch/yaw the ZYX Euler angles of R (R = Rz(yaw) Ry(pitch) Rx(roll); valid away from pitch
// +-90 deg, which a levelled ROV never reaches). Plus keeps the sign of the stored quaternion.
template <bool kFreeTilt, bool kFreeDepth>
struct GaugePosePlus {
  static constexpr int kTangent = (kFreeTilt ? 2 : 0) + (kFreeDepth ? 1 : 0);

  template <typename T>
  static void euler(const T* q, T* rpy) {
    const T &x = q[0], &y = q[1], &z = q[2], &w = q[3];
    const T n2 = x * x + y * y + z * z + w * w;  // the stored quaternion may drift off unit norm
    rpy[0] = atan2(T(2) * (w * x + y * z), n2 - T(2) * (x * x + y * y));
    T s = T(2) * (w * y - z * x) / n2;
    if (s > T(1)) s = T(1);
    if (s < T(-1)) s = T(-1);
    rpy[1] = asin(s);
    rpy[2] = atan2(T(2) * (w * z + x * y), n2 - T(2) * (y * y + z * z));
  }

  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    T rpy[3];
    euler(x, rpy);
    if constexpr (kFreeTilt) {
      rpy[0] += delta[0];
      rpy[1] += delta[1];
    }
    const T cr = cos(rpy[0] * T(0.5)), sr = sin(rpy[0] * T(0.5));
    const T cp = cos(rpy[1] * T(0.5)), sp = sin(rpy[1] * T(0.5));
    const T cy = cos(rpy[2] * T(0.5)), sy = sin(rpy[2] * T(0.5));
    T q[4] = {sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
              cr * cp * cy + sr * sp * sy};
    const T dot = q[0] * x[0] + q[1] * x[1] + q[2] * x[2] + q[3] * x[3];
    const T sign = dot < T(0) ? T(-1) : T(1);
    for (int i = 0; i < 4; ++i) x_plus_delta[i] = sign * q[i];
    x_plus_delta[4] = x[4];
    x_plus_delta[5] = x[5];
    x_plus_delta[6] = x[6];
    if constexpr (kFreeDepth) x_plus_delta[6] += delta[kFreeTilt ? 2 : 0];
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    if constexpr (kFreeTilt) {
      T ey[3], ex[3];
      euler(y, ey);
      euler(x, ex);
      const T pi = T(3.14159265358979323846);
      for (int i = 0; i < 2; ++i) {
        T d = ey[i] - ex[i];
        if (d > pi) d -= T(2) * pi;
        if (d < -pi) d += T(2) * pi;
        y_minus_x[i] = d;
      }
    }
    if constexpr (kFreeDepth) y_minus_x[kFreeTilt ? 2 : 0] = y[6] - x[6];
    return true;
  }
};
using GaugePoseManifoldTiltDepth = ceres::AutoDiffManifold<GaugePosePlus<true, true>, 7, 3>;
using GaugePoseManifoldTilt = ceres::AutoDiffManifold<GaugePosePlus<true, false>, 7, 2>;
using GaugePoseManifoldDepth = ceres::AutoDiffManifold<GaugePosePlus<false, true>, 7, 1>;

// Quaternion storage helpers: a rotation matrix to (x, y, z, w), and back (normalised).
inline std::array<double, 4> to_qstore(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {q.x(), q.y(), q.z(), q.w()};
}
inline Eigen::Matrix3d from_qstore(const double* q) {
  return Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
}

}  // namespace netpen::mapping::internal
