#pragma once
// Per-tag pose from one detection: OpenCV's SOLVEPNP_IPPE_SQUARE on the undistorted corners.
//
// A planar square seen by a pinhole camera has, in general, two poses that explain its corners: the
// true one and a "flipped" one, mirrored about the line of sight. IPPE returns both. Which one is
// right is decided by the reprojection error; when both fit about equally well (small tags, noise),
// the choice is a coin toss and a flipped pose would throw the map or the localizer off by tens of
// degrees. So, in the manner of TagSLAM, observations at risk are dropped with documented thresholds
// (TagPoseParams below), and the reason is reported.
//
// Definitions used in the result:
//   view angle     angle between the tag's normal (+z, out of the printed face) and the direction from
//                  the tag centre to the camera: 0 = head-on, 90 deg = edge-on.
//   ambiguity      rms_best / rms_second, in [0, 1]; near 1 means the two poses are indistinguishable
//                  (ratio of errors plus 1e-9 px each, so that two exact fits give 1).
//   flip angle     angle between the tag normals of the two solutions: how wrong the other one is.
#include <array>
#include <string>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::vision {

// Every key optional in YAML (`tag_pose:` section); defaults below.
struct TagPoseParams {
  // Edge-on views foreshorten the tag to a sliver whose corners carry little depth information.
  // TagSLAM's minimum_viewing_angle is 20 deg above the tag plane, i.e. a view angle of at most 70.
  double max_view_angle_deg = 70.0;
  // Tags whose shortest edge (undistorted px) is below this give noisy, flip-prone poses: with
  // 0.2 px corner noise a 20 px tag tilted 10-20 deg picks the mirror pose 25-40 % of the time, a
  // 40 px one under 10 % (tests/vision/test_tag_pose.cpp, docs/vision-frontend.md).
  double min_side_px = 20.0;
  // Ambiguity above this AND a flip angle above max_flip_angle_deg: the pose may be the mirror one.
  // PhotonVision recommends 0.2; 0.3 keeps more moderately tilted tags, the size rule doing the rest.
  double max_ambiguity_ratio = 0.3;
  // Below this the two solutions agree anyway (near head-on) and either is harmless.
  double max_flip_angle_deg = 10.0;
  // The best solution must explain the corners to this RMS (px); worse means a bad detection.
  double max_reprojection_rms_px = 1.5;
};

TagPoseParams parse_tag_pose_params(const io::YamlNode& node);
void validate(const TagPoseParams& params);  // throws std::invalid_argument

enum class TagPoseStatus {
  kAccepted,
  kInvalidInput,  // non-finite corners or a non-positive tag size
  kSolverFailed,  // OpenCV found no solution
  kBehindCamera,  // best solution places the tag behind the camera
  kTooSmall,
  kShallowView,
  kAmbiguous,
  kBadFit,
};

const char* to_string(TagPoseStatus status);

struct TagPoseSolution {
  Pose3 X_CT = Pose3::Identity();  // tag frame of core/tag_geometry.hpp in camera frame C
  double reprojection_rms_px = 0.0;         // RMS corner distance in ideal (undistorted) pixels
};

struct TagPoseResult {
  int id = -1;
  int num_solutions = 0;                      // 0, 1 or 2
  std::array<TagPoseSolution, 2> solutions{};  // [0] is the best; [1] valid if num_solutions == 2
  double ambiguity_ratio = 0.0;
  double flip_angle_rad = 0.0;
  double view_angle_rad = 0.0;  // of the best solution
  double min_side_px = 0.0;
  double distance_m = 0.0;      // camera to tag centre, best solution
  bool accepted = false;
  TagPoseStatus status = TagPoseStatus::kInvalidInput;
  std::string reason;  // human-readable; empty when accepted

  const Pose3& X_CT() const { return solutions[0].X_CT; }
};

// `size_m` is the black-square edge (core/tag_geometry.hpp). Uses obs.corners_undistorted_px and the
// camera's K (the distortion has been removed already). Never throws for bad observations; the
// status says why a result is not accepted.
TagPoseResult estimate_tag_pose(const TagObservation& obs, double size_m, const CameraModel& camera,
                                const TagPoseParams& params = {});

}  // namespace netpen::vision
