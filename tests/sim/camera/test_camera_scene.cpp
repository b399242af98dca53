// Stage 1 of the renderer, the scene (sensors/internal/lens_rays, scene_views, scene_kernels,
// background), against independent derivations: the precomputed rays re-projected with
// cv::projectPoints; the views' homographies against points placed on the plane in double; culling
// against the tags' projections; the painter's order; the net's box filter against numerical
// integration of the twine bands; the tag kernel on uniform cells; the background's seabed range.
#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/sim/sensors/internal/background.hpp"
#include "netpen/sim/sensors/internal/lens_rays.hpp"
#include "netpen/sim/sensors/internal/scene_kernels.hpp"
#include "netpen/sim/sensors/internal/scene_views.hpp"

namespace netpen::sim::internal {
namespace {

using camera_test::example_camera;
using camera_test::example_world;
using camera_test::look_at;

// The rays' pixel coordinates by cv::projectPoints (the forward lens model, independent of the
// iterative undistortion the rays come from).
std::vector<cv::Point2d> project_rays(const vision::CameraModel& cam, const std::vector<Eigen::Vector2d>& rays) {
  std::vector<cv::Point3d> obj;
  for (const auto& r : rays) obj.emplace_back(r.x(), r.y(), 1.0);
  std::vector<cv::Point2d> px;
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(cam.K()), cam.dist_coeffs(), px);
  return px;
}

TEST(CameraScene, RaysReprojectToTheirPixelsThroughOpenCv) {
  const vision::CameraModel cam = example_camera(true);
  const LensRays rays = undistorted_rays(cam);
  const int W = cam.width_px(), H = cam.height_px();
  ASSERT_EQ(rays.centre.size(), static_cast<std::size_t>(W) * H);
  ASSERT_EQ(rays.corner.size(), static_cast<std::size_t>(W + 1) * (H + 1));
  ASSERT_EQ(rays.coarse.size(), static_cast<std::size_t>(rays.coarse_w) * rays.coarse_h);
  EXPECT_EQ(rays.coarse_w, 160);
  EXPECT_EQ(rays.coarse_h, 120);
  double worst = 0;
  const auto check = [&](const std::vector<Eigen::Vector2d>& grid, int gw, int gh, auto px_of) {
    const std::vector<cv::Point2d> px = project_rays(cam, grid);
    for (int j = 0; j < gh; ++j) {
      for (int i = 0; i < gw; ++i) {
        const Eigen::Vector2d want = px_of(i, j);
        const cv::Point2d& got = px[static_cast<std::size_t>(j) * gw + i];
        worst = std::max({worst, std::abs(got.x - want.x()), std::abs(got.y - want.y())});
      }
    }
  };
  check(rays.centre, W, H, [](int i, int j) { return Eigen::Vector2d(i, j); });
  check(rays.corner, W + 1, H + 1, [](int i, int j) { return Eigen::Vector2d(i - 0.5, j - 0.5); });
  // cv::resize (INTER_LINEAR) takes destination pixel x from source (x + 0.5) cw / W - 0.5, so source
  // sample i sits at destination (i + 0.5) W / cw - 0.5.
  const int cw = rays.coarse_w, ch = rays.coarse_h;
  check(rays.coarse, cw, ch, [&](int i, int j) {
    return Eigen::Vector2d((i + 0.5) * W / cw - 0.5, (j + 0.5) * H / ch - 0.5);
  });
  EXPECT_LT(worst, 1e-4);

  const RayGrid grid(rays);
  for (std::size_t i = 0; i < rays.centre.size(); i += 997) {
    const double x = rays.centre[i].x(), y = rays.centre[i].y();
    EXPECT_NEAR(grid.cnorm[i], std::sqrt(1 + x * x + y * y), 1e-6);
  }
  double xmin = 1e9, xmax = -1e9;
  for (const auto& r : rays.corner) xmin = std::min(xmin, r.x()), xmax = std::max(xmax, r.x());
  EXPECT_EQ(grid.xn_min, xmin);
  EXPECT_EQ(grid.xn_max, xmax);
  EXPECT_EQ(grid.centre_index(), static_cast<std::size_t>(240) * 640 + 320);
}

TEST(CameraScene, ViewHomographyMapsPlanePointsToTheirTagCellsAndDepth) {
  const WorldSpec world = example_world();
  const ScenePrimitives prims = build_primitives(world, "tag36h11");
  ASSERT_EQ(prims.tags.cells_across, 10);  // tag36h11: 8 data + border cells, plus the white border
  const vision::CameraModel cam = example_camera(true);
  const RayGrid rays(undistorted_rays(cam));
  const Pose3 X_WC = look_at({3.0, 1.2, 0.8}, {4.0, 1.5, 1.0});
  const std::vector<View> views = project_views(prims, X_WC.inverse(), cam, rays);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  for (const View& v : views) {
    const Primitive& p = *v.prim;
    for (int k = 0; k < 50; ++k) {
      const double s = p.s0 + unit(rng) * (p.s1 - p.s0), t = p.t0 + unit(rng) * (p.t1 - p.t0);
      const Eigen::Vector3d p_W = p.p_WP + s * p.es_W + t * p.et_W;
      const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
      const Eigen::Vector3d d(p_C.x() / p_C.z(), p_C.y() / p_C.z(), 1.0);
      const double den = v.hn[0] * d.x() + v.hn[1] * d.y() + v.hn[2];
      const double u = (v.hu[0] * d.x() + v.hu[1] * d.y() + v.hu[2]) / den;
      const double w = (v.hv[0] * d.x() + v.hv[1] * d.y() + v.hv[2]) / den;
      const double cell = (p.s1 - p.s0) / prims.tags.cells_across;
      const double u_expected = p.is_tag ? (s - p.s0) / cell : s;
      const double v_expected = p.is_tag ? (p.t1 - t) / cell : t;
      const double scale = p.is_tag ? 1.0 : p.s1;  // float homography rows: relative accuracy
      EXPECT_NEAR(u, u_expected, 2e-5 * scale * std::max(1.0, p_C.z()));
      EXPECT_NEAR(w, v_expected, 2e-5 * scale * std::max(1.0, p_C.z()));
      EXPECT_NEAR(v.k / den, p_C.z(), 2e-6 * p_C.z());
      EXPECT_EQ(v.front, (X_WC.linear().transpose() * p.n_W).dot(p_C) < 0);
      ++checked;
    }
  }
  EXPECT_GE(views.size(), 4u);  // the four tags
  EXPECT_EQ(checked, 50 * static_cast<int>(views.size()));
}

// Culling never drops a tag that projects into the image: over random poses inside the tank, every
// tag with a point (a 9 x 9 grid on it, through cv::projectPoints) in the image has a view whose box
// holds that point's pixel.
TEST(CameraScene, CullingKeepsEveryTagThatProjectsIntoTheImage) {
  for (const bool distorted : {false, true}) {
    SCOPED_TRACE(distorted ? "distorted" : "pinhole");
    const WorldSpec world = example_world();
    const ScenePrimitives prims = build_primitives(world, "tag36h11");
    const vision::CameraModel cam = example_camera(distorted);
    const RayGrid rays(undistorted_rays(cam));
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> ux(1.0, 3.8), uy(0.2, 2.8), uz(0.2, 1.8), jitter(-1.5, 1.5);
    int visible = 0, dropped = 0, outside_box = 0;
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::Vector3d eye(ux(rng), uy(rng), uz(rng));
      const Eigen::Vector3d target(4.0, 1.5 + jitter(rng), 1.0 + 0.5 * jitter(rng));
      const Pose3 X_CW = look_at(eye, target).inverse();
      const std::vector<View> views = project_views(prims, X_CW, cam, rays);
      for (const Primitive& p : prims.prims) {
        if (!p.is_tag) continue;
        std::vector<cv::Point3d> obj;
        for (int a = 0; a <= 8; ++a) {
          for (int b = 0; b <= 8; ++b) {
            const Eigen::Vector3d q = X_CW * (p.p_WP + (p.s0 + a * (p.s1 - p.s0) / 8) * p.es_W +
                                              (p.t0 + b * (p.t1 - p.t0) / 8) * p.et_W);
            if (q.z() > 0.05) obj.emplace_back(q.x(), q.y(), q.z());
          }
        }
        if (obj.empty()) continue;
        std::vector<cv::Point2d> px;
        cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(cam.K()), cam.dist_coeffs(), px);
        const auto it = std::find_if(views.begin(), views.end(), [&](const View& v) { return v.prim == &p; });
        bool any_in = false;
        for (std::size_t k = 0; k < px.size(); ++k) {
          // Beyond the lens model's valid radius projectPoints folds back: not a real image point.
          if (std::hypot(obj[k].x / obj[k].z, obj[k].y / obj[k].z) > cam.max_normalized_radius()) continue;
          const int i = static_cast<int>(std::lround(px[k].x)), j = static_cast<int>(std::lround(px[k].y));
          if (i < 0 || j < 0 || i >= cam.width_px() || j >= cam.height_px()) continue;
          any_in = true;
          if (it != views.end() && (i < it->x0 || i > it->x1 || j < it->y0 || j > it->y1)) ++outside_box;
        }
        if (!any_in) continue;
        ++visible;
        if (it == views.end()) ++dropped;
      }
    }
    EXPECT_GT(visible, 200);
    EXPECT_EQ(dropped, 0);
    EXPECT_EQ(outside_box, 0);
  }
}

