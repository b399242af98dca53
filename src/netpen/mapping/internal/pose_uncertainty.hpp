#pragma once
// What a localizer pose's covariance leaves out when it is (J^T J)^-1 of the corner residuals alone:
// the map's own uncertainty, and noise larger than the assumed corner sigma.
//
// Contract (first order, at the solution X_WG, tangent [dtheta (right), dp], as RigSolveResult):
//  - map_covariance: the rig pose moves with each tag's pose error. With J_j the rig Jacobian of tag
//    j's 8 whitened residuals, K_j their Jacobian with respect to the tag's pose (rotation error
//    right-multiplied, in the tag frame; position in the map frame, as MapTag's sigmas are) and
//    C = (sum_j J_j^T J_j)^-1, the solution moves by -C J_j^T K_j dt_j, so the map part is
//    sum_j A_j Sigma_j A_j^T with A_j = C J_j^T K_j. Tags are taken as independent (a map's tags on one
//    rigid body are correlated; that correlation is not in the map file).
//  - chi2: the sum of squared whitened residuals of the used tags (8 per tag, 6 unknowns).
// Jacobians by central differences (the residual is smooth; 6 + 6 evaluations per tag). No I/O.
#include <vector>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/mapping/internal/rig_residual.hpp"

namespace netpen::mapping::internal {

struct TagPrior {
  Pose3 X_WT = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Zero();  // [rotation (right, tag frame), position (map frame)]
};

// false if a corner is behind the camera at X_WG or C is singular (then `out` is unchanged).
bool map_covariance(const std::vector<RigCornersResidual>& res, const std::vector<bool>& used,
                    const std::vector<TagPrior>& tags, const Pose3& X_WG, Matrix6d* out);

// Sum of squared whitened residuals over the used tags; +inf if a corner is behind the camera.
double chi2(const std::vector<RigCornersResidual>& res, const std::vector<bool>& used, const Pose3& X_WG);

}  // namespace netpen::mapping::internal
