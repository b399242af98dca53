// The simulated camera against independent geometry: corners projected from ground truth through
// CameraModel (OpenCV), ray-plane intersections through CameraModel::ray_C, closed-form optics.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/vision/tag_detector.hpp"

namespace netpen::sim {
namespace {

using camera_test::example_camera;
using camera_test::example_world;
using camera_test::look_at;

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

struct CornerErrors {
  int tags = 0;
  double mean_px = 0;
  double max_px = 0;
};

// Detects tags and compares each corner with the ground-truth projection of the world's tag corner.
CornerErrors corner_errors(const WorldSpec& world, const vision::CameraModel& cam, const ImageU8& img,
                           const Pose3& X_WC, const vision::TagDetectorParams& dp) {
  vision::TagDetector det(dp);
  const auto obs = det.detect(img, &cam);
  CornerErrors e;
  double sum = 0;
  int n = 0;
  for (const auto& o : obs) {
    const auto it = std::find_if(world.tags.begin(), world.tags.end(), [&](const auto& t) { return t.id == o.id; });
    if (it == world.tags.end()) continue;
    ++e.tags;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p_C = X_WC.inverse() * (it->X_WT * tag_corner_in_tag(i, it->size_m));
      Eigen::Vector2d px;
      EXPECT_TRUE(cam.project(p_C, &px));
      const double d = (px - o.corners_px[i]).norm();
      if (std::getenv("NETPEN_DEBUG_CORNERS")) std::printf("tag %d corner %d err %+.3f %+.3f\n", o.id, i, o.corners_px[i].x() - px.x(), o.corners_px[i].y() - px.y());
      sum += d;
      ++n;
      e.max_px = std::max(e.max_px, d);
    }
  }
  e.mean_px = n ? sum / n : 1e9;
  return e;
}

const Eigen::Vector3d kTagBlockCentre(4.0, 1.5, 1.0);

// Three detector set-ups, all on an image with a lens PSF (defocus sigma 1 px). kReference is
// libapriltag at full resolution (decimate 1), kDefault netpen's default detector (decimate 2); both
// with refine_edges. libapriltag 3.3's refine_edges steps 0.25 px through truncated pixel indices and
// on these sharp 40 px tags reports corners about -0.12 px off in x and y whatever the renderer does
// (see EdgesAreSubPixelExact for the renderer's own edge error, which is far smaller); for those two
// the mean limit is the measured figure plus margin. kSubpixel adds TagDetector's subpixel_refine,
// which removes that bias: there the issue's limits hold (head-on 0.01-0.03 px mean), which also
// shows that the renderer, CameraModel::project and the detector agree on the pixel-centre convention
// (a half-pixel disagreement would show as 0.5 px).
constexpr double kMeanLimitPx = 0.15;
constexpr double kIssueMeanLimitPx = 0.1;
constexpr double kMaxLimitPx = 0.3;
enum class Setup { kReference, kDefault, kSubpixel };
double mean_limit(Setup s) { return s == Setup::kSubpixel ? kIssueMeanLimitPx : kMeanLimitPx; }

const char* setup_name(Setup s) {
  return s == Setup::kReference ? "decimate 1" : (s == Setup::kDefault ? "decimate 2" : "decimate 2 + subpixel_refine");
}

CornerErrors render_and_measure(Setup setup, bool distorted, const Pose3& X_WC) {
  const WorldSpec world = example_world(0.1, false);
  const auto cam = example_camera(distorted);
  auto params = CameraSimParams::clear_water();
  vision::TagDetectorParams dp;
  params.defocus_sigma_px = 1.0;
  if (setup == Setup::kReference) dp.decimate = 1.0;
  if (setup == Setup::kSubpixel) dp.subpixel_refine = true;
  const CameraRenderer r(world, cam, params);
  const ImageU8 img = r.render(X_WC, kZero, kZero, 1);
  return corner_errors(world, cam, img, X_WC, dp);
}

class RendererAgainstProjection : public ::testing::TestWithParam<std::tuple<Setup, bool>> {};

TEST_P(RendererAgainstProjection, HeadOnAt1m) {
  const auto [setup, distorted] = GetParam();
  const Pose3 X_WC = look_at(kTagBlockCentre - Eigen::Vector3d(1.0, 0, 0), kTagBlockCentre);
  const CornerErrors e = render_and_measure(setup, distorted, X_WC);
  EXPECT_EQ(e.tags, 4);
  EXPECT_LT(e.mean_px, mean_limit(setup));
  EXPECT_LT(e.max_px, kMaxLimitPx);
  std::printf("head-on 1 m (%s, distorted=%d): %d tags, mean %.4f px, max %.4f px\n",
              setup_name(setup), distorted, e.tags, e.mean_px, e.max_px);
}

TEST_P(RendererAgainstProjection, At45DegreesAt1m) {
  const auto [setup, distorted] = GetParam();
  for (double sign : {-1.0, 1.0}) {
    // 1 m from the block centre, 45 deg off the wall normal (to either side).
    const double a = deg_to_rad(45.0);
    const Eigen::Vector3d eye = kTagBlockCentre + Eigen::Vector3d(-std::cos(a), sign * std::sin(a), 0.0);
    const CornerErrors e = render_and_measure(setup, distorted, look_at(eye, kTagBlockCentre));
    EXPECT_EQ(e.tags, 4);
    EXPECT_LT(e.mean_px, mean_limit(setup));
    EXPECT_LT(e.max_px, kMaxLimitPx);
    std::printf("45 deg 1 m (%s, distorted=%d, side %+.0f): %d tags, mean %.4f px, max %.4f px\n",
                setup_name(setup), distorted, sign, e.tags, e.mean_px,
                e.max_px);
  }
}

INSTANTIATE_TEST_SUITE_P(Setups, RendererAgainstProjection,
                         ::testing::Combine(::testing::Values(Setup::kReference, Setup::kDefault, Setup::kSubpixel),
                                            ::testing::Bool()));

TEST(CameraRenderer, EdgesAreSubPixelExact) {
  // Box-filter anti-aliasing makes the coverage along a pixel row integrate the white part exactly:
  // x_edge = x_start - 0.5 + sum of coverage. Compare with the projected edge line of the black square
  // (pinhole: straight) on a tag seen at 45 deg, with the camera rolled so the edge is slanted.
  WorldSpec world = example_world(0.3, false);
  world.tags.resize(1);
  const auto cam = example_camera(false);
  const auto params = CameraSimParams::clear_water();
  const CameraRenderer r(world, cam, params);
  const Eigen::Vector3d c = world.tags[0].X_WT.translation();
  const double a = deg_to_rad(45.0);
  const Pose3 X_WC = look_at(c + Eigen::Vector3d(-std::cos(a), std::sin(a), 0.0), c) *
                      make_pose(rotation_from_rpy(0, 0, deg_to_rad(10.0)), Eigen::Vector3d::Zero());
  SceneBuffers scene;
  r.render_scene(X_WC, &scene);
  Eigen::Vector2d top, bottom;  // corners 0 and 3 of the black square: its left edge
  ASSERT_TRUE(cam.project(X_WC.inverse() * (world.tags[0].X_WT * tag_corner_in_tag(0, 0.3)), &top));
  ASSERT_TRUE(cam.project(X_WC.inverse() * (world.tags[0].X_WT * tag_corner_in_tag(3, 0.3)), &bottom));
  const double black = params.tag_black, white = params.tag_white;
  double sum = 0, worst = 0;
  int rows = 0;
  const int y0 = static_cast<int>(std::ceil(std::min(top.y(), bottom.y()))) + 25;
  const int y1 = static_cast<int>(std::floor(std::max(top.y(), bottom.y()))) - 25;
  for (int y = y0; y <= y1; ++y) {
    const double f = (y - top.y()) / (bottom.y() - top.y());
    const double x_true = top.x() + f * (bottom.x() - top.x());
    const int xa = static_cast<int>(std::floor(x_true)) - 4, xb = xa + 9;
    double covered = 0;  // white part: the white border is left of the black square
    for (int x = xa; x <= xb; ++x) covered += (scene.radiance.at<float>(y, x) - black) / (white - black);
    const double x_est = xa - 0.5 + covered;
    sum += std::abs(x_est - x_true);
    worst = std::max(worst, std::abs(x_est - x_true));
    ++rows;
  }
  ASSERT_GT(rows, 50);
  std::printf("edge position from coverage: %d rows, mean %.4f px, max %.4f px\n", rows, sum / rows, worst);
  EXPECT_LT(sum / rows, 0.02);
  EXPECT_LT(worst, 0.05);
}

// Expected albedo at a pixel centre from an independent ray cast (CameraModel::ray_C, Eigen plane
// intersection): the tag cell it hits.
int expected_cell(const vision::CameraModel& cam, const Pose3& X_WC, const TagPlacement& tag, int total, int border,
                  const Eigen::Vector2d& px, bool* hit) {
  const Eigen::Vector3d d_W = X_WC.linear() * cam.ray_C(px);
  const Eigen::Vector3d o_W = X_WC.translation();
  const Eigen::Vector3d n = tag.X_WT.linear().col(2);
  const double lambda = n.dot(tag.X_WT.translation() - o_W) / n.dot(d_W);
  const Eigen::Vector3d q = tag.X_WT.inverse() * (o_W + lambda * d_W);
  const double cell = tag.size_m / border;
  const double u = (q.x() + 0.5 * total * cell) / cell, v = (0.5 * total * cell - q.y()) / cell;
  *hit = lambda > 0 && u >= 0 && v >= 0 && u < total && v < total;
  return static_cast<int>(v) * total + static_cast<int>(u);
}

TEST(CameraRenderer, PartialViewAtImageBorderIsExactWhereVisible) {
  // A big tag cut by the left image border: every pixel well inside one cell has that cell's value.
  WorldSpec world = example_world(0.1, false);
  world.tags.resize(1);
  world.tags[0].size_m = 0.4;
  const auto cam = example_camera(true);
  const CameraRenderer r(world, cam, CameraSimParams::clear_water());
  // The tag centre sits near the left edge of the image.
  const Eigen::Vector3d c = world.tags[0].X_WT.translation();
  const Pose3 X_WC = look_at(c - Eigen::Vector3d(0.8, 0, 0) - Eigen::Vector3d(0, 0.55, 0),
                              c - Eigen::Vector3d(0, 0.55, 0));
  SceneBuffers scene;
  r.render_scene(X_WC, &scene);
  EXPECT_EQ(scene.primitives_drawn, 1);
  const auto params = CameraSimParams::clear_water();
  int checked = 0, inside_tag = 0, bad = 0;
  for (int y = 0; y < 480; y += 3) {
    for (int x = 0; x < 640; x += 3) {
      bool hit = false;
      // Only pixels whose whole footprint is in one cell (check the 4 corners too).
      const int cell = expected_cell(cam, X_WC, world.tags[0], 10, 8, {double(x), double(y)}, &hit);
      if (!hit) continue;
      bool same = true;
      for (const auto& d : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(0.5, -0.5), Eigen::Vector2d(-0.5, 0.5),
                            Eigen::Vector2d(0.5, 0.5)}) {
        bool h2 = false;
        same &= expected_cell(cam, X_WC, world.tags[0], 10, 8, Eigen::Vector2d(x, y) + d, &h2) == cell && h2;
      }
      if (!same) continue;
      ++inside_tag;
      const float v = scene.radiance.at<float>(y, x);
      const bool white = v > 0.5f * static_cast<float>(params.tag_black + params.tag_white);
      // The cell's colour, from libapriltag's own layout: the white border is the outer ring; the black
      // border the next one.
      const int row = cell / 10, col = cell % 10;
      if (row == 0 || row == 9 || col == 0 || col == 9) {
        bad += !white;
      } else if (row == 1 || row == 8 || col == 1 || col == 8) {
        bad += white;
      }
      ++checked;
    }
  }
  EXPECT_GT(inside_tag, 500);
  EXPECT_GT(checked, 500);
  EXPECT_EQ(bad, 0);
}

