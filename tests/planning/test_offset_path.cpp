#include <gtest/gtest.h>

#include <cmath>

#include "netpen/io/world_io.hpp"
#include "netpen/planning/net_boundary.hpp"
#include "netpen/planning/offset_path.hpp"
#include "test_shapes.hpp"

namespace netpen::planning {
namespace {

using test::l_shape;
using test::star;
using test::tank_rectangle;

// Brute-force distance from p to the net's edges, written independently of the library's helper.
double brute_distance(const Polygon2& poly, const Eigen::Vector2d& p) {
  double best = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, std::hypot(a.x() + t * (b.x() - a.x()) - p.x(), a.y() + t * (b.y() - a.y()) - p.y()));
  }
  return best;
}

// Every point of every primitive, every 5 mm: max |distance - standoff| over lines and arcs.
struct StandoffError {
  double lines = 0.0, arcs = 0.0;
  int n_lines = 0, n_arcs = 0;
};
StandoffError standoff_error(const NetBoundary& net, const OffsetPath& path) {
  StandoffError e;
  for (const auto& prim : path.primitives) {
    const bool line = prim.kind == PathPrimitive::Kind::kLine;
    (line ? e.n_lines : e.n_arcs)++;
    const double L = prim.length_m();
    const int n = std::max(2, static_cast<int>(L / 0.005));
    for (int i = 0; i <= n; ++i) {
      const double err = std::abs(brute_distance(net.polygon(), prim.point_at(L * i / n)) - path.standoff_m);
      (line ? e.lines : e.arcs) = std::max(line ? e.lines : e.arcs, err);
    }
  }
  return e;
}

TEST(OffsetPath, TankRectangleIsTheShrunkRectangle) {
  const auto net = NetBoundary::from_polygon(tank_rectangle(), 0.0, 0.61);
  const auto path = offset_inward(net, 0.5);
  ASSERT_EQ(path.primitives.size(), 4u);
  // Independent derivation: shrinking an axis-aligned rectangle moves each side in by d.
  for (const auto& p : path.primitives) {
    ASSERT_EQ(p.kind, PathPrimitive::Kind::kLine);
    for (const auto& v : {p.start_m, p.end_m}) {
      EXPECT_TRUE(std::abs(v.x() - 0.5) < 1e-5 || std::abs(v.x() - 2.09) < 1e-5) << v.transpose();
      EXPECT_TRUE(std::abs(v.y() - 0.5) < 1e-5 || std::abs(v.y() - 1.20) < 1e-5) << v.transpose();
    }
  }
  EXPECT_NEAR(path.length_m(), 2 * (1.59 + 0.70), 1e-5);
  const auto e = standoff_error(net, path);
  EXPECT_LT(e.lines, 1e-3);
  EXPECT_LT(e.lines, 1e-5);  // in fact micrometres (Clipper's integer grid)
}

TEST(OffsetPath, SeaCageCircleKeepsStandoffOnEveryStraight) {
  const auto net = NetBoundary::from_circle({0, 0}, 25.0, 0.05, 0.0, 10.0);
  const auto path = offset_inward(net, 1.0);
  EXPECT_EQ(path.primitives.size(), net.size());  // a convex polygon keeps all its edges
  const auto e = standoff_error(net, path);
  EXPECT_EQ(e.n_arcs, 0);
  EXPECT_LT(e.lines, 1e-3);
  // The offset of a regular n-gon with circumradius R is a regular n-gon with apothem R cos(pi/n) - d.
  const double n = static_cast<double>(net.size());
  const double apothem = 25.0 * std::cos(kPi / n) - 1.0;
  EXPECT_NEAR(path.length_m(), 2 * n * apothem * std::tan(kPi / n), 1e-4);
}

TEST(OffsetPath, LShapeRoundJoinIsExactEverywhere) {
  const auto net = NetBoundary::from_polygon(l_shape(), 0.0, 5.0);
  const auto path = offset_inward(net, 1.0);
  const auto e = standoff_error(net, path);
  EXPECT_EQ(e.n_arcs, 1);
  EXPECT_EQ(e.n_lines, 6);
  EXPECT_LT(e.lines, 1e-3);
  EXPECT_LT(e.arcs, 1e-3);
  for (const auto& p : path.primitives) {
    if (p.kind == PathPrimitive::Kind::kArc) {
      EXPECT_NEAR(p.centre_m.x(), 5.0, 1e-9);
      EXPECT_NEAR(p.centre_m.y(), 5.0, 1e-9);
      EXPECT_NEAR(p.sweep_rad, -kPi / 2, 1e-4);  // turning right around the concave corner
    }
  }
  // Length: the shrunk L's straight runs plus a quarter circle of radius d.
  const double straights = 8 + 3 + 4 + 4 + 3 + 8;  // derived by hand from the offset lines
  EXPECT_NEAR(path.length_m(), straights + kPi / 2, 1e-4);
}

