#pragma once
// The simulated world: the geometry that the camera renderer, the sensors and the evaluation share.
// This is TRUTH. Onboard modules never include it; the planner gets the net from the scenario's
// mission section and the localizer gets tags from the map built by `netpen map`.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "netpen/core/geometry.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/sim/net_damage.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::sim {

// Where a tag is mounted; the renderer and evaluation use it, the onboard stack never sees it.
enum class TagMount { kNet, kWall, kFloor, kFree };

struct TagPlacement {
  int id = -1;
  double size_m = 0.0;          // black-square edge, as in core/tag_geometry.hpp
  Pose3 X_WT = Pose3::Identity();  // tag frame (core/tag_geometry.hpp) in world NED
  TagMount mount = TagMount::kFree;
};

struct NetAppearance {
  double mesh_size_m = 0.0275;  // square mesh opening (SOLAQUA site: 27.5 mm)
  double twine_diameter_m = 0.002;
  double reflectance = 0.55;    // twine albedo in [0, 1]
  double fouling_reflectance = 0.15;  // albedo of fully fouled twine (growth: dark, greenish)
};

struct WorldSpec {
  std::optional<TankSpec> tank;  // absent at sea
  NetSpec net;
  NetAppearance net_appearance;
  double seabed_depth_m = 0.0;   // 0 = no seabed modelled (at sea); the tank floor otherwise
  std::vector<TagPlacement> tags;
  std::vector<NetDamage> net_damage;  // truth: holes, torn twines, fouling (sim/net_damage.hpp)
  // The per-seed draw of more damage (mission::true_world appends it to net_damage); none if absent.
  std::optional<NetDamageDrawSpec> net_damage_draw;
};

// Parses the scenario's `world:` section. Throws io::ConfigError with file:line: key.
//   tank: {length_m, width_m, depth_m}            optional (absent at sea)
//   net: {...}                                    io::parse_net_spec (polygon_m or circle, depths)
//   net_appearance: {mesh_size_m, twine_diameter_m, reflectance, fouling_reflectance}   optional
//   net_damage: [{kind, arc_m, depth_m, size_m, angle_deg, density}]   optional (sim/net_damage.hpp)
//   net_damage_draw: {holes: {count, size_m: [lo, hi]}, torn_twines: {count, size_m}, fouling: {count,
//                     size_m, density}, depth_m: [lo, hi], arc_m: [lo, hi]}   optional, drawn per seed
//   seabed_depth_m: 0 = none; defaults to the tank depth when a tank is given
//   tags: [{id, size_m, position_m: [x,y,z], rpy_deg: [r,p,y], mount: net|wall|floor|free}]  optional
//   tag_grids: [{on: net|tank_walls, first_id, size_m, spacing_m, depths_m: [..], facing: inward|outward,
//                offset_m}]  optional: tags every spacing_m along the net polygon (or the four tank walls)
//                at each depth, their faces toward the polygon interior (or the tank), offset_m off the surface.
// rpy_deg orients the tag frame (core/tag_geometry.hpp) in W: R = rotation_from_rpy(r, p, y).
// Tag ids must be unique.
WorldSpec parse_world_spec(const io::YamlNode& node);

// The world's damage for one seed: the explicit `net_damage` list, then the `net_damage_draw`
// (if any) drawn from PerturbationRng(seed).stream(kNetDamageStream) (sim/perturbation.hpp), ids
// continuing the list's. The stream is this draw's own: it shifts no other per-seed draw.
std::vector<NetDamage> draw_net_damage(const WorldSpec& world, std::uint64_t seed);

// The rotation of a tag standing on a vertical surface whose face looks along the horizontal unit
// normal n_W: z = n, y = up (-z of NED), x = y cross z.
Eigen::Matrix3d vertical_tag_rotation(const Eigen::Vector2d& normal_W);

// Shortest distance (m) from p_W to the net curtain (the polygon extruded between its depths).
double distance_to_net_m(const WorldSpec& world, const Eigen::Vector3d& p_W);
// True if p_W is horizontally inside the net polygon (even-odd rule).
bool inside_net_polygon(const WorldSpec& world, const Eigen::Vector2d& p_W);

// The vehicle as a box about its body origin (BlueROV2: 0.457 x 0.338 x 0.254 m, NOTES.md).
struct VehicleBox {
  Eigen::Vector3d size_m = Eigen::Vector3d(0.457, 0.338, 0.254);
  Eigen::Vector3d centre_B_m = Eigen::Vector3d::Zero();
};

enum class ContactSurface { kTankWall, kTankFloor, kSeabed, kNet, kWaterSurface };
const char* to_string(ContactSurface s);

struct Contact {
  ContactSurface surface = ContactSurface::kTankWall;
  double penetration_m = 0.0;                        // how far the deepest box corner is past the surface
  Eigen::Vector3d point_W_m = Eigen::Vector3d::Zero();  // that corner
};

// Every surface the box touches or crosses at pose X_WB (empty = free). The net counts when the box
// corners straddle the curtain (some inside the polygon, some outside) within its depth range, or a
// corner is closer to it than `net_clearance_m`. Breaking the water surface (z < 0) is reported too.
std::vector<Contact> detect_contacts(const WorldSpec& world, const Pose3& X_WB, const VehicleBox& box = {},
                                     double net_clearance_m = 0.0);

}  // namespace netpen::sim