TEST(CameraScene, NearClipKeepsTheFrontAndCutsAtTheNearPlane) {
  // A unit square in the plane x = 0.2, z from -0.5 to 0.5: half of it behind the near plane.
  const std::vector<Eigen::Vector3d> sq = {{0.2, 0, -0.5}, {0.2, 1, -0.5}, {0.2, 1, 0.5}, {0.2, 0, 0.5}};
  const std::vector<Eigen::Vector3d> c = clip_near(sq);
  ASSERT_EQ(c.size(), 4u);
  double area = 0;  // shoelace in (y, z)
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& a = c[i];
    const auto& b = c[(i + 1) % c.size()];
    EXPECT_GE(a.z(), kNearPlaneM - 1e-15);
    EXPECT_DOUBLE_EQ(a.x(), 0.2);
    area += a.y() * b.z() - b.y() * a.z();
  }
  EXPECT_NEAR(std::abs(area) / 2, 0.5 - kNearPlaneM, 1e-12);
  EXPECT_TRUE(clip_near({{0, 0, -1}, {1, 0, -1}, {0, 1, -1}}).empty());
  EXPECT_EQ(clip_near({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}).size(), 3u);
}

TEST(CameraScene, PainterDrawsTheFartherTagFirstWhateverTheListOrder) {
  // Two tags on the camera's axis, 1 m and 2 m away, facing it; in both list orders.
  for (const bool near_first : {true, false}) {
    WorldSpec w;
    w.tank = TankSpec{4.0, 3.0, 2.0};
    for (const double x : near_first ? std::vector<double>{3.0, 2.0} : std::vector<double>{2.0, 3.0}) {
      TagPlacement t;
      t.id = static_cast<int>(w.tags.size());
      t.size_m = 0.2;
      t.X_WT = camera_test::north_wall_tag(x, 1.5, 1.0);
      w.tags.push_back(t);
    }
    const ScenePrimitives prims = build_primitives(w, "tag36h11");
    const vision::CameraModel cam = example_camera(false);
    const RayGrid rays(undistorted_rays(cam));
    const std::vector<View> views = project_views(prims, look_at({1.0, 1.5, 1.0}, {4.0, 1.5, 1.0}).inverse(), cam, rays);
    ASSERT_EQ(views.size(), 2u);
    const std::vector<std::size_t> order = painter_order(views);
    ASSERT_EQ(order.size(), 2u);
    EXPECT_GT(views[order[0]].distance, views[order[1]].distance);
    EXPECT_NEAR(views[order[0]].distance, 2.0, 1e-9);
  }
}

