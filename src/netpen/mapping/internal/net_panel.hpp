#pragma once
// Which panel of a net polygon a horizontal position belongs to (for the net prior).
//
// Contract: the panel of `polygon` nearest to p (point-to-segment distance; the polygon is closed,
// zero-length edges skipped), as the unit horizontal normal n (either orientation) and offset d with
// n.x = d on the panel's plane, and that distance. False if the polygon has fewer than two vertices
// (or no edge of non-zero length); then the outputs are unspecified.
#include <Eigen/Core>

#include "netpen/core/geometry.hpp"

namespace netpen::mapping::internal {

bool nearest_net_panel(const Polygon2& polygon, const Eigen::Vector2d& p, Eigen::Vector2d* n, double* d,
                       double* distance_m);

}  // namespace netpen::mapping::internal
