#include "netpen/mapping/internal/tag_residual.hpp"

#include <algorithm>

#include "netpen/mapping/internal/quaternion_jacobians.hpp"

namespace netpen::mapping::internal {

bool TagCornersCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  using quat::Vec4;
  using Mat34 = quat::Mat34;
  const Vec4 q_mr = Eigen::Map<const Vec4>(parameters[0]);
  const Eigen::Vector3d t_mr = Eigen::Map<const Eigen::Vector3d>(parameters[0] + 4);
  const Vec4 q_mt = Eigen::Map<const Vec4>(parameters[1]);
  const Eigen::Vector3d t_mt = Eigen::Map<const Eigen::Vector3d>(parameters[2]);
  const Vec4 q_rc = Eigen::Map<const Vec4>(parameters[3]);
  const Eigen::Vector3d t_rc = Eigen::Map<const Eigen::Vector3d>(parameters[4]);
  // As TagCornersResidual: q_ct = (conj(q_rc) conj(q_mr)) q_mt; t_ct = rot(c_rc, rot(c_mr, t_mt - t_mr) - t_rc).
  const Vec4 c_rc = quat::conjugate(q_rc), c_mr = quat::conjugate(q_mr);
  const Vec4 m = quat::product(c_rc, c_mr);
  const Vec4 q_ct = quat::product(m, q_mt);
  const Eigen::Vector3d s = t_mt - t_mr;
  const Eigen::Matrix3d M_mr = quat::rotate_jacobian_v(c_mr), M_rc = quat::rotate_jacobian_v(c_rc);
  const Eigen::Vector3d b = M_mr * s - t_rc;
  const Eigen::Vector3d t_ct = M_rc * b;
  const Eigen::Matrix3d M_ct = quat::rotate_jacobian_v(q_ct);

  const bool want = jacobians != nullptr;
  Eigen::Matrix4d dqct_dqmt, dqct_dqmr, dqct_dqrc;
  Mat34 dtct_dqmr, dtct_dqrc;
  Eigen::Matrix3d dtct_dtmt;
  if (want) {
    const Eigen::Matrix4d C = quat::conjugate_jacobian();
    dqct_dqmt = quat::product_jacobian_right(m);
    const Eigen::Matrix4d dqct_dm = quat::product_jacobian_left(q_mt);
    dqct_dqmr = dqct_dm * quat::product_jacobian_right(c_rc) * C;
    dqct_dqrc = dqct_dm * quat::product_jacobian_left(c_mr) * C;
    dtct_dtmt = M_rc * M_mr;
    dtct_dqmr = M_rc * quat::rotate_jacobian_q(c_mr, s) * C;
    dtct_dqrc = quat::rotate_jacobian_q(c_rc, b) * C;
  }
  Eigen::Matrix<double, 8, 7, Eigen::RowMajor> J_pose;
  Eigen::Matrix<double, 8, 4, Eigen::RowMajor> J_qmt, J_qrc;
  Eigen::Matrix<double, 8, 3, Eigen::RowMajor> J_tmt, J_trc;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& p_t = r_.p_tag[static_cast<std::size_t>(i)];
    const Eigen::Vector3d p_c = M_ct * p_t + t_ct;
    if (p_c.z() <= 1e-6) return false;  // behind the camera: reject this step
    const double iz = 1.0 / p_c.z();
    const Eigen::Vector2d e(r_.fx * p_c.x() * iz + r_.cx - r_.u_meas[static_cast<std::size_t>(i)].x(),
                            r_.fy * p_c.y() * iz + r_.cy - r_.u_meas[static_cast<std::size_t>(i)].y());
    const Eigen::Matrix2d& W = r_.W[static_cast<std::size_t>(i)];
    Eigen::Map<Eigen::Vector2d>(residuals + 2 * i) = W * e;
    if (!want) continue;
    Eigen::Matrix<double, 2, 3> dpi;
    dpi << r_.fx * iz, 0.0, -r_.fx * p_c.x() * iz * iz, 0.0, r_.fy * iz, -r_.fy * p_c.y() * iz * iz;
    const Eigen::Matrix<double, 2, 3> G = W * dpi;  // d residual / d p_c
    const Mat34 dpc_dqct = quat::rotate_jacobian_q(q_ct, p_t);
    const Eigen::Matrix<double, 2, 3> G_t = G * dtct_dtmt;  // d residual / d t_mt
    J_pose.block<2, 4>(2 * i, 0) = G * (dpc_dqct * dqct_dqmr + dtct_dqmr);
    J_pose.block<2, 3>(2 * i, 4) = -G_t;
    J_qmt.block<2, 4>(2 * i, 0) = G * dpc_dqct * dqct_dqmt;
    J_tmt.block<2, 3>(2 * i, 0) = G_t;
    J_qrc.block<2, 4>(2 * i, 0) = G * (dpc_dqct * dqct_dqrc + dtct_dqrc);
    J_trc.block<2, 3>(2 * i, 0) = -G * M_rc;
  }
  if (want) {
    auto put = [](double* out, const auto& J) {
      if (out) std::copy(J.data(), J.data() + J.size(), out);  // both row-major
    };
    put(jacobians[0], J_pose);
    put(jacobians[1], J_qmt);
    put(jacobians[2], J_tmt);
    put(jacobians[3], J_qrc);
    put(jacobians[4], J_trc);
  }
  return true;
}

}  // namespace netpen::mapping::internal
