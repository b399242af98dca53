#pragma once
// Net damage in the simulated world: TRUTH, kept for the renderer and for evaluation only.
// Positions are in the world net's frame (core/net_frame.hpp: arc length from the world polygon's
// vertex 0, depth).
#include <vector>

#include "netpen/core/net_frame.hpp"

namespace netpen::sim {

struct NetDamage {
  int id = 0;
  NetDamageKind kind = NetDamageKind::kHole;
  double arc_m = 0.0;     // centre, along the world net
  double depth_m = 0.0;   // centre depth
  double size_m = 0.0;    // hole: opening diameter; torn twine: length of the broken twine; fouling: patch diameter
  double angle_rad = 0.0; // orientation in the net plane (0 = along the net, horizontal)
  double density = 1.0;   // fouling: fraction of each mesh covered [0, 1]; 1 for holes and tears
};

}  // namespace netpen::sim
