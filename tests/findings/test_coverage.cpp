// Coverage against analytic footprints: a pinhole camera facing a flat panel head-on at range D
// covers D (W - 1) / f by D (H - 1) / f, resolving pixels_per_mesh D / f at the centre.
#include <gtest/gtest.h>

#include "common.hpp"
#include "netpen/findings/coverage.hpp"

namespace netpen::findings {
namespace {

using test::facing_panel0;
using test::pinhole;
using test::square_net;

TEST(Coverage, HeadOnFootprintHasTheAnalyticSize) {
  const NetFrame net = square_net();
  const auto cam = pinhole(400.0);
  CoverageParams p;
  p.cell_size_m = 0.1;
  p.resolve_threshold_m = 0.1;
  p.footprint_cols = 33;
  p.footprint_rows = 25;
  CoverageMap cov(net, p, 0.0, 8.0);
  EXPECT_EQ(cov.arc_cells(), 400);
  EXPECT_EQ(cov.depth_cells(), 80);
  const double D = 2.0;
  cov.add_frame(cam, facing_panel0(5.0, D, 4.0));
  const double width = D * 639.0 / 400.0, height = D * 479.0 / 400.0;  // 3.195 m x 2.395 m
  int seen = 0, cmin = 1 << 30, cmax = -1, rmin = 1 << 30, rmax = -1;
  for (int r = 0; r < cov.depth_cells(); ++r)
    for (int c = 0; c < cov.arc_cells(); ++c)
      if (std::isfinite(cov.finest_m(r, c))) {
        ++seen;
        cmin = std::min(cmin, c);
        cmax = std::max(cmax, c);
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
      }
  // Cell centres inside [5 - w/2, 5 + w/2] x [4 - h/2, 4 + h/2].
  EXPECT_EQ(cmax - cmin + 1, 32);  // centres 3.45 .. 6.55
  EXPECT_EQ(rmax - rmin + 1, 24);  // centres 2.85 .. 5.15
  EXPECT_EQ(seen, 32 * 24);
  EXPECT_NEAR((cmin + 0.5) * 0.1, 5.0 - width / 2 + 0.05, 0.051);
  EXPECT_NEAR(cov.cell_depth_centre_m(rmin), 4.0 - height / 2 + 0.05, 0.051);
  // Centre cell: 4 px x 2 m / 400 px = 2 cm, a hair more for its quad's corner rays just off axis.
  const double centre = cov.finest_m(40, 50);
  EXPECT_GT(centre, 0.02);
  EXPECT_LT(centre, 0.02 * 1.01);
  // The corner of the footprint: the ray is off axis by alpha, range D / cos(alpha), incidence alpha.
  const double tan2 = (319.5 * 319.5 + 239.5 * 239.5) / (400.0 * 400.0);
  const double corner = 4.0 * D * (1.0 + tan2) / 400.0;  // k D / (f cos^2 alpha)
  EXPECT_NEAR(cov.finest_m(rmin, cmin), corner, 0.1 * corner);
  // All seen at a 10 cm threshold; none at 1.9 cm.
  EXPECT_EQ(cov.band_cells_seen(), seen);
  EXPECT_NEAR(cov.band_seen_fraction(), seen / 32000.0, 1e-12);
}

TEST(Coverage, ResolutionThresholdAndRangeDecideWhatIsSeen) {
  const NetFrame net = square_net();
  const auto cam = pinhole(400.0);
  CoverageParams p;
  p.cell_size_m = 0.1;
  p.resolve_threshold_m = 0.019;  // finer than the centre's 2 cm at 2 m
  CoverageMap cov(net, p, 0.0, 8.0);
  cov.add_frame(cam, facing_panel0(5.0, 2.0, 4.0));
  EXPECT_EQ(cov.band_cells_seen(), 0);
  cov.add_frame(cam, facing_panel0(5.0, 1.0, 4.0));  // closer: 1 cm at the centre
  EXPECT_GT(cov.band_cells_seen(), 0);
  p.max_range_m = 1.5;
  CoverageMap far(net, p, 0.0, 8.0);
  far.add_frame(cam, facing_panel0(5.0, 2.0, 4.0));
  for (int r = 0; r < far.depth_cells(); ++r)
    for (int c = 0; c < far.arc_cells(); ++c) ASSERT_FALSE(std::isfinite(far.finest_m(r, c)));
}

TEST(Coverage, GapsAreTheUnseenRegionsOfTheBandAcrossTheSeam) {
  const NetFrame net = square_net();  // perimeter 40 m
  const auto cam = pinhole(400.0);
  CoverageParams p;
  p.cell_size_m = 0.5;
  p.resolve_threshold_m = 0.2;
  CoverageMap cov(net, p, 3.0, 5.0);  // band: rows whose centres lie in [3, 5] m: 3.25, 3.75, 4.25, 4.75
  EXPECT_EQ(cov.band_cells(), 80 * 4);
  // A lap 2 m off the net, one frame every 0.5 m, that skips the frames at arcs 38 .. 2 (across the
  // seam at vertex 0).
  for (int panel = 0; panel < 4; ++panel) {
    for (double along = 0.5; along <= 9.5; along += 0.5) {
      const double arc = panel * 10.0 + along;
      if (arc >= 38.0 || arc <= 3.0) continue;
      // Face the panel: rotate the panel-0 view by the panel's direction.
      const Eigen::Vector3d p_W = net.point_W_m(arc, 4.0);
      const Eigen::Vector2d n = net.inward_normal(static_cast<std::size_t>(panel));
      Pose3 X = facing_panel0(0.0, 0.0, 0.0, panel * M_PI / 2.0);
      X.translation() = p_W + Eigen::Vector3d(n.x(), n.y(), 0.0) * 2.0;
      cov.add_frame(cam, X);
    }
  }
  const auto gaps = cov.gaps();
  ASSERT_EQ(gaps.size(), 1u);
  // The frames at arcs 37.5 and 3.5 each reach 2 m x 639 / 400 / 2 = 1.6 m to the side: unseen are
  // the cells whose centres lie in (39.1, 40) and [0, 1.9): 39.25, 39.75, 0.25, ..., 1.75.
  EXPECT_NEAR(gaps[0].arc_start_m, 39.0, 1e-9);
  EXPECT_NEAR(gaps[0].arc_length_m, 3.0, 1e-9);
  EXPECT_EQ(gaps[0].cells, 6 * 4);
  EXPECT_EQ(gaps[0].panels, (std::vector<int>{0, 3}));
  EXPECT_NEAR(gaps[0].depth_min_m, 3.0, 1e-9);
  EXPECT_NEAR(gaps[0].depth_max_m, 5.0, 1e-9);
  EXPECT_NEAR(cov.band_seen_fraction(), 1.0 - gaps[0].cells / 320.0, 1e-12);
  // The second pass: facing the net at the gap's centre, 1 m inside.
  const auto w = cov.revisit_waypoints(gaps);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NEAR(w[0].arc_m, 0.5, 1e-9);  // the gap's centre, 40.5 wrapped
  EXPECT_NEAR(w[0].depth_m, 4.0, 1e-9);
  const NetPoint at = net.at_arc(w[0].arc_m, w[0].depth_m);
  // On the interior side of its panel (panel 0 runs along +x at y = 0: interior is +y).
  EXPECT_LT((w[0].p_W_m - Eigen::Vector3d(0.5, 1.0, 4.0)).norm(), 1e-9);
  const Eigen::Vector2d forward(std::cos(w[0].yaw_rad), std::sin(w[0].yaw_rad));
  EXPECT_NEAR(forward.dot(net.inward_normal(static_cast<std::size_t>(at.panel))), -1.0, 1e-9);
}

TEST(Coverage, BandOutsideTheNetIsRefused) {
  EXPECT_THROW(CoverageMap(square_net(), CoverageParams{}, 9.0, 12.0), std::invalid_argument);
}

}  // namespace
}  // namespace netpen::findings
