#pragma once
// What TagSLAM writes, and reading TagSLAM's results back (docs/tagslam.md):
//  - poses.yaml: `bodies:` with each static body's pose and its tags' poses in the body, TagSLAM's
//    noise convention (position_noise and rotation_noise in the tag's own frame), the camera rig as
//    a moving body with `default_tag_size: 0` and `tags: []`; mapping::load_tag_map reads it back.
//  - camera_poses.yaml: X_rig_cam per camera with its R (square root of the inverse covariance; for a
//    camera calibrated from the data, from the solve's covariance of its extrinsics).
//  - the rig trajectory as TUM lines `t x y z qx qy qz qw` (E frame, TagSLAM's rig frame).
//  - the regression suite's reference files: reference_tags.yaml ({id: {body, position,
//    quaternion_xyzw}}), reference_cams.yaml ({camK: {position, quaternion_xyzw, rig}}), a TUM file.
// Files are written atomically (io/atomic_file.hpp).
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"
#include "netpen/tagslam/run.hpp"

namespace netpen::tagslam {

std::string format_poses_yaml(const Project& project, const RunResult& result);
std::string format_camera_poses_yaml(const Project& project, const RunResult& result);
// camera_poses.yaml's R for an extrinsic X_GC with the solver's covariance (MapBuildReport::
// camera_extrinsics_covariance: [rotation (right), position (rig frame)]): the upper-triangular
// square root of the inverse covariance in the pose's own frame, columns in the file's
// [position, rotation] order (Sigma = (R^T R)^-1); nullopt when the covariance is not positive definite.
std::optional<Eigen::Matrix<double, 6, 6>> extrinsics_sqrt_information(const Eigen::Matrix<double, 6, 6>& cov,
                                                                       const Pose3& X_GC);
std::string format_tum(const std::vector<std::pair<Time, Pose3>>& trajectory);
// poses.yaml, camera_poses.yaml and rig.tum into dir (created if missing).
void write_outputs(const std::filesystem::path& dir, const Project& project, const RunResult& result);

struct ReferencePose {
  std::string body;  // reference_tags: the body; reference_cams: the `rig` it is relative to
  Pose3 X = Pose3::Identity();
};
std::map<int, ReferencePose> load_reference_tags(const std::filesystem::path& path);
std::map<std::string, ReferencePose> load_reference_cams(const std::filesystem::path& path);
// TUM lines (comments '#' skipped); stamps to integer ns from their decimal text.
std::vector<std::pair<Time, Pose3>> load_tum(const std::filesystem::path& path);

}  // namespace netpen::tagslam
