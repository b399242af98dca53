#pragma once
// Plain geometric descriptions shared by the planner (onboard) and the simulator's world (truth).
#include <vector>

#include <Eigen/Core>

namespace netpen {

// A closed polygon in the horizontal plane of the NED world frame (x north, y east), vertices in
// order, the closing edge implied. Orientation is whatever the source gave; consumers normalise it.
using Polygon2 = std::vector<Eigen::Vector2d>;

// The net: a vertical curtain on a closed polygon between two depths (NED z, positive down).
struct NetSpec {
  Polygon2 polygon_W_m;
  double top_depth_m = 0.0;
  double bottom_depth_m = 0.0;
};

// A rectangular tank with one corner at the world origin: x in [0, length], y in [0, width],
// z in [0, depth] (the surface at z = 0, the floor at z = depth).
struct TankSpec {
  double length_m = 0.0;
  double width_m = 0.0;
  double depth_m = 0.0;
};

}  // namespace netpen
