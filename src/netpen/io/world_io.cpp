#include "netpen/io/world_io.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace netpen::io {

Polygon2 polygonise_circle(const Eigen::Vector2d& centre_m, double radius_m, double max_chord_error_m) {
  // Sagitta of a chord spanning 2*pi/n: R (1 - cos(pi/n)) <= e  =>  n >= pi / acos(1 - e/R).
  const double ratio = std::clamp(1.0 - max_chord_error_m / radius_m, -1.0, 1.0);
  const int n = std::max(3, static_cast<int>(std::ceil(std::numbers::pi / std::acos(ratio) - 1e-9)));
  Polygon2 poly;
  poly.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    poly.emplace_back(centre_m + radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return poly;
}

NetSpec parse_net_spec(const YamlNode& node) {
  NetSpec net;
  const bool has_poly = node.has("polygon_m");
  const bool has_circle = node.has("circle");
  if (has_poly == has_circle) node.fail("give exactly one of 'polygon_m' or 'circle'");
  if (has_poly) {
    const YamlNode poly = node.at("polygon_m");
    if (poly.size() < 3) poly.fail("a net polygon needs at least 3 vertices, found " + std::to_string(poly.size()));
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const auto v = poly[i].as_doubles(2);
      net.polygon_W_m.emplace_back(v[0], v[1]);
    }
  } else {
    const YamlNode c = node.at("circle");
    const auto centre = c.get_doubles("centre_m", 2);
    const double radius = c.get_double("radius_m", Range::positive());
    const double err = c.get_double("max_chord_error_m", Range{0.0, radius, true, true});
    c.expect_done();
    net.polygon_W_m = polygonise_circle({centre[0], centre[1]}, radius, err);
  }
  net.top_depth_m = node.get_double("top_depth_m", Range::non_negative());
  net.bottom_depth_m = node.get_double("bottom_depth_m", Range::positive());
  if (net.bottom_depth_m <= net.top_depth_m) {
    node.fail("bottom_depth_m", "must be greater than top_depth_m (" + std::to_string(net.top_depth_m) + ")");
  }
  node.expect_done();
  return net;
}

TankSpec parse_tank_spec(const YamlNode& node) {
  TankSpec t;
  t.length_m = node.get_double("length_m", Range::positive());
  t.width_m = node.get_double("width_m", Range::positive());
  t.depth_m = node.get_double("depth_m", Range::positive());
  node.expect_done();
  return t;
}

}  // namespace netpen::io
