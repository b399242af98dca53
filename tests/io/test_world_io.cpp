#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "netpen/io/world_io.hpp"

namespace netpen::io {
namespace {

TEST(WorldIo, CircleChordErrorBoundHolds) {
  const double R = 25.0;
  for (double e : {0.5, 0.05, 0.01}) {
    const Polygon2 p = polygonise_circle({3.0, -2.0}, R, e);
    const int n = static_cast<int>(p.size());
    // Sagitta of each chord, computed from the vertices: distance of the chord midpoint to the arc.
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d mid = 0.5 * (p[i] + p[(i + 1) % n]);
      EXPECT_NEAR((p[i] - Eigen::Vector2d(3.0, -2.0)).norm(), R, 1e-9);
      EXPECT_LE(R - (mid - Eigen::Vector2d(3.0, -2.0)).norm(), e + 1e-12);
    }
    // Minimal: one vertex fewer would break the bound.
    EXPECT_GT(R * (1 - std::cos(std::numbers::pi / (n - 1))), e);
  }
}

TEST(WorldIo, NetSpecValidation) {
  const auto ok = YamlNode::parse_string("polygon_m: [[0,0],[2,0],[2,1]]\ntop_depth_m: 0\nbottom_depth_m: 0.6\n", "n.yaml");
  const NetSpec n = parse_net_spec(ok);
  EXPECT_EQ(n.polygon_W_m.size(), 3u);
  EXPECT_DOUBLE_EQ(n.bottom_depth_m, 0.6);

  auto err = [](const std::string& text) {
    try {
      parse_net_spec(YamlNode::parse_string(text, "n.yaml"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(err("polygon_m: [[0,0],[2,0]]\ntop_depth_m: 0\nbottom_depth_m: 1\n"),
            "n.yaml:1: polygon_m: a net polygon needs at least 3 vertices, found 2");
  EXPECT_EQ(err("polygon_m: [[0,0],[2,0],[1,1]]\ntop_depth_m: 2\nbottom_depth_m: 1\n"),
            "n.yaml:3: bottom_depth_m: must be greater than top_depth_m (2.000000)");
  EXPECT_EQ(err("top_depth_m: 0\nbottom_depth_m: 1\n"), "n.yaml:1: (top level): give exactly one of 'polygon_m' or 'circle'");
}

}  // namespace
}  // namespace netpen::io