TEST(CameraScene, AntialiasLatticeHasOneSamplePerRowAndColumn) {
  for (const int n : {1, 4, 16, 25, 64}) {
    const auto w = antialias_weights(n);
    std::set<int> cols, rows;
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(w[0][k] + w[1][k] + w[2][k] + w[3][k], 1.0f, 1e-6f);
      const float x = w[1][k] + w[3][k], y = w[2][k] + w[3][k];  // the sample's offsets
      cols.insert(static_cast<int>(std::floor(x * n)));
      rows.insert(static_cast<int>(std::floor(y * n)));
    }
    EXPECT_EQ(static_cast<int>(cols.size()), n);
    EXPECT_EQ(static_cast<int>(rows.size()), n);
  }
}

// The mesh box filter against the band indicator integrated numerically over the footprint.
TEST(CameraScene, TwineCoverageIsTheIntegralOfTheBands) {
  const float p = 0.0275f, w = 0.002f;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> a0(-3.0, 3.0), len(1e-4, 0.08);
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const double a = a0(rng), b = a + len(rng);
    constexpr int kN = 20000;
    double inside = 0;
    for (int i = 0; i < kN; ++i) {
      const double x = a + (i + 0.5) * (b - a) / kN;
      inside += (x - p * std::floor(x / p)) < w ? 1 : 0;
    }
    const float c = twine_coverage(static_cast<float>(a), static_cast<float>(b), p, 1.0f / p, w,
                                   1.0f / static_cast<float>(b - a));
    worst = std::max(worst, std::abs(c - inside / kN));
  }
  EXPECT_LT(worst, 2e-3);  // the numerical integral's resolution and float footprint ends
  EXPECT_FLOAT_EQ(clamp_extent(0, 1, 0.25f, 0.75f, 2.0f), 1.0f);
  EXPECT_FLOAT_EQ(clamp_extent(0, 1, 0.5f, 1.5f, 1.0f), 0.5f);
  EXPECT_FLOAT_EQ(clamp_extent(0, 1, 1.5f, 2.5f, 1.0f), 0.0f);
}

