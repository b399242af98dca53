#pragma once
// Stage 1 of the renderer, net damage (sim/net_damage.hpp) on a net panel: holes, torn twines and
// fouling in the panel's plane coordinates, and the per-pixel coverage of a damaged mesh.
//
// Contract:
//  * panel_damage: each damage item on the panel holding its centre, and on the two neighbouring
//    panels when its extent reaches them, in that panel's (s, t) (s along the edge, t down from the
//    net's top), with a bounding box in (s, t) padded by one mesh.
//  * damaged_net_pixel: the coverage and premultiplied albedo of one pixel footprint (the axis-aligned
//    box [s0, s1] x [t0, t1], as in scene_kernels.hpp) of the mesh with its damage:
//      - fouling: inside the patch (a disc of diameter size_m, its density fading linearly to 0
//        over the outer 30 % of the radius) the twine widens to w' = max(w, p (1 - sqrt(1 - d))),
//        so that a fraction d of each mesh is covered, and darkens toward fouling_reflectance
//        (fully at d >= 0.5);
//      - a hole removes every twine segment (between two knots) whose midpoint lies in its disc,
//        and every knot whose centre does;
//      - a torn twine removes every segment crossing its tear: the midpoint within half a mesh of
//        the tear line (through the centre at angle_rad from +s toward the surface), within size_m / 2
//        along it, the segment running across the line rather than along it.
//    Removed segments are subtracted exactly (they are disjoint from the other axis's bands). The
//    result is exact for holes and tears (the box filter of the damaged mesh); fouling takes its
//    density at the footprint's centre.
// Only pixels inside a damage item's pixel box are drawn this way (Scene::render); the rest of the
// panel keeps the undamaged kernels, so a frame without damage in view costs nothing more.
#include <vector>

#include "netpen/core/net_frame.hpp"
#include "netpen/sim/sensors/internal/net_damage_types.hpp"
#include "netpen/sim/sensors/internal/scene_kernels.hpp"
#include "netpen/sim/world.hpp"

namespace netpen::sim::internal {

// One list per net panel (indexed like the polygon's edges); empty lists when there is no damage.
std::vector<std::vector<PanelDamage>> panel_damage(const WorldSpec& world);

struct DamageLook {
  float albedo = 0;          // clean twine
  float fouling_albedo = 0;  // fully fouled twine
};

// Coverage (returned) and premultiplied albedo (*prem) of the footprint [s0, s1] x [t0, t1] of a mesh
// q with the damage items `items` (n of them); ext multiplies both (the panel outline's coverage).
float damaged_net_pixel(const NetShape& q, const DamageLook& look, const PanelDamage* items, int n, float s0, float s1,
                        float t0, float t1, float ext, float* prem);

}  // namespace netpen::sim::internal
