#include "netpen/vision/internal/pose_refine.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace netpen::vision::internal {

namespace {

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// Residuals r (8) and, if J is given, their Jacobian (8x6: [dtheta (left), dt]). False if a point
// is at or behind the camera.
bool residuals(const std::array<Eigen::Vector3d, 4>& p_O, const std::array<Eigen::Vector2d, 4>& u_px,
               const PinholeK& K, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
               Eigen::Matrix<double, 8, 1>* r, Eigen::Matrix<double, 8, 6>* J) {
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d q = R * p_O[static_cast<std::size_t>(i)];  // rotated, before translation
    const Eigen::Vector3d p = q + t;
    if (!(p.z() > 0.0)) return false;
    const double iz = 1.0 / p.z();
    (*r)(2 * i) = K.fx * p.x() * iz + K.cx - u_px[static_cast<std::size_t>(i)].x();
    (*r)(2 * i + 1) = K.fy * p.y() * iz + K.cy - u_px[static_cast<std::size_t>(i)].y();
    if (J) {
      Eigen::Matrix<double, 2, 3> dpi;
      dpi << K.fx * iz, 0.0, -K.fx * p.x() * iz * iz, 0.0, K.fy * iz, -K.fy * p.y() * iz * iz;
      Eigen::Matrix3d skew_q;  // d(exp(w) q)/dw at w = 0 is -[q]x
      skew_q << 0.0, -q.z(), q.y(), q.z(), 0.0, -q.x(), -q.y(), q.x(), 0.0;
      J->block<2, 3>(2 * i, 0) = -dpi * skew_q;
      J->block<2, 3>(2 * i, 3) = dpi;
    }
  }
  return true;
}

}  // namespace

double reprojection_cost(const std::array<Eigen::Vector3d, 4>& p_O, const std::array<Eigen::Vector2d, 4>& u_px,
                         const PinholeK& K, const Pose3& X_CO) {
  Eigen::Matrix<double, 8, 1> r;
  if (!residuals(p_O, u_px, K, X_CO.linear(), X_CO.translation(), &r, nullptr)) {
    return std::numeric_limits<double>::infinity();
  }
  return r.squaredNorm();
}

bool refine_pose_lm(const std::array<Eigen::Vector3d, 4>& p_O, const std::array<Eigen::Vector2d, 4>& u_px,
                    const PinholeK& K, Pose3* X_CO, const PoseRefineOptions& options) {
  if (!X_CO->matrix().allFinite() || !(K.fx > 0) || !(K.fy > 0)) return false;
  for (std::size_t i = 0; i < 4; ++i) {
    if (!p_O[i].allFinite() || !u_px[i].allFinite()) return false;
  }
  Eigen::Matrix3d R = X_CO->linear();
  Eigen::Vector3d t = X_CO->translation();
  Eigen::Matrix<double, 8, 1> r;
  Eigen::Matrix<double, 8, 6> J;
  if (!residuals(p_O, u_px, K, R, t, &r, &J)) return false;
  double cost = r.squaredNorm();
  const double cost0 = cost;
  // Marquardt's scaled damping, A = H + lambda diag(H), lambda from 1e-3 and x10 / x0.1 per
  // rejected / accepted step: the schedule of OpenCV's CvLevMarq, so that from a poor start the
  // two take similar paths and reach the same minimum.
  double lambda = 1e-3;
  bool improved = false;
  for (int it = 0; it < options.max_iterations; ++it) {
    const Eigen::Matrix<double, 6, 6> H = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> g = J.transpose() * r;
    // Try steps with growing damping until one lowers the cost (at most a few dozen).
    bool accepted = false;
    Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
    for (int tries = 0; tries < 32 && !accepted; ++tries) {
      Eigen::Matrix<double, 6, 6> A = H;
      A.diagonal() += lambda * H.diagonal().cwiseMax(1e-12);
      step = -A.ldlt().solve(g);
      if (!step.allFinite()) {
        lambda *= 10.0;
        continue;
      }
      // The model's decrease, |r|^2 - |r + J s|^2: below the cost's rounding there is nothing left.
      const double predicted = -(2.0 * g.dot(step) + step.dot(H * step));
      if (!(predicted > options.cost_tolerance * cost)) {
        it = options.max_iterations;  // converged
        break;
      }
      const Eigen::Matrix3d R_new = exp_so3(step.head<3>()) * R;
      const Eigen::Vector3d t_new = t + step.tail<3>();
      Eigen::Matrix<double, 8, 1> r_new;
      Eigen::Matrix<double, 8, 6> J_new;
      if (residuals(p_O, u_px, K, R_new, t_new, &r_new, &J_new) && r_new.squaredNorm() < cost) {
        R = R_new;
        t = t_new;
        r = r_new;
        J = J_new;
        cost = r.squaredNorm();
        lambda = std::max(lambda * 0.1, 1e-15);
        accepted = true;
        improved = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!accepted || step.norm() < options.step_tolerance) break;
  }
  if (!improved || !(cost < cost0)) return false;
  // Re-orthonormalise (products of exp() drift at 1e-16 per step).
  const Eigen::Quaterniond q(R);
  X_CO->linear() = q.normalized().toRotationMatrix();
  X_CO->translation() = t;
  return true;
}

}  // namespace netpen::vision::internal