TEST(CameraRenderer, NearerTagOccludesFartherTag) {
  WorldSpec world = example_world(0.1, false);
  world.tags.resize(1);
  // A free tag 0.3 m in front of tag 0, slightly offset so that it hides most of tag 0.
  TagPlacement front = world.tags[0];
  front.id = 7;
  front.mount = TagMount::kFree;
  front.X_WT.translation() += Eigen::Vector3d(-0.3, 0.02, 0.0);
  // Draw order in the list must not matter: put the occluder first.
  world.tags.insert(world.tags.begin(), front);
  const auto cam = example_camera(false);
  const CameraRenderer r(world, cam, CameraSimParams::clear_water());
  const Eigen::Vector3d c = world.tags[1].X_WT.translation();
  const Pose3 X_WC = look_at(c - Eigen::Vector3d(1.0, 0, 0), c);
  const ImageU8 img = r.render(X_WC, kZero, kZero, 1);
  vision::TagDetector det;
  const auto obs = det.detect(img, &cam);
  ASSERT_EQ(obs.size(), 1u);
  EXPECT_EQ(obs[0].id, 7);
  // Every pixel that the independent ray cast puts on the front tag shows the front tag's cell.
  SceneBuffers scene;
  r.render_scene(X_WC, &scene);
  const auto params = CameraSimParams::clear_water();
  int checked = 0, bad = 0;
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      bool hit = false;
      const int cell = expected_cell(cam, X_WC, world.tags[0], 10, 8, {double(x), double(y)}, &hit);
      if (!hit) continue;
      const int row = cell / 10, col = cell % 10;
      if (!(row == 0 || row == 9 || col == 0 || col == 9)) continue;  // the white ring
      bool same = true;
      for (const auto& d : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(-0.5, 0.5),
                            Eigen::Vector2d(0.5, -0.5)}) {
        bool h2 = false;
        const int c2 = expected_cell(cam, X_WC, world.tags[0], 10, 8, Eigen::Vector2d(x, y) + d, &h2);
        same &= h2 && (c2 / 10 == 0 || c2 / 10 == 9 || c2 % 10 == 0 || c2 % 10 == 9);
      }
      if (!same) continue;
      ++checked;
      bad += std::abs(scene.radiance.at<float>(y, x) - static_cast<float>(params.tag_white)) > 1e-4f;
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_EQ(bad, 0);
}

