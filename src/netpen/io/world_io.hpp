#pragma once
// Parsers for the plain geometric descriptions in core/geometry.hpp. They live in io so that both
// the simulator (world truth) and the planner (mission knowledge) read the net from the same
// scenario keys without depending on each other.
#include "netpen/core/geometry.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::io {

// `net:` map. Either
//   polygon_m: [[x, y], ...]         (>= 3 vertices, NED metres, closing edge implied)
// or
//   circle: {centre_m: [x, y], radius_m: R, max_chord_error_m: e}
//                                    (polygonised with the fewest vertices whose chord sagitta
//                                     R (1 - cos(pi / n)) is <= e)
// plus top_depth_m and bottom_depth_m (NED z, 0 <= top < bottom).
NetSpec parse_net_spec(const YamlNode& node);

// `tank:` map: length_m, width_m, depth_m (all > 0).
TankSpec parse_tank_spec(const YamlNode& node);

// Polygonises a circle (counter-clockwise in x-north/y-east, first vertex at angle 0).
Polygon2 polygonise_circle(const Eigen::Vector2d& centre_m, double radius_m, double max_chord_error_m);

}  // namespace netpen::io
