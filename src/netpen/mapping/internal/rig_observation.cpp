#include "netpen/mapping/internal/rig_observation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "netpen/mapping/internal/pinhole.hpp"
#include "netpen/vision/tag_pose.hpp"

namespace netpen::mapping::internal {

bool tag_pose_candidates(const vision::CameraModel& camera, const TagObservation& t, double size_m,
                         TagPoseCandidates* out) {
  // vision::estimate_tag_pose does the IPPE (with OpenCV 4.6's workarounds and an LM polish of both
  // solutions, each in its own basin); mapping makes its own acceptance decisions (consensus, gravity, history), so
  // every geometric gate of the front end is opened here and only the two solutions are used.
  vision::TagPoseParams open;
  open.max_view_angle_deg = 90.0;
  open.min_side_px = 0.0;
  open.max_ambiguity_ratio = 1.0;
  open.max_flip_angle_deg = 180.0;
  open.max_reprojection_rms_px = std::numeric_limits<double>::max();
  const vision::TagPoseResult r = vision::estimate_tag_pose(t, size_m, camera, open);
  if (r.num_solutions == 0) return false;
  const Pinhole cam = Pinhole::of(camera);
  out->count = 0;
  for (int s = 0; s < r.num_solutions; ++s) {
    const Pose3& T = r.solutions[static_cast<std::size_t>(s)].X_CT;
    if (!T.matrix().allFinite() || T.translation().z() <= 0.0) continue;
    out->X_CT[static_cast<std::size_t>(out->count)] = T;
    out->rms_px[static_cast<std::size_t>(out->count)] = corners_rms_px(cam, T, size_m, t.corners_undistorted_px);
    ++out->count;
  }
  if (out->count == 0) return false;
  if (out->count == 2 && out->rms_px[1] < out->rms_px[0]) {
    std::swap(out->X_CT[0], out->X_CT[1]);
    std::swap(out->rms_px[0], out->rms_px[1]);
  }
  out->ambiguity_ratio = out->count == 2 ? out->rms_px[1] / std::max(out->rms_px[0], 1e-9)
                                         : std::numeric_limits<double>::infinity();
  return true;
}

bool prepare_rig_obs(const vision::CameraModel& camera, const TagObservation& t, double sigma_px, RigObs* obs) {
  return prepare_rig_corners(camera, t, sigma_px, obs) && tag_pose_candidates(camera, t, obs->size_m, &obs->cand);
}

bool prepare_rig_corners(const vision::CameraModel& camera, const TagObservation& t, double sigma_px, RigObs* obs) {
  for (int i = 0; i < 4; ++i) {
    if (!t.corners_px[i].allFinite() || !t.corners_undistorted_px[i].allFinite()) return false;
  }
  obs->ideal_px = t.corners_undistorted_px;
  obs->id = t.id;
  for (int i = 0; i < 4; ++i) {
    if (!corner_whitening(camera, obs->ideal_px[i], sigma_px, &obs->W[i])) return false;
  }
  // A tag smaller than a few pixels, or with collapsed corners, gives no usable pose.
  const Eigen::Vector2d d1 = obs->ideal_px[2] - obs->ideal_px[0];
  const Eigen::Vector2d d2 = obs->ideal_px[3] - obs->ideal_px[1];
  return std::abs(d1.x() * d2.y() - d1.y() * d2.x()) >= 4.0;
}

}  // namespace netpen::mapping::internal
