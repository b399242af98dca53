#pragma once
// Surveyed measurements on the map's tags (TagSLAM's distance, coordinate and plane measurements,
// docs/tagslam.md): a tape-measured distance between two tag points, and a point's coordinate
// along a direction of the map frame (a plane measurement is one coordinate per tag, of its
// centre).
//
// Contract: whitened residuals (value - measured) / sigma for ceres::AutoDiffCostFunction;
// parameters are tag rotations (4, Eigen x, y, z, w) and positions (3) in the map frame; points
// are given in their tag's frame (core/tag_geometry.hpp). Pure functions of their inputs.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace netpen::mapping::internal {

// |X_W(b) - X_W(a)| = distance, X_W(t) = R_WT p_T + p_WT.
struct PointDistanceResidual {
  Eigen::Vector3d p_Ta = Eigen::Vector3d::Zero(), p_Tb = Eigen::Vector3d::Zero();
  double distance_m = 0, inv_sigma = 1;

  template <typename T>
  bool operator()(const T* q_a, const T* p_a, const T* q_b, const T* p_b, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const V3 xa = Eigen::Map<const Eigen::Quaternion<T>>(q_a) * p_Ta.cast<T>() + Eigen::Map<const V3>(p_a);
    const V3 xb = Eigen::Map<const Eigen::Quaternion<T>>(q_b) * p_Tb.cast<T>() + Eigen::Map<const V3>(p_b);
    const V3 d = xb - xa;
    // The norm's derivative is undefined at zero length; a measured distance of 0 between two
    // distinct points does not occur (the parser requires distance > 0).
    const T n2 = d.squaredNorm();
    if (!(n2 > T(1e-24))) return false;
    residual[0] = (sqrt(n2) - T(distance_m)) * T(inv_sigma);
    return true;
  }
};

// direction_W . X_W = value (direction unit).
struct PointCoordinateResidual {
  Eigen::Vector3d p_T = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_W = Eigen::Vector3d::UnitZ();
  double value_m = 0, inv_sigma = 1;

  template <typename T>
  bool operator()(const T* q, const T* p, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const V3 x = Eigen::Map<const Eigen::Quaternion<T>>(q) * p_T.cast<T>() + Eigen::Map<const V3>(p);
    residual[0] = (direction_W.cast<T>().dot(x) - T(value_m)) * T(inv_sigma);
    return true;
  }
};

}  // namespace netpen::mapping::internal
