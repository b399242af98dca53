#include "netpen/mapping/internal/rig_residual.hpp"

#include <cmath>
#include <limits>

#include "netpen/core/tag_geometry.hpp"
#include "netpen/mapping/internal/manifolds.hpp"
#include "netpen/mapping/internal/pinhole.hpp"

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

}  // namespace netpen::mapping::internal