TEST(OffsetPath, StarRoundJoinIsExactOnStraights) {
  const auto net = NetBoundary::from_polygon(star(), 0.0, 5.0);
  const auto path = offset_inward(net, 0.8);
  const auto e = standoff_error(net, path);
  EXPECT_EQ(e.n_arcs, 5);
  EXPECT_EQ(e.n_lines, 10);
  EXPECT_LT(e.lines, 1e-3);
  EXPECT_LT(e.arcs, 1e-3);
}

TEST(OffsetPath, MiterJoinIsSafeButFartherNearConcaveCorners) {
  OffsetOptions o;
  o.reflex_join = ReflexJoin::kMiter;
  const auto net = NetBoundary::from_polygon(l_shape(), 0.0, 5.0);
  const auto path = offset_inward(net, 1.0, o);
  double min_d = 1e9, max_d = 0;
  for (const auto& p : path.primitives) {
    EXPECT_EQ(p.kind, PathPrimitive::Kind::kLine);
    for (int i = 0; i <= 100; ++i) {
      const double d = brute_distance(net.polygon(), p.point_at(p.length_m() * i / 100));
      min_d = std::min(min_d, d);
      max_d = std::max(max_d, d);
    }
  }
  EXPECT_GT(min_d, 1.0 - 1e-5);
  EXPECT_NEAR(max_d, std::sqrt(2.0), 1e-4);  // the miter point (4, 4)... is sqrt(2) d from (5, 5)
}

TEST(OffsetPath, OrientationIsNormalisedAndEdgesMapBack) {
  Polygon2 cw = l_shape();
  std::reverse(cw.begin(), cw.end());
  const auto net = NetBoundary::from_polygon(cw, 0.0, 5.0);
  EXPECT_GT(net.area_m2(), 0.0);
  EXPECT_NEAR(net.area_m2(), 75.0, 1e-9);
  // Every stored edge joins the same two points as the user's edge it maps to.
  for (std::size_t i = 0; i < net.size(); ++i) {
    const int s = net.source_edge(i);
    const Eigen::Vector2d a = cw[static_cast<std::size_t>(s)], b = cw[(static_cast<std::size_t>(s) + 1) % cw.size()];
    const bool same = ((net.vertex(i) - a).norm() < 1e-12 && (net.vertex(i + 1) - b).norm() < 1e-12) ||
                      ((net.vertex(i) - b).norm() < 1e-12 && (net.vertex(i + 1) - a).norm() < 1e-12);
    EXPECT_TRUE(same) << i;
  }
  const auto path = offset_inward(net, 1.0);
  EXPECT_GT(signed_area(path.clipper_vertices_m), 0.0);
  // Lines face their net edge: the net normal from a line's midpoint hits that edge at distance d.
  for (const auto& p : path.primitives) {
    if (p.kind != PathPrimitive::Kind::kLine) continue;
    ASSERT_GE(p.net_edge, 0);
    const Eigen::Vector2d mid = p.point_at(0.5 * p.length_m());
    const Eigen::Vector2d hit = mid + p.net_normal_at(0) * 1.0;
    const Eigen::Vector2d a = net.vertex(static_cast<std::size_t>(p.net_edge));
    const Eigen::Vector2d b = net.vertex(static_cast<std::size_t>(p.net_edge) + 1);
    const double t = (hit - a).dot(b - a) / (b - a).squaredNorm();
    EXPECT_LT((a + t * (b - a) - hit).norm(), 1e-5);
  }
}

