#include "netpen/mapping/internal/pose_uncertainty.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "netpen/mapping/internal/manifolds.hpp"

namespace netpen::mapping::internal {
namespace {

using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix86d = Eigen::Matrix<double, 8, 6>;

bool residual_at(const RigCornersResidual& r, const Pose3& X_WG, Vector8d* out) {
  const auto q = to_qstore(X_WG.linear());
  const Eigen::Vector3d p = X_WG.translation();
  return r(q.data(), p.data(), out->data());
}

// X ⊕ d: rotation right-multiplied by exp(d.head(3)), position plus d.tail(3).
Pose3 plus(const Pose3& X, const Vector6d& d) {
  Pose3 Y = Pose3::Identity();
  Y.linear() = X.linear() * so3_exp(d.head<3>());
  Y.translation() = X.translation() + d.tail<3>();
  return Y;
}

constexpr double kStep = 1e-6;  // rad and m: central differences, truncation ~ step^2

bool rig_jacobian(const RigCornersResidual& r, const Pose3& X_WG, Matrix86d* J) {
  for (int k = 0; k < 6; ++k) {
    Vector6d d = Vector6d::Zero();
    d(k) = kStep;
    Vector8d a, b;
    if (!residual_at(r, plus(X_WG, d), &a) || !residual_at(r, plus(X_WG, -d), &b)) return false;
    J->col(k) = (a - b) / (2 * kStep);
  }
  return true;
}

// The residual's Jacobian with respect to the tag's pose: the corners move with the tag.
bool tag_jacobian(const RigCornersResidual& r, const Pose3& X_WT, const Pose3& X_WG, Matrix86d* K) {
  const Pose3 X_TW = X_WT.inverse();
  std::array<Eigen::Vector3d, 4> p_T;
  for (int i = 0; i < 4; ++i) p_T[i] = X_TW * r.p_map[i];
  for (int k = 0; k < 6; ++k) {
    Vector6d d = Vector6d::Zero();
    d(k) = kStep;
    Vector8d a, b;
    RigCornersResidual ra = r, rb = r;
    const Pose3 Ta = plus(X_WT, d), Tb = plus(X_WT, -d);
    for (int i = 0; i < 4; ++i) {
      ra.p_map[i] = Ta * p_T[i];
      rb.p_map[i] = Tb * p_T[i];
    }
    if (!residual_at(ra, X_WG, &a) || !residual_at(rb, X_WG, &b)) return false;
    K->col(k) = (a - b) / (2 * kStep);
  }
  return true;
}

}  // namespace

bool map_covariance(const std::vector<RigCornersResidual>& res, const std::vector<bool>& used,
                    const std::vector<TagPrior>& tags, const Pose3& X_WG, Matrix6d* out) {
  if (res.size() != used.size() || res.size() != tags.size()) return false;
  std::vector<Matrix86d> J(res.size()), K(res.size());
  Matrix6d H = Matrix6d::Zero();
  for (std::size_t j = 0; j < res.size(); ++j) {
    if (!used[j]) continue;
    if (!rig_jacobian(res[j], X_WG, &J[j]) || !tag_jacobian(res[j], tags[j].X_WT, X_WG, &K[j])) return false;
    H += J[j].transpose() * J[j];
  }
  const Eigen::LDLT<Matrix6d> ldlt(H);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return false;
  const Matrix6d C = ldlt.solve(Matrix6d::Identity());
  Matrix6d S = Matrix6d::Zero();
  for (std::size_t j = 0; j < res.size(); ++j) {
    if (!used[j]) continue;
    const Matrix6d A = C * J[j].transpose() * K[j];
    S += A * tags[j].covariance * A.transpose();
  }
  if (!S.allFinite()) return false;
  *out = 0.5 * (S + S.transpose());
  return true;
}

double chi2(const std::vector<RigCornersResidual>& res, const std::vector<bool>& used, const Pose3& X_WG) {
  double s = 0;
  for (std::size_t j = 0; j < res.size() && j < used.size(); ++j) {
    if (!used[j]) continue;
    Vector8d r;
    if (!residual_at(res[j], X_WG, &r)) return std::numeric_limits<double>::infinity();
    s += r.squaredNorm();
  }
  return s;
}

}  // namespace netpen::mapping::internal