// The interior kernel gives the general kernel's values on a row strictly inside the panel.
TEST(CameraScene, NetInteriorKernelMatchesTheGeneralKernel) {
  const NetShape q{5.0f, 2.0f, 0.0275f, 1.0f / 0.0275f, 0.002f};
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> s(0.5f, 4.5f), d(0.0f, 0.01f);
  constexpr int kN = 256;
  std::vector<float> u0(kN + 1), t0(kN + 1), u1(kN + 1), t1(kN + 1), ok(kN + 1, 1.0f);
  float x = s(rng);
  for (int i = 0; i <= kN; ++i, x += 0.004f + d(rng) * 0.1f) {
    u0[i] = x;
    u1[i] = x + d(rng) * 0.2f;
    t0[i] = 1.0f + d(rng);
    t1[i] = 1.004f + d(rng);
  }
  std::vector<float> a(kN), b(kN);
  net_alpha_row(u0.data(), t0.data(), ok.data(), u1.data(), t1.data(), ok.data(), kN, q, a.data());
  net_alpha_row_interior(u0.data(), t0.data(), u1.data(), t1.data(), kN, q, b.data());
  int partial = 0;
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(a[i], b[i], 1e-6f) << i;
    partial += a[i] > 0 && a[i] < 1;
  }
  EXPECT_GT(partial, 10);  // the row crosses twines
}

