#pragma once
// Initial values for the map problem, and the consistency gate in front of it.
//
// Contract (initialise_graph): from the gauge (the reference tag at its surveyed pose, else the first
// keyframe levelled by gravity at its depth, g.anchor_epoch), a best-observation-first walk of the
// keyframe / tag co-visibility graph places tags (the IPPE solution that best explains the placed
// views) and keyframes (solve_rig_pose over their placed tags, vetoed by the depth sensor; with
// odometry a keyframe seeing a single placed tag waits for the chain). With odometry, what
// co-visibility does not reach is reached by dead reckoning from the nearest placed keyframe (loop
// closures re-placed from vision), solving the placed graph (map_problem.hpp) every
// init_solve_every placements. Then three passes re-place tags and keyframes by consensus. Sets
// Epoch/TagVar known and their blocks; counts keyframes_initialized(_by_odometry), loop_closures and
// incremental_solves in report.
// gate_initial_observations: keep = false for each keyframe observation that is unplaced or does not
// reproject within P.init_reject_px (counted as observations_rejected_init); counts tags_unreached.
#include "netpen/mapping/internal/map_graph.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/recording.hpp"

namespace netpen::mapping::internal {

void initialise_graph(MapGraph& g, const SurveyRecording& rec, const MapBuilderParams& P, MapBuildReport* report);

void gate_initial_observations(MapGraph& g, const MapBuilderParams& P, MapBuildReport* report);

}  // namespace netpen::mapping::internal
