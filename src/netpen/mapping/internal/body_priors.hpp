#pragma once
// Static bodies and pose priors in the map graph (MapBuilderParams::bodies).
//
// Contract (align_graph_to_priors): after an unanchored initialisation (graph_init.hpp), every
// placed tag of a body with a prior proposes one rigid motion A of the whole graph, A = X_WT(prior)
// X_WT(initial)^-1 with X_WT(prior) = X_WB(prior) X_BT; the proposal that brings the most prior tags
// within P.prior_align_gate_m of their prior positions wins (ties: the smallest summed distance),
// and every placed keyframe and tag is moved by it. The planar flip of no single view decides the
// result: the initialisation already placed each tag by agreement over its views. Returns the
// support (0: no prior tag is placed, nothing moved) and the prior tags that disagree with the
// chosen alignment (beyond the gate: their prior contradicts the views' geometry). Sets
// g.gauge_from_priors when support > 0.
// place_bodies: sizes g.body_x / g.body_known; a body with a prior starts at it, one without at
// X_WT X_BT^-1 of its most-observed placed tag; a body with no placed tag stays unplaced.
#include "netpen/mapping/internal/map_graph.hpp"
#include "netpen/mapping/map_builder.hpp"

namespace netpen::mapping::internal {

struct PriorAlignment {
  int support = 0;
  std::vector<int> disagreeing;
};
PriorAlignment align_graph_to_priors(MapGraph& g, const MapBuilderParams& P);

void place_bodies(MapGraph& g, const MapBuilderParams& P);

}  // namespace netpen::mapping::internal
