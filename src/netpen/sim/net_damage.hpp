#pragma once
// Net damage in the simulated world: TRUTH, kept for the renderer and for evaluation only.
// Positions are in the world net's frame (core/net_frame.hpp: arc length from the world polygon's
// vertex 0, depth).
//
// A world file lists damage explicitly (`world.net_damage:`) and/or draws it per seed
// (`world.net_damage_draw:`, docs/simulator.md). The draw uses its own named random stream, so it
// never shifts any other per-seed draw, and it is appended after the explicit list.
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "netpen/core/geometry.hpp"
#include "netpen/core/net_frame.hpp"

namespace netpen::io {
class YamlNode;
}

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

// Per-seed damage: how many of each kind, their size range (m; holes and fouling log-uniform,
// torn twines uniform), fouling density range (uniform), and where (centres uniform in arc and
// depth, holes kept wholly inside the net's depth).
struct NetDamageDrawSpec {
  int holes = 0;
  double hole_size_min_m = 0.02, hole_size_max_m = 0.5;
  int torn_twines = 0;
  double torn_size_min_m = 0.0, torn_size_max_m = 0.0;  // 0 = one mesh (the world's mesh size)
  int fouling = 0;
  double fouling_size_min_m = 0.2, fouling_size_max_m = 1.0;
  double fouling_density_min = 0.3, fouling_density_max = 0.9;
  double depth_min_m = 0.0, depth_max_m = 0.0;  // centre band; 0, 0 = the whole net
  double arc_min_m = 0.0, arc_max_m = 0.0;      // 0, 0 = the whole perimeter
};

// The world file's `net_damage:` list. Each entry: {kind: hole|torn_twine|fouling, arc_m, depth_m,
// size_m, angle_deg (default 0), density (fouling only, (0, 1])}; ids count up from first_id.
// Throws io::ConfigError "file:line: key: what is wrong": an arc off the net, a depth outside the
// net (a hole must lie wholly inside its depths), a non-positive size, an unknown kind.
std::vector<NetDamage> parse_net_damage(const io::YamlNode& list, const NetSpec& net, double mesh_size_m,
                                        int first_id = 1);
NetDamageDrawSpec parse_net_damage_draw(const io::YamlNode& node, const NetSpec& net);

// The drawn damage for one seed from an engine of its own (PerturbationRng::stream("net_damage")
// in mission::true_world). Ids count up from first_id. Deterministic in (spec, net, engine state).
std::vector<NetDamage> draw_net_damage(const NetDamageDrawSpec& spec, const NetSpec& net, double mesh_size_m,
                                       std::mt19937_64& rng, int first_id);

// The name of the draw's random stream (sim/perturbation.hpp PerturbationRng::stream).
inline constexpr const char* kNetDamageStream = "net_damage";

}  // namespace netpen::sim
