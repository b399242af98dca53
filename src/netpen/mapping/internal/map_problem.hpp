#pragma once
// The map problem: one Ceres problem over the placed keyframes and tags, solved in place.
//
// Contract: residuals are added in this order — for each keyframe (time order) its observations
// that use_obs admits (TagCornersResidual, the configured robust loss), then per keyframe in the
// problem its gravity and depth priors (prior_residuals.hpp), the odometry links between
// consecutive keyframes of the problem (whatever their gap in time: an epoch only exists where tags
// are seen) with their segments' biases, the bias priors and the random walk between segments
// (odometry_residual.hpp) — with pose odometry instead, a RelativePoseResidual between every two
// consecutive placed keyframes, those without a usable view included —, the net-plane priors of the tags on the net (each associated with the
// panel nearest its current estimate). Gauge: the reference tag held constant, else g.anchor_epoch's x, y
// and yaw held, its tilt and z free where gravity and depth priors observe them (GaugePosePlus); the extrinsics are constant unless P.optimize_extrinsics (camera 0 always). Solver: sparse normal
// Cholesky with odometry links, else (dense or sparse) Schur with the rig poses eliminated first.
// Throws std::runtime_error when nothing is left to solve, the gauge is not in the problem or Ceres
// fails. problem_out receives the problem (for covariance / evaluation), odometry_out its odometry
// residual blocks.
#include <functional>
#include <memory>
#include <vector>

#include <ceres/problem.h>
#include <ceres/solver.h>

#include "netpen/mapping/internal/map_graph.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/recording.hpp"

namespace netpen::mapping::internal {

struct MapProblemSolve {
  ceres::Solver::Summary summary;
  int used = 0, depth_priors = 0, gravity_priors = 0, odometry_links = 0, net_priors = 0;
  int body_priors = 0, tags_in_bodies = 0;
  int distance_measurements = 0, coordinate_measurements = 0;  // residuals of surveyed measurements
};

// Whether the map frame is fixed by the data (body priors or a reference tag), so that a
// coordinate measurement, stated in it, means something; not when the first keyframe anchors it.
bool measurement_frame_defined(const MapGraph& g, const MapBuilderParams& P);

MapProblemSolve solve_map_problem(MapGraph& g, const SurveyRecording& rec, const MapBuilderParams& P,
                                  const std::function<bool(const Obs&)>& use_obs, int max_iterations,
                                  std::unique_ptr<ceres::Problem>* problem_out,
                                  std::vector<ceres::ResidualBlockId>* odometry_out);

}  // namespace netpen::mapping::internal
