#pragma once
// The simulated world: the geometry that the camera renderer, the sensors and the evaluation share.
// This is TRUTH. Onboard modules never include it; the planner gets the net from the scenario's
// mission section and the localizer gets tags from the map built by `netpen map`.
#include <optional>
#include <string>
#include <vector>

#include "netpen/core/geometry.hpp"
#include "netpen/core/pose.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::sim {

// Where a tag is mounted; the renderer and evaluation use it, the onboard stack never sees it.
enum class TagMount { kNet, kWall, kFloor, kFree };

struct TagPlacement {
  int id = -1;
  double size_m = 0.0;          // black-square edge, as in core/tag_geometry.hpp
  Pose3 T_W_tag = Pose3::Identity();  // tag frame (core/tag_geometry.hpp) in world NED
  TagMount mount = TagMount::kFree;
};

struct NetAppearance {
  double mesh_size_m = 0.0275;  // square mesh opening (SOLAQUA site: 27.5 mm)
  double twine_diameter_m = 0.002;
  double reflectance = 0.55;    // twine albedo in [0, 1]
};

struct WorldSpec {
  std::optional<TankSpec> tank;  // absent at sea
  NetSpec net;
  NetAppearance net_appearance;
  double seabed_depth_m = 0.0;   // 0 = no seabed modelled (at sea); the tank floor otherwise
  std::vector<TagPlacement> tags;
};

// Parses the scenario's `world:` section. Throws io::ConfigError with file:line: key.
WorldSpec parse_world_spec(const io::YamlNode& node);

}  // namespace netpen::sim
