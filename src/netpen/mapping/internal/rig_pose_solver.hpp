#pragma once
// Robust rig pose from tags with known poses: the localizer's core and the map builder's
// initialiser.
//
// Contract: solve_rig_pose searches the hypotheses (each tag's two IPPE solutions through its map
// pose and the camera's extrinsics, and opt.previous), picks the best supported one (consensus at
// opt.consensus_px; ties on the previous estimate, tilt against opt.up_rig, error), decides a single
// tag's planar flip (FlipRule), and refines with refine_rig_pose. Inputs are not modified; no I/O.
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <ceres/solver.h>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/mapping/internal/rig_observation.hpp"
#include "netpen/mapping/internal/rig_residual.hpp"
#include "netpen/mapping/internal/robust_loss.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::mapping::internal {

// Solver options of every single-rig-pose refinement (6 unknowns: dense QR, one thread, tight
// tolerances, silent).
ceres::Solver::Options rig_solver_options(int max_iterations);

// How a single-tag frame's two-fold ambiguity was decided; kAmbiguous: it could not be, no pose.
enum class FlipRule { kNotSingle, kPrevious, kGravity, kError, kAmbiguous };

struct RigSolveOptions {
  RobustLossKind loss = RobustLossKind::kHuber;
  double loss_scale = 2.0;
  double sigma_px = 0.5;
  double consensus_px = 20.0;
  double reject_px = 2.5;
  int max_iterations = 10;
  std::optional<Pose3> previous;           // recent previous estimate, if any
  double prev_max_rotation_rad = 0.26;
  Eigen::Vector3d up_rig = Eigen::Vector3d(0, 0, -1);  // unit specific force in the rig
  double max_tilt_rad = 0.52;
  // Single tag, flip undecided by previous estimate and gravity: accept the lower-error solution only
  // if the other's chi2 (sum of squared corner errors / sigma^2) is larger by this; otherwise no pose.
  double min_flip_chi2_gap = 16.0;
  bool compute_covariance = true;
  // refine_rig_pose only: hold the starting position, solve the rotation alone (a position known
  // better than the views give it; the covariance is then not computed).
  bool hold_position = false;
};

struct RigSolveResult {
  bool ok = false;
  Pose3 X_WG = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Identity();  // [rotation (right), position]
  std::vector<bool> used;                       // per input observation
  int used_count = 0;
  double rms_px = 0.0;                          // distorted-pixel RMS over used corners
  FlipRule flip = FlipRule::kNotSingle;
};

RigSolveResult solve_rig_pose(const std::vector<RigObs>& obs, const std::vector<vision::CameraModel>& cameras,
                              const RigSolveOptions& opt);

// solve_rig_pose's last step, from a starting pose: Ceres refinement over the residuals in `use`
// (opt's loss, iterations), then every residual above opt.reject_px is dropped and the rest solved
// again until the set settles (at most 3 rounds, then one last solve). Covariance (when
// opt.compute_covariance): (J^T J)^-1 in the tangent space [dtheta (right), dp], J the robustified
// Jacobian at the solution from Problem::EvaluateResidualBlock — the quantity ceres::Covariance
// (DENSE_SVD, loss applied) returns, whose set-up costs more than this 6-unknown solve; a
// reciprocal condition number below 1e-14 (its default) is rank deficient: not ok. ok = false also
// when a solve fails or no residual is left. used/used_count/rms_px as in RigSolveResult.
RigSolveResult refine_rig_pose(const std::vector<RigCornersResidual>& res, std::vector<bool> use, const Pose3& T0,
                               const RigSolveOptions& opt);

// Angle between the rig's predicted specific-force direction and up_rig.
double tilt_rad(const Eigen::Matrix3d& R_WG, const Eigen::Vector3d& up_rig);
double rotation_distance_rad(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B);

}  // namespace netpen::mapping::internal