// A tag seen head-on: pixels whose footprint lies in one cell take that cell's albedo with coverage 1,
// pixels straddling cells of different values are partial, and the tag's back is the plate.
TEST(CameraScene, TagKernelTakesUniformCellsWhole) {
  WorldSpec w;
  TagPlacement t;
  t.id = 0;
  t.size_m = 0.2;
  t.X_WT = camera_test::north_wall_tag(2.0, 0.0, 0.0);
  w.tags.push_back(t);
  const ScenePrimitives prims = build_primitives(w, "tag36h11");
  const vision::CameraModel cam = example_camera(false);
  const RayGrid rays(undistorted_rays(cam));
  for (const bool back : {false, true}) {
    // Off the tag's axis by a fraction of a pixel, so that cell edges do not fall on pixel edges.
    const Eigen::Vector3d eye(back ? 3.0 : 1.0, 0.013, 0.021);
    const std::vector<View> views =
        project_views(prims, look_at(eye, eye + Eigen::Vector3d(back ? -1.0 : 1.0, 0, 0)).inverse(), cam, rays);
    ASSERT_EQ(views.size(), 1u);
    const View& v = views[0];
    EXPECT_EQ(v.front, !back);
    const auto aa = antialias_weights(16);
    const TagRow q{&v, prims.tags.cells[0].data(), prims.tags.cells_across, prims.tags.cell_mask, 0.9f, 0.1f, 0.4f,
                   {aa[0].data(), aa[1].data(), aa[2].data(), aa[3].data()}, 16};
    const int W = rays.W, n = v.x1 - v.x0 + 1;
    std::vector<float> ua(n + 1), ta(n + 1), oka(n + 1), ub(n + 1), tb(n + 1), okb(n + 1), prem(n), alpha(n);
    int whole = 0, partial = 0;
    for (int y = v.y0; y <= v.y1; ++y) {
      const std::size_t k0 = static_cast<std::size_t>(y) * (W + 1) + v.x0, k1 = k0 + W + 1;
      plane_coords_row(v, &rays.kx[k0], &rays.ky[k0], n + 1, 1e6f, 1e6f, 1e6f, ua.data(), ta.data(), oka.data());
      plane_coords_row(v, &rays.kx[k1], &rays.ky[k1], n + 1, 1e6f, 1e6f, 1e6f, ub.data(), tb.data(), okb.data());
      tag_row(q, ua.data(), ta.data(), oka.data(), ub.data(), tb.data(), okb.data(), &rays.kx[k0], &rays.ky[k0],
              &rays.kx[k1], &rays.ky[k1], n, prem.data(), alpha.data());
      for (int i = 0; i < n; ++i) {
        const float umin = std::min({ua[i], ua[i + 1], ub[i], ub[i + 1]});
        const float umax = std::max({ua[i], ua[i + 1], ub[i], ub[i + 1]});
        const float vmin = std::min({ta[i], ta[i + 1], tb[i], tb[i + 1]});
        const float vmax = std::max({ta[i], ta[i + 1], tb[i], tb[i + 1]});
        const bool inside = umin >= 0 && vmin >= 0 && umax < 10 && vmax < 10;
        if (inside && std::floor(umin) == std::floor(umax) && std::floor(vmin) == std::floor(vmax)) {
          const float cell = prims.tags.cells[0][static_cast<int>(vmin) * 10 + static_cast<int>(umin)];
          EXPECT_EQ(alpha[i], 1.0f);
          EXPECT_EQ(prem[i], back ? 0.4f : (cell > 0 ? 0.9f : 0.1f));
          ++whole;
        } else if (umax < 0 || vmax < 0 || umin >= 10 || vmin >= 10) {
          EXPECT_EQ(alpha[i], 0.0f);
        } else {
          EXPECT_GE(alpha[i], 0.0f);
          EXPECT_LE(alpha[i], 1.0f);
          EXPECT_LE(prem[i], 0.9f * alpha[i] + 1e-6f);
          ++partial;
        }
      }
    }
    EXPECT_GT(whole, 1000);
    EXPECT_GT(partial, 40);
  }
}