TEST(CameraRenderer, TagBehindCameraOrEdgeOnDoesNotDraw) {
  const WorldSpec world = example_world(0.1, false);
  const auto cam = example_camera(true);
  const CameraRenderer r(world, cam, CameraSimParams::clear_water());
  // Looking away from the tags (south): none of them may appear.
  SceneBuffers scene;
  r.render_scene(look_at(Eigen::Vector3d(3.0, 1.5, 1.0), Eigen::Vector3d(0.0, 1.5, 1.0)), &scene);
  EXPECT_EQ(scene.primitives_drawn, 0);
  // The camera in the wall plane, looking along it: edge-on, nothing drawn.
  r.render_scene(look_at(Eigen::Vector3d(4.0, 0.5, 1.0), Eigen::Vector3d(4.0, 2.5, 1.0)), &scene);
  EXPECT_EQ(scene.primitives_drawn, 0);
  // The camera right in front of a tag, closer than the near plane to part of it: no crash, finite.
  r.render_scene(look_at(Eigen::Vector3d(3.995, 1.375, 0.875), Eigen::Vector3d(4.0, 1.6, 0.875)), &scene);
  EXPECT_TRUE(cv::checkRange(scene.radiance));
}

TEST(CameraRenderer, NetCoverageMatchesMeshGeometry) {
  // Head-on view of the net panel in front of a uniform wall: the mean radiance over a patch is the
  // coverage-weighted mix, with coverage 1 - (1 - w/p)^2 of a square mesh (twine w, pitch p).
  WorldSpec world = example_world(0.1, true);
  world.tags.clear();
  auto params = CameraSimParams::clear_water();
  params.texture_contrast = 0.0;
  params.wall = 0.2;
  world.net_appearance.reflectance = 0.8;
  const auto cam = example_camera(false);
  const CameraRenderer r(world, cam, params);
  // The net is along x at y = 0.3, the wall at y = 0; look west from y = 1.3, 1 m from the net.
  for (double dist : {0.5, 1.0, 2.5}) {
    const Pose3 X_WC = look_at(Eigen::Vector3d(2.0, 0.3 + dist, 1.0), Eigen::Vector3d(2.0, 0.0, 1.0));
    SceneBuffers scene;
    r.render_scene(X_WC, &scene);
    const double pitch = world.net_appearance.mesh_size_m, w = world.net_appearance.twine_diameter_m;
    const double cov = 1.0 - (1.0 - w / pitch) * (1.0 - w / pitch);
    const double expected = cov * 0.8 + (1 - cov) * 0.2;
    // The patch spans many mesh periods (the mean is then exact up to the last partial period) and
    // stays inside the net (+-0.7 m).
    const int half = std::min(200, static_cast<int>(0.7 * 400.0 / (dist + 0.3)));
    const double mean = cv::mean(scene.radiance(cv::Rect(320 - half, 240 - half, 2 * half, 2 * half)))[0];
    EXPECT_NEAR(mean, expected, 0.01) << "distance " << dist;
  }
}

