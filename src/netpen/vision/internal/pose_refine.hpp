#pragma once
// Levenberg-Marquardt refinement of one camera-from-object pose X_CO against ideal-pinhole pixels:
// minimises sum_i |pi(K (R p_i + t)) - u_i|^2 over the pose, from a starting guess (IPPE's).
//
// Contract: the same least-squares optimum that OpenCV's cv::solvePnPRefineLM converges to (tests
// compare the two), in fixed-size Eigen with an analytic Jacobian and no allocation: a few
// microseconds instead of OpenCV's ~50 (bench/bench_tag_pose). The rotation is updated on the
// left, R <- exp(dtheta) R, the translation additively. Points that reach z <= 0 reject a step.
// Returns false (and leaves *X_CO unchanged) on non-finite input or when no step lowered the cost;
// the starting pose is then already the best this method can say.
#include <array>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"

namespace netpen::vision::internal {

struct PinholeK {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

struct PoseRefineOptions {
  int max_iterations = 50;        // accepted steps; a flat valley (a small, far tag) may need 30
  double step_tolerance = 1e-12;  // stop when |step| (rad and m) falls below this
  double cost_tolerance = 1e-15;  // ... or the step's predicted decrease, relative to the cost, does
};

// Sum of squared pixel residuals of X_CO (infinity if a point is at or behind the camera).
double reprojection_cost(const std::array<Eigen::Vector3d, 4>& p_O, const std::array<Eigen::Vector2d, 4>& u_px,
                         const PinholeK& K, const Pose3& X_CO);

bool refine_pose_lm(const std::array<Eigen::Vector3d, 4>& p_O, const std::array<Eigen::Vector2d, 4>& u_px,
                    const PinholeK& K, Pose3* X_CO, const PoseRefineOptions& options = {});

}  // namespace netpen::vision::internal