TEST(CameraScene, RangeRowIsTheDistanceToThePlane) {
  const WorldSpec world = example_world();
  const ScenePrimitives prims = build_primitives(world, "tag36h11");
  const vision::CameraModel cam = example_camera(true);
  const RayGrid rays(undistorted_rays(cam));
  const Pose3 X_WC = look_at({2.5, 1.0, 0.9}, {4.0, 1.5, 1.0});
  const std::vector<View> views = project_views(prims, X_WC.inverse(), cam, rays);
  ASSERT_FALSE(views.empty());
  const float scale = 409.6f;
  int checked = 0;
  for (const View& v : views) {
    const int y = (v.y0 + v.y1) / 2, n = v.x1 - v.x0 + 1;
    const std::size_t at = static_cast<std::size_t>(y) * rays.W + v.x0;
    std::vector<float> r(n);
    std::vector<int> bin(n);
    range_row(v, &rays.cx[at], &rays.cy[at], &rays.cnorm[at], n, scale, 32768, r.data(), bin.data());
    const Primitive& p = *v.prim;
    const Eigen::Vector3d n_W = p.n_W, c_W = X_WC.translation();
    for (int i = 0; i < n; ++i) {
      // Ray-plane intersection in double: d_W = R_WC (x, y, 1), (c + t d - p_WP).n = 0.
      const Eigen::Vector3d d_W = X_WC.linear() * Eigen::Vector3d(rays.cx[at + i], rays.cy[at + i], 1.0);
      const double t = (p.p_WP - c_W).dot(n_W) / d_W.dot(n_W);
      if (!(t > 0)) {
        EXPECT_EQ(bin[i], -1);
        continue;
      }
      const double expected = t * d_W.norm();
      EXPECT_NEAR(r[i], expected, 1e-5 * expected);
      EXPECT_EQ(bin[i], static_cast<int>(r[i] * scale));
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(CameraScene, BackgroundSeabedRangeAndTexture) {
  WorldSpec w;
  w.seabed_depth_m = 10.0;
  CameraSimParams params = CameraSimParams::clear_water();
  const Background bg(w, params);
  float albedo = 0;
  const Eigen::Vector3d c(0, 0, 2.0), d(0.3, -0.4, 1.0);
  EXPECT_NEAR(bg.cast(c, d, &albedo), 8.0 * d.norm(), 1e-5);  // (10 - 2) / d_z along d
  EXPECT_NEAR(albedo, params.seabed, params.seabed * params.texture_contrast + 1e-6);
  EXPECT_NEAR(bg.cast(c, {0.1, 0.0, -1.0}, &albedo), 2.0 * std::hypot(0.1, 1.0), 1e-5);  // the surface
  EXPECT_FLOAT_EQ(albedo, static_cast<float>(params.surface));
  EXPECT_EQ(bg.cast({0, 0, 12.0}, {0, 0, 1.0}, &albedo), kFarRange);  // below the seabed, looking down
  EXPECT_EQ(albedo, 0.0f);
  cv::Scalar mean, sd;
  cv::meanStdDev(bg.texture(), mean, sd);
  double lo, hi;
  cv::minMaxLoc(bg.texture(), &lo, &hi);
  EXPECT_NEAR(mean[0], 0.0, 0.05);
  EXPECT_GE(lo, -1.0);
  EXPECT_LE(hi, 1.0);
  EXPECT_GT(sd[0], 0.2);
  // Bilinear: at texel corners tex() is the tile's value; the float path agrees.
  EXPECT_NEAR(bg.tex(3 * kTextureTexelM, 5 * kTextureTexelM), bg.texture().at<float>(5, 3), 1e-5);
  EXPECT_NEAR(bg.tex_f(0.1234f, 0.5678f), bg.tex(0.1234, 0.5678), 1e-4);
}

}  // namespace
}  // namespace netpen::sim::internal