TEST(CameraRenderer, NetPixelsMatchSupersampledMesh) {
  // Per pixel, not just on average: seen head-on through a pinhole, a pixel's footprint on the net is
  // an axis-aligned rectangle in (s, t), so the analytic box filter 1 - (1 - c_s)(1 - c_t) is exact
  // there. Reference: a 48 x 48 grid of rays per pixel (from the pinhole formula, not the renderer's
  // ray table) intersected with the panel in double, each a point test against the twine bands.
  // Along each axis the grid's count is within one row of samples of the exact coverage, so the two
  // differ by less than 2/48 per pixel, and by much less on average (an off-by-half-pixel footprint
  // or a wrong filter shows as errors of 0.1 and more on every pixel a twine edge crosses).
  WorldSpec world = example_world(0.1, true);
  world.tags.clear();
  auto params = CameraSimParams::clear_water();
  params.texture_contrast = 0.0;
  params.wall = params.floor = params.surface = params.seabed = 0.0;  // radiance = net coverage
  world.net_appearance.reflectance = 1.0;
  const auto cam = example_camera(false);
  const auto& K = cam.intrinsics();
  const CameraRenderer r(world, cam, params);
  const double pitch = world.net_appearance.mesh_size_m, w = world.net_appearance.twine_diameter_m;
  for (double dist : {0.45, 1.0, 4.0}) {  // mesh period 24, 11 and 2.7 px
    const Eigen::Vector3d eye(2.0, 0.3 + dist, 1.0);
    const Pose3 X_WC = look_at(eye, Eigen::Vector3d(2.0, 0.0, 1.0));
    SceneBuffers scene;
    r.render_scene(X_WC, &scene);
    constexpr int kN = 48;
    double sum = 0, worst = 0;
    int n = 0;
    for (int y = 210; y < 270; ++y) {
      for (int x = 290; x < 350; ++x) {
        int hits = 0;
        for (int b = 0; b < kN; ++b) {
          for (int a = 0; a < kN; ++a) {
            const double u = x - 0.5 + (a + 0.5) / kN, v = y - 0.5 + (b + 0.5) / kN;
            const Eigen::Vector3d d = X_WC.linear() * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
            const Eigen::Vector3d q = eye + ((0.3 - eye.y()) / d.y()) * d;  // the net plane y = 0.3
            const double s = q.x() - 0.3, t = q.z() - 0.1;                  // panel coordinates
            const bool on = std::fmod(s, pitch) < w || std::fmod(t, pitch) < w;
            hits += on ? 1 : 0;
          }
        }
        const double err = std::abs(scene.radiance.at<float>(y, x) - hits / double(kN * kN));
        sum += err;
        worst = std::max(worst, err);
        ++n;
      }
    }
    EXPECT_LT(worst, 2.0 / kN) << "distance " << dist;
    EXPECT_LT(sum / n, 0.5 / kN) << "distance " << dist;
    std::printf("net vs supersampled, %.2f m: mean %.5f, max %.5f\n", dist, sum / n, worst);
  }
}

