#include <cmath>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/sim/world.hpp"

namespace netpen::sim {
namespace {

// The paper's tank (2.59 x 1.70 x 0.61 m) with a rectangular net inside it.
const char* kTank = R"(
tank: {length_m: 2.59, width_m: 1.70, depth_m: 0.61}
net:
  polygon_m: [[0.3, 0.3], [2.3, 0.3], [2.3, 1.4], [0.3, 1.4]]
  top_depth_m: 0.0
  bottom_depth_m: 0.55
tags:
  - {id: 100, size_m: 0.1, position_m: [1.0, 1.69, 0.3], rpy_deg: [0, 0, 0], mount: wall}
tag_grids:
  - {on: net, first_id: 0, size_m: 0.08, spacing_m: 0.5, depths_m: [0.2, 0.4], facing: inward}
)";

WorldSpec tank_world() { return parse_world_spec(io::YamlNode::parse_string(kTank, "world.yaml")); }

std::string error_of(const std::string& text) {
  try {
    parse_world_spec(io::YamlNode::parse_string(text, "world.yaml"));
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(World, ParsesTankNetAndTags) {
  const WorldSpec w = tank_world();
  ASSERT_TRUE(w.tank.has_value());
  EXPECT_DOUBLE_EQ(w.seabed_depth_m, 0.61);  // defaults to the tank floor
  EXPECT_EQ(w.net.polygon_W_m.size(), 4u);
  // Per edge floor((L - size) / spacing) + 1 tags: 2.0 m -> 4, 1.1 m -> 3; times 2 depths, plus the listed one.
  EXPECT_EQ(w.tags.size(), 1u + 2u * (4u + 3u + 4u + 3u));
  EXPECT_EQ(w.tags[0].id, 100);
  EXPECT_EQ(w.tags[0].mount, TagMount::kWall);
  EXPECT_EQ(w.tags[1].id, 0);
  EXPECT_EQ(w.tags[1].mount, TagMount::kNet);
}

TEST(World, GridTagsLieOnTheNetAndFaceInward) {
  const WorldSpec w = tank_world();
  const Eigen::Vector2d centre(1.3, 0.85);
  for (const auto& t : w.tags) {
    if (t.mount != TagMount::kNet) continue;
    const Eigen::Vector3d p = t.X_WT.translation();
    EXPECT_NEAR(distance_to_net_m(w, p), 0.0, 1e-12);
    const Eigen::Matrix3d R = t.X_WT.linear();
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    EXPECT_TRUE((R.transpose() * R).isIdentity(1e-12));
    // Face (+z) toward the polygon interior, printed "up" (+y) toward the surface (-z NED).
    EXPECT_GT(R.col(2).head<2>().dot(centre - p.head<2>()), 0.0);
    EXPECT_NEAR(R.col(1).z(), -1.0, 1e-12);
    // Tag corner 0 (top-left) is shallower than corner 3 (bottom-left).
    EXPECT_LT((t.X_WT * tag_corner_in_tag(0, t.size_m)).z(), (t.X_WT * tag_corner_in_tag(3, t.size_m)).z());
  }
}

// Every net tag's printed square (black square plus tag36h11's white border, 10/8 of the black
// edge) must stay inside the net: at a polygon corner an end tag placed too close would cross the
// neighbouring panel and hide a strip of that panel's end tag (tank-loop had 16 such tags).
// Checked against the half-planes of the convex net's edges, independently of the generator.
void expect_printed_tags_inside_convex_net(const WorldSpec& w) {
  const auto& poly = w.net.polygon_W_m;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& v : poly) centroid += v;
  centroid /= static_cast<double>(poly.size());
  int checked = 0;
  for (const auto& t : w.tags) {
    if (t.mount != TagMount::kNet) continue;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d c = (t.X_WT * (1.25 * tag_corner_in_tag(k, t.size_m))).head<2>();
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
        Eigen::Vector2d n((b - a).y(), -(b - a).x());
        if (n.dot(centroid - a) < 0) n = -n;
        EXPECT_GT(n.normalized().dot(c - a), -1e-9) << "tag " << t.id << " printed corner " << k << " is outside net edge " << i;
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(World, PrintedTagsStayInsideTheNetAtCorners) {
  // tank-loop's layout: end tags used to sit 45-50 mm from the corners with 50 mm half-width.
  expect_printed_tags_inside_convex_net(parse_world_spec(io::YamlNode::parse_string(R"(
tank: {length_m: 2.59, width_m: 1.70, depth_m: 0.61}
net: {polygon_m: [[0.05, 0.05], [2.54, 0.05], [2.54, 1.65], [0.05, 1.65]], top_depth_m: 0, bottom_depth_m: 0.61}
tag_grids:
  - {on: net, first_id: 0, size_m: 0.08, spacing_m: 0.3, depths_m: [0.17, 0.43], facing: inward, offset_m: 0.005}
)", "tank-loop.yaml")));
  // A tag as long as the edge leaves no room: the edge gets none rather than one crossing the corner.
  const WorldSpec tight = parse_world_spec(io::YamlNode::parse_string(R"(
net: {polygon_m: [[0, 0], [0.09, 0], [0.09, 2], [0, 2]], top_depth_m: 0, bottom_depth_m: 1}
seabed_depth_m: 5
tag_grids:
  - {on: net, first_id: 0, size_m: 0.08, spacing_m: 0.3, depths_m: [0.5], facing: inward, offset_m: 0.005}
)", "tight.yaml"));
  for (const auto& t : tight.tags) EXPECT_GT(std::abs(t.X_WT.translation().x() - 0.045), 0.03) << t.id;  // none on the 0.09 m edges
  expect_printed_tags_inside_convex_net(tight);
}

TEST(World, DistanceToNet) {
  const WorldSpec w = tank_world();
  EXPECT_NEAR(distance_to_net_m(w, {1.0, 0.8, 0.3}), 0.5, 1e-12);    // 0.5 from the y = 0.3 edge
  EXPECT_NEAR(distance_to_net_m(w, {2.5, 0.8, 0.3}), 0.2, 1e-12);    // outside, 0.2 from x = 2.3
  EXPECT_NEAR(distance_to_net_m(w, {2.3, 0.8, 0.58}), 0.03, 1e-12);  // below the net bottom
  EXPECT_TRUE(inside_net_polygon(w, {1.0, 1.0}));
  EXPECT_FALSE(inside_net_polygon(w, {0.1, 1.0}));
}

TEST(World, ContactsAreReported) {
  const WorldSpec w = tank_world();
  // Free in the middle of the net pen.
  EXPECT_TRUE(detect_contacts(w, make_pose(Eigen::Matrix3d::Identity(), {1.3, 0.85, 0.3})).empty());
  // Bow 0.1 m through the net edge at x = 2.3 (box half-length 0.2285).
  auto c = detect_contacts(w, make_pose(Eigen::Matrix3d::Identity(), {2.3 - 0.2285 + 0.1, 0.85, 0.3}));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].surface, ContactSurface::kNet);
  EXPECT_NEAR(c[0].penetration_m, 0.1, 1e-9);
  // Within a clearance but not through: reported with zero penetration.
  c = detect_contacts(w, make_pose(Eigen::Matrix3d::Identity(), {2.3 - 0.2285 - 0.02, 0.85, 0.3}), VehicleBox{}, 0.05);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].penetration_m, 0.0);
  // Through the floor and the east wall (outside the net, so the net is crossed too), yawed 90 deg.
  c = detect_contacts(w, make_pose(rotation_from_rpy(0, 0, kPi / 2), {1.3, 1.60, 0.55}));
  bool wall = false, floor = false;
  for (const auto& k : c) {
    if (k.surface == ContactSurface::kTankWall) {
      wall = true;
      EXPECT_NEAR(k.penetration_m, 1.60 + 0.2285 - 1.70, 1e-9);
    }
    if (k.surface == ContactSurface::kTankFloor) {
      floor = true;
      EXPECT_NEAR(k.penetration_m, 0.55 + 0.127 - 0.61, 1e-9);
    }
  }
  EXPECT_TRUE(wall);
  EXPECT_TRUE(floor);
  // Breaking the surface.
  c = detect_contacts(w, make_pose(Eigen::Matrix3d::Identity(), {1.3, 0.85, 0.05}));
  ASSERT_FALSE(c.empty());
  EXPECT_EQ(c[0].surface, ContactSurface::kWaterSurface);
}

TEST(World, SeaCageFromACircleWithSparseTags) {
  const WorldSpec w = parse_world_spec(io::YamlNode::parse_string(R"(
net: {circle: {centre_m: [0, 0], radius_m: 25, max_chord_error_m: 0.05}, top_depth_m: 0, bottom_depth_m: 15}
seabed_depth_m: 40
tag_grids:
  - {on: net, first_id: 0, size_m: 0.2, spacing_m: 4.0, depths_m: [2, 5]}
)", "sea.yaml"));
  EXPECT_FALSE(w.tank.has_value());
  EXPECT_GT(w.tags.size(), 10u);
  EXPECT_NEAR(distance_to_net_m(w, {24.0, 0.0, 3.0}), 1.0, 0.06);
  expect_printed_tags_inside_convex_net(w);
}

TEST(World, RejectsBadInput) {
  EXPECT_NE(error_of(std::string(kTank) + "colour: blue\n").find("colour: unknown key"), std::string::npos);
  EXPECT_NE(error_of("tank: {length_m: 2, width_m: 1, depth_m: 1}\n").find("net: missing required key"), std::string::npos);
  EXPECT_NE(error_of(std::string(kTank) + "seabed_depth_m: .nan\n").find("must be finite"), std::string::npos);
  const std::string dup = std::string(kTank) + "  - {on: tank_walls, first_id: 3, size_m: 0.1, spacing_m: 0.5, depths_m: [0.3]}\n";
  EXPECT_NE(error_of(dup).find("used twice"), std::string::npos);
  const std::string outside = "tank: {length_m: 2, width_m: 1, depth_m: 1}\n"
                              "net: {polygon_m: [[0, 0], [3, 0], [3, 1]], top_depth_m: 0, bottom_depth_m: 0.5}\n";
  EXPECT_NE(error_of(outside).find("outside the tank"), std::string::npos);
  const std::string badmount = "net: {polygon_m: [[0, 0], [3, 0], [3, 1]], top_depth_m: 0, bottom_depth_m: 0.5}\n"
                               "tags: [{id: 1, size_m: 0.1, position_m: [0, 0, 0], rpy_deg: [0, 0, 0], mount: roof}]\n";
  EXPECT_NE(error_of(badmount).find("tags[0].mount: must be one of"), std::string::npos) << error_of(badmount);
}

}  // namespace
}  // namespace netpen::sim
