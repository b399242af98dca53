#include <cmath>

#include <gtest/gtest.h>

#include "netpen/core/net_frame.hpp"

namespace netpen {
namespace {

// A 4 m x 2 m rectangle, counter-clockwise in (x, y) (positive shoelace area): panels of 4, 2, 4, 2 m.
Polygon2 rectangle(bool reversed) {
  Polygon2 p{{0, 0}, {4, 0}, {4, 2}, {0, 2}};
  if (reversed) p = {{0, 0}, {0, 2}, {4, 2}, {4, 0}};
  return p;
}

TEST(NetFrame, ArcLengthRunsFromVertexZeroInStoredOrder) {
  const NetFrame f(rectangle(false), 0.5, 3.0);
  EXPECT_DOUBLE_EQ(f.perimeter_m(), 12.0);
  const NetPoint p = f.at_arc(5.0, 1.0);  // 4 m along panel 0, then 1 m up panel 1
  EXPECT_EQ(p.panel, 1);
  EXPECT_DOUBLE_EQ(p.along_m, 1.0);
  EXPECT_TRUE(f.point_W_m(5.0, 1.0).isApprox(Eigen::Vector3d(4, 1, 1)));
  // Wrapping: -1 m is 11 m, on the last panel, 1 m before vertex 0.
  EXPECT_TRUE(f.point_W_m(-1.0, 2.0).isApprox(Eigen::Vector3d(0, 1, 2)));
  EXPECT_DOUBLE_EQ(f.wrap_arc_m(12.0), 0.0);
  EXPECT_DOUBLE_EQ(f.arc_difference_m(0.5, 11.5), 1.0);   // across the seam at vertex 0
  EXPECT_DOUBLE_EQ(f.arc_difference_m(11.5, 0.5), -1.0);
}

TEST(NetFrame, ProjectIsTheInverseOfPointOnTheNetAndOffsetIsPositiveInside) {
  for (const bool reversed : {false, true}) {
    const NetFrame f(rectangle(reversed), 0.0, 5.0);
    for (double s = 0.05; s < f.perimeter_m(); s += 0.37) {
      const Eigen::Vector3d p = f.point_W_m(s, 2.5);
      const NetPoint back = f.project(p);
      EXPECT_NEAR(f.arc_difference_m(back.arc_m, s), 0.0, 1e-12) << "s = " << s;
      EXPECT_NEAR(back.offset_m, 0.0, 1e-12);
      // 0.1 m into the interior along the panel's inward normal: the rectangle's centre side.
      const Eigen::Vector2d n = f.inward_normal(static_cast<std::size_t>(back.panel));
      const Eigen::Vector3d q = p + 0.1 * Eigen::Vector3d(n.x(), n.y(), 0.0);
      const NetPoint in = f.project(q);
      if (back.along_m > 0.2 && back.along_m < f.panel_length_m(back.panel) - 0.2) {
        EXPECT_NEAR(in.offset_m, 0.1, 1e-12) << "s = " << s;
        // Independent check: a point moved inward is closer to the centre (2, 1).
        EXPECT_LT((q.head<2>() - Eigen::Vector2d(2, 1)).norm(), (p.head<2>() - Eigen::Vector2d(2, 1)).norm());
      }
    }
  }
}

TEST(NetFrame, RayFromInsideHitsTheFacingPanelAtTheAnalyticPoint) {
  const NetFrame f(rectangle(false), 1.0, 3.0);
  // From (1, 1, 2) looking +x and 10 degrees down: the x = 4 panel (panel 1) at t = 3 / cos.
  const double el = 10.0 * M_PI / 180.0;
  const Eigen::Vector3d d(std::cos(el), 0.0, std::sin(el));
  const auto hit = f.intersect_ray({1, 1, 2}, d);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->at.panel, 1);
  EXPECT_NEAR(hit->t, 3.0 / std::cos(el), 1e-12);
  EXPECT_NEAR(hit->p_W_m.z(), 2.0 + 3.0 * std::tan(el), 1e-12);
  EXPECT_NEAR(hit->at.arc_m, 4.0 + 1.0, 1e-12);
  EXPECT_NEAR(hit->cos_incidence, std::cos(el), 1e-12);
  // Looking steeply down, the ray leaves the curtain's depth range before the panel: a miss.
  EXPECT_FALSE(f.intersect_ray({1, 1, 2}, Eigen::Vector3d(1, 0, 1)).has_value());
  // From outside, the nearer of the two crossings is returned.
  const auto outside = f.intersect_ray({-1, 1, 2}, Eigen::Vector3d(1, 0, 0));
  ASSERT_TRUE(outside.has_value());
  EXPECT_EQ(outside->at.panel, 3);
  EXPECT_NEAR(outside->t, 1.0, 1e-12);
}

TEST(NetFrame, RejectsDegenerateNets) {
  EXPECT_THROW(NetFrame({{0, 0}, {1, 0}}, 0, 1), std::invalid_argument);
  EXPECT_THROW(NetFrame({{0, 0}, {1, 0}, {1, 0}, {0, 1}}, 0, 1), std::invalid_argument);
  EXPECT_THROW(NetFrame({{0, 0}, {1, 0}, {2, 0}}, 0, 1), std::invalid_argument);
  EXPECT_THROW(NetFrame(rectangle(false), 2, 1), std::invalid_argument);
  EXPECT_THROW(NetFrame({{0, 0}, {1, 0}, {NAN, 1}}, 0, 1), std::invalid_argument);
}

TEST(NetDamageKind, NamesRoundTrip) {
  for (const auto k : {NetDamageKind::kHole, NetDamageKind::kTornTwine, NetDamageKind::kFouling})
    EXPECT_EQ(parse_net_damage_kind(to_string(k)), k);
  EXPECT_FALSE(parse_net_damage_kind("rip").has_value());
}

}  // namespace
}  // namespace netpen