TEST(CameraRenderer, BeerLambertAttenuationAndBackscatter) {
  // A uniform wall straight ahead at range r: L = a e^{-c r} + B (1 - e^{-c r}) (ambient light 1).
  WorldSpec world = example_world(0.1, false);
  world.tags.clear();
  auto params = CameraSimParams::clear_water();
  params.texture_contrast = 0.0;
  params.water_type = WaterType::kCustom;
  params.attenuation_per_m = 0.7;
  params.backscatter = 0.3;
  const auto cam = example_camera(false);
  const CameraRenderer r(world, cam, params);
  for (double range : {0.5, 1.5, 3.0}) {
    const Pose3 X_WC = look_at(Eigen::Vector3d(4.0 - range, 1.5, 1.0), Eigen::Vector3d(4.0, 1.5, 1.0));
    SceneBuffers scene;
    r.render_scene(X_WC, &scene);
    const double T = std::exp(-0.7 * range);
    const double expected = params.wall * T + 0.3 * (1 - T);
    EXPECT_NEAR(scene.radiance.at<float>(240, 320), expected, 2e-3 * expected) << range;
    EXPECT_NEAR(scene.centre_range_m, range, 1e-3);
  }
}

TEST(CameraRenderer, LampInverseSquareOnAxis) {
  WorldSpec world = example_world(0.1, false);
  world.tags.clear();
  auto params = CameraSimParams::clear_water();
  params.texture_contrast = 0.0;
  params.ambient = 0.0;
  params.lamp_power = 0.5;
  const auto cam = example_camera(false);
  const CameraRenderer r(world, cam, params);
  for (double range : {1.0, 2.0}) {
    SceneBuffers scene;
    r.render_scene(look_at(Eigen::Vector3d(4.0 - range, 1.5, 1.0), Eigen::Vector3d(4.0, 1.5, 1.0)), &scene);
    EXPECT_NEAR(scene.radiance.at<float>(240, 320), params.wall * 0.5 / (range * range), 2e-3);
  }
}

