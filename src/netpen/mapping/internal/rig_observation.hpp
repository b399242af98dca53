#pragma once
// One tag detection prepared for the rig-pose problems: finite, non-degenerate ideal corners with
// their distortion whitening (pinhole.hpp) and, when asked, both IPPE pose candidates.
//
// Contract: prepare_* return false (and leave *obs partly written) for an unusable detection; the
// caller sets camera, size_m and, for the rig-pose solver, X_WT.
#include <array>

#include <Eigen/Core>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::mapping::internal {

// The two IPPE solutions for a square tag, best first, from vision::estimate_tag_pose (OpenCV
// SOLVEPNP_IPPE_SQUARE on the ideal pixels, with its OpenCV 4.6 workarounds) with every acceptance
// gate open: mapping decides flips and outliers itself, with more information than one detection.
struct TagPoseCandidates {
  std::array<Pose3, 2> X_CT{Pose3::Identity(), Pose3::Identity()};
  std::array<double, 2> rms_px{0.0, 0.0};
  int count = 0;                 // 1 or 2
  double ambiguity_ratio = 1.0;  // rms[1] / rms[0] (large = unambiguous); inf with one solution
};
bool tag_pose_candidates(const vision::CameraModel& camera, const TagObservation& t, double size_m,
                         TagPoseCandidates* out);

struct RigObs {
  int camera = 0;
  int id = -1;
  Pose3 X_WT = Pose3::Identity();
  double size_m = 0.0;
  std::array<Eigen::Vector2d, 4> ideal_px{};
  std::array<Eigen::Matrix2d, 4> W{};  // whitening (corner_whitening)
  TagPoseCandidates cand;
};

// Fills obs.ideal_px/W/cand from a detection; false if unusable (non-finite, degenerate, lens).
bool prepare_rig_obs(const vision::CameraModel& camera, const TagObservation& t, double sigma_px, RigObs* obs);
// The corner part of prepare_rig_obs (ideal_px, W, id; finite corners, lens whitening, a quad that
// is not degenerate), without the per-tag IPPE candidates (a warm-started frame does not need them).
bool prepare_rig_corners(const vision::CameraModel& camera, const TagObservation& t, double sigma_px, RigObs* obs);

}  // namespace netpen::mapping::internal
