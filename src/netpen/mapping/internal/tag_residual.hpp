#pragma once
// The map problem's corner residual: one tag observation through one camera of the rig, every
// pose free (rig pose, tag pose, camera extrinsics).
//
// Contract: 8 residuals, (predicted - measured) ideal pixels of each corner whitened by its W
// (pinhole.hpp). Parameters: pose_map_rig (7, PoseManifold), q_map_tag (4, RightQuaternionManifold),
// p_map_tag (3), q_rig_cam (4), p_rig_cam (3); quaternions in Eigen (x, y, z, w) order. Returns false
// (Ceres rejects the step) when a corner is behind the camera.
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/sized_cost_function.h>

namespace netpen::mapping::internal {

// One tag observation through one camera: 4 corners, 8 residuals. Parameters:
// pose_map_rig (7, PoseManifold), q_map_tag, p_map_tag, q_rig_cam, p_rig_cam.
struct TagCornersResidual {
  std::array<Eigen::Vector3d, 4> p_tag;       // corners in the tag frame
  std::array<Eigen::Vector2d, 4> u_meas;      // measured ideal pixels
  std::array<Eigen::Matrix2d, 4> W;           // whitening
  double fx = 0, fy = 0, cx = 0, cy = 0;

  template <typename T>
  bool operator()(const T* pose_mr, const T* q_mt, const T* p_mt, const T* q_rc, const T* p_rc, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const T* q_mr = pose_mr;
    const T* p_mr = pose_mr + 4;
    const Eigen::Map<const Eigen::Quaternion<T>> R_mr(q_mr), R_mt(q_mt), R_rc(q_rc);
    const Eigen::Map<const V3> t_mr(p_mr), t_mt(p_mt), t_rc(p_rc);
    // Compose X_CT once, then map the four corners.
    const Eigen::Quaternion<T> R_cr = R_rc.conjugate();
    const Eigen::Quaternion<T> R_rm = R_mr.conjugate();
    const Eigen::Quaternion<T> R_ct = R_cr * R_rm * R_mt;
    const V3 t_ct = R_cr * (R_rm * (t_mt - t_mr) - t_rc);
    for (int i = 0; i < 4; ++i) {
      const V3 p_c = R_ct * p_tag[i].cast<T>() + t_ct;
      if (p_c.z() <= T(1e-6)) return false;  // behind the camera: reject this step
      const T u = T(fx) * p_c.x() / p_c.z() + T(cx) - T(u_meas[i].x());
      const T v = T(fy) * p_c.y() / p_c.z() + T(cy) - T(u_meas[i].y());
      residual[2 * i] = T(W[i](0, 0)) * u + T(W[i](0, 1)) * v;
      residual[2 * i + 1] = T(W[i](1, 0)) * u + T(W[i](1, 1)) * v;
    }
    return true;
  }
};

// The same residual with analytic Jacobians (the map problem's cost; TagCornersResidual's
// automatic derivatives took about 40 % of a TagSLAM case's build). Its Jacobians are the exact
// ambient derivatives of TagCornersResidual's expression (internal/quaternion_jacobians.hpp), so
// the two agree in value and derivative to rounding (tests/mapping/test_residuals.cpp).
class TagCornersCost final : public ceres::SizedCostFunction<8, 7, 4, 3, 4, 3> {
 public:
  explicit TagCornersCost(const TagCornersResidual& r) : r_(r) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  const TagCornersResidual& functor() const { return r_; }

 private:
  TagCornersResidual r_;
};

}  // namespace netpen::mapping::internal
