#include "netpen/mapping/internal/pinhole.hpp"

#include <cmath>
#include <limits>

#include "netpen/core/tag_geometry.hpp"

namespace netpen::mapping::internal {

bool corner_whitening(const vision::CameraModel& camera, const Eigen::Vector2d& ideal_px, double sigma_px,
                      Eigen::Matrix2d* W) {
  if (camera.intrinsics().model == vision::DistortionModel::kNone) {
    *W = Eigen::Matrix2d::Identity() / sigma_px;
    return true;
  }
  // Central differences on OpenCV's forward model; the lens map is smooth on this scale.
  constexpr double h = 0.5;
  Eigen::Matrix2d J;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    d[k] = h;
    const Eigen::Vector2d a = camera.distort_px(ideal_px + d);
    const Eigen::Vector2d b = camera.distort_px(ideal_px - d);
    if (!a.allFinite() || !b.allFinite()) return false;
    J.col(k) = (a - b) / (2.0 * h);
  }
  if (!(std::abs(J.determinant()) > 1e-6)) return false;
  *W = J / sigma_px;
  return true;
}

double corners_rms_px(const Pinhole& cam, const Pose3& X_CT, double size_m,
                      const std::array<Eigen::Vector2d, 4>& ideal_px) {
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2d u;
    if (!cam.project(X_CT * tag_corner_in_tag(i, size_m), &u)) return std::numeric_limits<double>::infinity();
    sum += (u - ideal_px[i]).squaredNorm();
  }
  return std::sqrt(sum / 4.0);
}

}  // namespace netpen::mapping::internal