TEST(OffsetPath, StandoffLargerThanInradiusIsAClearError) {
  const auto net = NetBoundary::from_polygon(tank_rectangle(), 0.0, 0.61);
  EXPECT_NEAR(net.inradius_m(), 0.85, 1e-3);  // half the width
  try {
    offset_inward(net, 0.9);
    FAIL() << "expected a collapse error";
  } catch (const PlanningError& e) {
    EXPECT_NE(std::string(e.what()).find("inradius"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.850"), std::string::npos) << e.what();
  }
  EXPECT_THROW(offset_inward(net, 0.0), PlanningError);
  EXPECT_THROW(offset_inward(net, std::nan("")), PlanningError);
}

TEST(OffsetPath, SplitOffsetIsAClearError) {
  // Two 4 x 4 rooms joined by a 1 m wide corridor: a 0.6 m stand-off cannot pass the waist.
  const Polygon2 dumbbell = {{0, 0}, {4, 0}, {4, 1.5}, {6, 1.5}, {6, 0}, {10, 0},
                             {10, 4}, {6, 4}, {6, 2.5}, {4, 2.5}, {4, 4}, {0, 4}};
  const auto net = NetBoundary::from_polygon(dumbbell, 0.0, 5.0);
  EXPECT_EQ(offset_loop_count(net, 0.6), 2);
  try {
    offset_inward(net, 0.6);
    FAIL() << "expected a split error";
  } catch (const PlanningError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("splits into 2"), std::string::npos) << m;
    EXPECT_NE(m.find("0.500"), std::string::npos) << m;  // the waist is 1 m wide
  }
  EXPECT_NO_THROW(offset_inward(net, 0.4));
}

TEST(NetBoundary, SelfIntersectingPolygonIsAClearError) {
  const Polygon2 bowtie = {{0, 0}, {2, 2}, {2, 0}, {0, 2}};
  try {
    NetBoundary::from_polygon(bowtie, 0.0, 1.0);
    FAIL();
  } catch (const PlanningError& e) {
    EXPECT_NE(std::string(e.what()).find("self-intersecting"), std::string::npos) << e.what();
  }
  EXPECT_THROW(NetBoundary::from_polygon({{0, 0}, {1, 0}, {0, 0}, {0, 1}}, 0, 1), PlanningError);  // repeated
  EXPECT_THROW(NetBoundary::from_polygon({{0, 0}, {1, 0}, {2, 0}}, 0, 1), PlanningError);          // zero area
  EXPECT_THROW(NetBoundary::from_polygon({{0, 0}, {1, 0}}, 0, 1), PlanningError);
  EXPECT_THROW(NetBoundary::from_polygon(tank_rectangle(), 1.0, 0.5), PlanningError);  // depths
  EXPECT_THROW(NetBoundary::from_polygon({{0, 0}, {1, std::nan("")}, {0, 1}}, 0, 1), PlanningError);
}

TEST(NetBoundary, CircleVerticesOnCircleWithBoundedChordError) {
  const auto net = NetBoundary::from_circle({3, -4}, 25.0, 0.05, 0.0, 10.0);
  const double n = static_cast<double>(net.size());
  EXPECT_LE(25.0 * (1 - std::cos(kPi / n)), 0.05);
  EXPECT_GT(25.0 * (1 - std::cos(kPi / (n - 1))), 0.05);  // fewest vertices
  for (const auto& v : net.polygon()) EXPECT_NEAR((v - Eigen::Vector2d(3, -4)).norm(), 25.0, 1e-9);
  EXPECT_NEAR(net.inradius_m(), 25.0 * std::cos(kPi / n), 1e-3);
}

TEST(NetBoundary, FromTagPositions) {
  // Tags on the tank net's four sides (several per side, at two depths): the polygon is the tank.
  std::vector<Eigen::Vector3d> tags;
  for (double x : {0.4, 1.2, 2.0}) {
    tags.emplace_back(x, 0.0, 0.2);
    tags.emplace_back(x, 1.7, 0.4);
  }
  for (double y : {0.5, 1.1}) {
    tags.emplace_back(0.0, y, 0.3);
    tags.emplace_back(2.59, y, 0.3);
  }
  // Corner posts.
  for (const auto& c : tank_rectangle()) tags.emplace_back(c.x(), c.y(), 0.3);
  for (auto ordering : {TagOrdering::kAngleAroundCentroid, TagOrdering::kConvexHull}) {
    const auto net = NetBoundary::from_tag_positions(tags, 0.0, 0.61, ordering);
    EXPECT_EQ(net.size(), 4u);
    EXPECT_NEAR(net.area_m2(), 2.59 * 1.70, 1e-9);
  }
  // The angle ordering keeps a concave corner; the hull does not.
  // (An L with short arms, so that it is star-shaped about the tags' mean (6, 6).)
  std::vector<Eigen::Vector3d> l;
  for (const auto& v : Polygon2{{0, 0}, {10, 0}, {10, 8}, {8, 8}, {8, 10}, {0, 10}}) l.emplace_back(v.x(), v.y(), 1.0);
  EXPECT_NEAR(NetBoundary::from_tag_positions(l, 0, 5).area_m2(), 96.0, 1e-9);
  EXPECT_NEAR(NetBoundary::from_tag_positions(l, 0, 5, TagOrdering::kConvexHull).area_m2(), 98.0, 1e-9);
  EXPECT_THROW(NetBoundary::from_tag_positions({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, 0, 1), PlanningError);
}

TEST(NetBoundary, SignedDistance) {
  const auto net = NetBoundary::from_polygon(l_shape(), 0.0, 5.0);
  EXPECT_NEAR(net.signed_distance_m({2, 2}), 2.0, 1e-12);
  EXPECT_NEAR(net.signed_distance_m({7, 7}), -2.0, 1e-12);  // in the cut-out, nearest the edge y = 5
  EXPECT_NEAR(net.signed_distance_m({6, 7}), -1.0, 1e-12);  // nearest the edge x = 5
  EXPECT_TRUE(net.is_reflex(3));
  EXPECT_FALSE(net.is_reflex(0));
}

}  // namespace
}  // namespace netpen::planning
