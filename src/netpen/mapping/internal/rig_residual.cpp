#include "netpen/mapping/internal/rig_residual.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "netpen/core/tag_geometry.hpp"
#include "netpen/mapping/internal/manifolds.hpp"
#include "netpen/mapping/internal/pinhole.hpp"
#include "netpen/mapping/internal/quaternion_jacobians.hpp"

namespace netpen::mapping::internal {

// Whitened residuals of one observation at a rig pose, as the refinement sees them.
RigCornersResidual make_rig_residual(const RigObs& o, const vision::CameraModel& cam) {
  RigCornersResidual r;
  for (int i = 0; i < 4; ++i) r.p_map[i] = o.X_WT * tag_corner_in_tag(i, o.size_m);
  r.u_meas = o.ideal_px;
  r.W = o.W;
  const Pose3 X_CG = cam.X_GC().inverse();
  r.R_CG = X_CG.linear();
  r.p_CG = X_CG.translation();
  const Pinhole ph = Pinhole::of(cam);
  r.fx = ph.fx;
  r.fy = ph.fy;
  r.cx = ph.cx;
  r.cy = ph.cy;
  return r;
}

// Distorted-pixel corner RMS of one residual functor at a pose; +inf if behind the camera.
double whitened_rms_px(const RigCornersResidual& r, const Pose3& X_WG, double sigma_px) {
  const auto q = to_qstore(X_WG.linear());
  const Eigen::Vector3d p = X_WG.translation();
  double res[8];
  if (!r(q.data(), p.data(), res)) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (double v : res) s += v * v;
  return std::sqrt(s / 4.0) * sigma_px;
}

bool RigCornersCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  // As RigCornersResidual: p_c = R_CG rot(conj(q_mr), p_map - t_mr) + p_CG.
  const quat::Vec4 q_mr = Eigen::Map<const quat::Vec4>(parameters[0]);
  const Eigen::Vector3d t_mr = Eigen::Map<const Eigen::Vector3d>(parameters[1]);
  const quat::Vec4 c_mr = quat::conjugate(q_mr);
  const Eigen::Matrix3d M = quat::rotate_jacobian_v(c_mr);
  const bool want_q = jacobians && jacobians[0];
  const bool want_t = jacobians && jacobians[1];
  Eigen::Matrix<double, 8, 4, Eigen::RowMajor> Jq;
  Eigen::Matrix<double, 8, 3, Eigen::RowMajor> Jt;
  const Eigen::Matrix3d RM = r_.R_CG * M;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d d = r_.p_map[static_cast<std::size_t>(i)] - t_mr;
    const Eigen::Vector3d p_c = r_.R_CG * (M * d) + r_.p_CG;
    if (p_c.z() <= 1e-6) return false;
    const double iz = 1.0 / p_c.z();
    const Eigen::Vector2d e(r_.fx * p_c.x() * iz + r_.cx - r_.u_meas[static_cast<std::size_t>(i)].x(),
                            r_.fy * p_c.y() * iz + r_.cy - r_.u_meas[static_cast<std::size_t>(i)].y());
    const Eigen::Matrix2d& W = r_.W[static_cast<std::size_t>(i)];
    Eigen::Map<Eigen::Vector2d>(residuals + 2 * i) = W * e;
    if (!want_q && !want_t) continue;
    Eigen::Matrix<double, 2, 3> dpi;
    dpi << r_.fx * iz, 0.0, -r_.fx * p_c.x() * iz * iz, 0.0, r_.fy * iz, -r_.fy * p_c.y() * iz * iz;
    const Eigen::Matrix<double, 2, 3> G = W * dpi;
    if (want_q) {
      Jq.block<2, 4>(2 * i, 0) = G * r_.R_CG * quat::rotate_jacobian_q(c_mr, d) * quat::conjugate_jacobian();
    }
    if (want_t) Jt.block<2, 3>(2 * i, 0) = -G * RM;
  }
  if (want_q) std::copy(Jq.data(), Jq.data() + Jq.size(), jacobians[0]);
  if (want_t) std::copy(Jt.data(), Jt.data() + Jt.size(), jacobians[1]);
  return true;
}

}  // namespace netpen::mapping::internal