TEST(CameraRenderer, MotionBlurLengthFromRotation) {
  // Pure pan about the camera's y axis at w: the centre moves at fx * w px/s (independent of range).
  auto params = CameraSimParams::clear_water();
  params.exposure_s = 0.01;
  const CameraRenderer r(example_world(), example_camera(false), params);
  EXPECT_NEAR(r.motion_blur_px(kZero, Eigen::Vector3d(0, 0.5, 0), 2.0), 400.0 * 0.5 * 0.01, 1e-2);
  // Pure sideways translation at v, range d: fx * v / d.
  EXPECT_NEAR(r.motion_blur_px(Eigen::Vector3d(0.2, 0, 0), kZero, 2.0), 400.0 * 0.2 / 2.0 * 0.01, 1e-2);
}

TEST(CameraRenderer, DeterministicAndSeeded) {
  auto params = CameraSimParams::clear_water();
  params.gain_e_per_dn = 2.0;
  params.read_noise_dn = 2.0;
  params.defocus_sigma_px = 0.7;
  params.water_type = WaterType::kCoastal;
  params.attenuation_per_m = attenuation_for_water_type(WaterType::kCoastal);
  params.backscatter = 0.2;
  params.forward_scatter_sigma_px = 2.0;
  params.forward_scatter_per_m = 0.2;
  params.exposure_s = 0.01;
  params.vignetting_exponent = 4.0;
  params.lamp_power = 0.3;
  const CameraRenderer r(example_world(), example_camera(true), params);
  const Pose3 T = look_at(kTagBlockCentre - Eigen::Vector3d(1.2, 0.2, 0.1), kTagBlockCentre);
  const Eigen::Vector3d v(0.1, 0, 0), w(0, 0.1, 0);
  const ImageU8 a = r.render(T, v, w, 11), b = r.render(T, v, w, 11), c = r.render(T, v, w, 12);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_NE(a.pixels, c.pixels);
  // Noise statistics: the difference of two frames has variance 2 (shot + read) on average.
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const double d = double(a.pixels[i]) - double(c.pixels[i]);
    sum += d;
    sum2 += d * d;
  }
  const double n = static_cast<double>(a.pixels.size());
  EXPECT_NEAR(sum / n, 0.0, 0.1);
  EXPECT_GT(sum2 / n, 2 * 4.0);  // at least twice the read-noise variance
}

TEST(CameraRenderer, RejectsBadInput) {
  const CameraRenderer r(example_world(), example_camera(false), CameraSimParams::clear_water());
  Pose3 T = Pose3::Identity();
  T.translation().x() = std::nan("");
  EXPECT_THROW(r.render(T, kZero, kZero, 0), std::invalid_argument);
  EXPECT_THROW(r.render(Pose3::Identity(), Eigen::Vector3d(INFINITY, 0, 0), kZero, 0), std::invalid_argument);
  WorldSpec bad = example_world();
  bad.tags[0].id = 100000;
  EXPECT_THROW(CameraRenderer(bad, example_camera(false), CameraSimParams::clear_water()), std::invalid_argument);
}

}  // namespace
}  // namespace netpen::sim
