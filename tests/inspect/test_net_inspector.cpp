// inspect::NetInspector on synthetic nets drawn independently of the renderer (synthetic_net.hpp):
// the measured mesh, the three kinds of damage, polarity, masks, bad frames and the params parser.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "netpen/core/polygon.hpp"
#include "netpen/inspect/net_inspector.hpp"
#include "netpen/io/yaml_node.hpp"
#include "synthetic_net.hpp"

namespace netpen::inspect {
namespace {

using testing::SyntheticNet;
using testing::to_image;

int count_kind(const FrameInspection& f, NetDamageKind k) {
  int n = 0;
  for (const auto& d : f.detections) n += d.kind == k ? 1 : 0;
  return n;
}


TEST(NetInspector, IntactNetIsResolvedWithItsPitchAndNoDetections) {
  SyntheticNet net;
  NetInspector insp{NetInspectorParams{}};
  const FrameInspection f = insp.inspect(to_image(net.draw()), 42);
  EXPECT_EQ(f.stamp, 42);
  ASSERT_TRUE(f.net_resolved);
  EXPECT_NEAR(f.mesh_pitch_px, net.pitch_px, 0.5);
  // Every interior opening of the 640 x 480 image: (open columns) x (open rows), minus the border ones.
  EXPECT_GT(f.openings_measured, 0.9 * (640 / 12 - 1) * (480 / 12 - 1));
  EXPECT_TRUE(f.detections.empty());
  ASSERT_EQ(f.fouling_rows * f.fouling_cols, static_cast<int>(f.fouling_fraction.size()));
  EXPECT_EQ(f.fouling_rows, 15);
  EXPECT_EQ(f.fouling_cols, 20);
  for (float v : f.fouling_fraction) {
    ASSERT_TRUE(std::isfinite(v));
    EXPECT_LT(v, 0.15f);
  }
  EXPECT_EQ(insp.stats().frames, 1);
  EXPECT_EQ(insp.stats().frames_resolved, 1);
}

TEST(NetInspector, OneBrokenTwineIsATornTwineAtItsTwoMeshes) {
  SyntheticNet net;
  // Vertical segment at knot (20, 15): merges openings (19, 15) and (20, 15).
  const FrameInspection f = NetInspector{NetInspectorParams{}}.inspect(to_image(net.draw({{20, 15, 0}})), 0);
  ASSERT_TRUE(f.net_resolved);
  ASSERT_EQ(f.detections.size(), 1u);
  const ImageDetection& d = f.detections[0];
  EXPECT_EQ(d.kind, NetDamageKind::kTornTwine);
  // Two openings of 10 x 10 plus the 2 x 10 twine between: 220 px over a median of 100.
  EXPECT_NEAR(d.area_px2, 220.0, 1.0);
  EXPECT_NEAR(d.opening_ratio, 2.2, 0.05);
  const cv::Point2d a = net.opening_centre(19, 15), b = net.opening_centre(20, 15);
  EXPECT_NEAR(d.centroid_px.x(), 0.5 * (a.x + b.x), 0.3);
  EXPECT_NEAR(d.centroid_px.y(), 0.5 * (a.y + b.y), 0.3);
  EXPECT_TRUE(point_in_polygon(d.outline_px, {a.x, a.y}));
  EXPECT_TRUE(point_in_polygon(d.outline_px, {b.x, b.y}));
  EXPECT_FALSE(point_in_polygon(d.outline_px, {a.x, a.y - 12}));
  EXPECT_GT(d.score, 0.0);
  EXPECT_LE(d.score, 1.0);
}

TEST(NetInspector, ClearedSegmentsInADiscAreOneHole) {
  SyntheticNet net;
  std::vector<cv::Vec3i> removed;
  // Every segment whose midpoint is within 40 px of (300, 220).
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 53; ++i)
      for (int hz = 0; hz < 2; ++hz) {
        const double kx = net.offset_px + i * net.pitch_px + 0.5 * net.twine_px;
        const double ky = net.offset_px + j * net.pitch_px + 0.5 * net.twine_px;
        const double mx = kx + (hz != 0 ? 0.5 * net.pitch_px : 0.0), my = ky + (hz != 0 ? 0.0 : 0.5 * net.pitch_px);
        if (std::hypot(mx - 300, my - 220) < 40) removed.push_back({i, j, hz});
      }
  const FrameInspection f = NetInspector{NetInspectorParams{}}.inspect(to_image(net.draw(removed)), 0);
  ASSERT_TRUE(f.net_resolved);
  ASSERT_EQ(f.detections.size(), 1u);
  const ImageDetection& d = f.detections[0];
  EXPECT_EQ(d.kind, NetDamageKind::kHole);
  // About the disc's area (pi 40^2 = 5027 px^2, the edge ragged by whole meshes).
  EXPECT_GT(d.area_px2, 0.7 * 5027);
  EXPECT_LT(d.area_px2, 1.4 * 5027);
  EXPECT_NEAR(d.centroid_px.x(), 300, 6);
  EXPECT_NEAR(d.centroid_px.y(), 220, 6);
  EXPECT_TRUE(point_in_polygon(d.outline_px, {300, 220}));
  EXPECT_FALSE(point_in_polygon(d.outline_px, {300, 280}));
  EXPECT_DOUBLE_EQ(d.score, 1.0);
}

TEST(NetInspector, FoulingPatchIsFoundWithItsCoverage) {
  SyntheticNet net;
  const FrameInspection f =
      NetInspector{NetInspectorParams{}}.inspect(to_image(net.draw({}, 320, 240, 100, 0.85)), 0);
  ASSERT_TRUE(f.net_resolved);
  ASSERT_EQ(count_kind(f, NetDamageKind::kFouling), 1);
  EXPECT_EQ(count_kind(f, NetDamageKind::kHole) + count_kind(f, NetDamageKind::kTornTwine), 0);
  const ImageDetection& d = f.detections[0];
  EXPECT_NEAR(d.centroid_px.x(), 320, 20);
  EXPECT_NEAR(d.centroid_px.y(), 240, 20);
  EXPECT_GT(d.opening_ratio, 0.6);
  EXPECT_TRUE(point_in_polygon(d.outline_px, {320, 240}));
  EXPECT_FALSE(point_in_polygon(d.outline_px, {40, 40}));
  // The grid cell at the patch's centre is fouled: each 12 x 12 mesh keeps a 4 x 4 opening of the
  // clean 10 x 10, so 1 - 16 / 100 of its openness is gone; a far corner is clean.
  const auto at = [&](double x, double y) {
    return f.fouling_fraction[static_cast<std::size_t>(static_cast<int>(y / 32) * f.fouling_cols + static_cast<int>(x / 32))];
  };
  EXPECT_NEAR(at(320, 240), 0.84f, 0.06f);  // cells of 32 px hold 2.7 meshes: +-0.06 of aliasing
  EXPECT_LT(at(40, 40), 0.15f);
}

TEST(NetInspector, BrightTwineOnDarkWaterGivesTheSameDetections) {
  SyntheticNet dark;
  SyntheticNet bright = dark;
  bright.background = 60.0;
  bright.twine = 150.0;
  NetInspector insp{NetInspectorParams{}};
  const FrameInspection a = insp.inspect(to_image(dark.draw({{20, 15, 0}, {30, 10, 1}})), 0);
  const FrameInspection b = insp.inspect(to_image(bright.draw({{20, 15, 0}, {30, 10, 1}})), 0);
  ASSERT_EQ(a.detections.size(), 2u);
  ASSERT_EQ(b.detections.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(a.detections[i].kind, NetDamageKind::kTornTwine);
    EXPECT_EQ(b.detections[i].kind, NetDamageKind::kTornTwine);
    EXPECT_DOUBLE_EQ(a.detections[i].area_px2, b.detections[i].area_px2);
  }
  // auto picked each image's polarity: forcing it gives the same detections.
  NetInspectorParams pd, pb;
  pd.polarity = TwinePolarity::kDark;
  pb.polarity = TwinePolarity::kBright;
  const FrameInspection ad = NetInspector{pd}.inspect(to_image(dark.draw({{20, 15, 0}, {30, 10, 1}})), 0);
  const FrameInspection bb = NetInspector{pb}.inspect(to_image(bright.draw({{20, 15, 0}, {30, 10, 1}})), 0);
  ASSERT_EQ(ad.detections.size(), 2u);
  ASSERT_EQ(bb.detections.size(), 2u);
  EXPECT_DOUBLE_EQ(ad.detections[0].area_px2, a.detections[0].area_px2);
  EXPECT_DOUBLE_EQ(bb.detections[0].area_px2, b.detections[0].area_px2);
  EXPECT_EQ(ad.openings_measured, a.openings_measured);
  EXPECT_EQ(bb.openings_measured, b.openings_measured);
}

TEST(NetInspector, PitchHintGivesTheSameResultAsMeasuring) {
  SyntheticNet net;
  net.pitch_px = 24;
  net.twine_px = 3;
  const ImageU8 im = to_image(net.draw({{10, 8, 0}}));
  NetInspector insp{NetInspectorParams{}};
  const FrameInspection a = insp.inspect(im, 0);
  InspectHint hint;
  hint.mesh_pitch_px = 24.0;
  const FrameInspection b = insp.inspect(im, 0, hint);
  ASSERT_TRUE(a.net_resolved);
  ASSERT_TRUE(b.net_resolved);
  EXPECT_NEAR(a.mesh_pitch_px, 24.0, 0.5);
  ASSERT_EQ(a.detections.size(), 1u);
  ASSERT_EQ(b.detections.size(), 1u);
  EXPECT_EQ(b.detections[0].kind, NetDamageKind::kTornTwine);
  EXPECT_DOUBLE_EQ(a.detections[0].area_px2, b.detections[0].area_px2);
}

TEST(NetInspector, MaskedRegionIsNeverADetection) {
  SyntheticNet net;
  const ImageU8 im = to_image(net.draw({{20, 15, 0}}));
  InspectHint hint;
  const cv::Point2d c = net.opening_centre(20, 15);
  hint.masked_px.push_back({{c.x - 20, c.y - 20}, {c.x + 20, c.y - 20}, {c.x + 20, c.y + 20}, {c.x - 20, c.y + 20}});
  const FrameInspection f = NetInspector{NetInspectorParams{}}.inspect(im, 0, hint);
  ASSERT_TRUE(f.net_resolved);
  EXPECT_TRUE(f.detections.empty());
}

TEST(NetInspector, BadFramesAreRejectedAndCounted) {
  NetInspector insp{NetInspectorParams{}};
  ImageU8 empty;
  ImageU8 wrong;
  wrong.width = 10;
  wrong.height = 10;
  wrong.pixels.assign(99, 0);
  ImageU8 flat;
  flat.width = 64;
  flat.height = 48;
  flat.pixels.assign(64 * 48, 128);
  for (const ImageU8* im : {&empty, &wrong, &flat}) {
    const FrameInspection f = insp.inspect(*im, 7);
    EXPECT_FALSE(f.net_resolved);
    EXPECT_TRUE(f.detections.empty());
    EXPECT_EQ(f.stamp, 7);
  }
  // Noise with no net: not resolved, not rejected.
  SyntheticNet noise;
  noise.twine = noise.background;
  const FrameInspection n = insp.inspect(to_image(noise.draw()), 0);
  EXPECT_FALSE(n.net_resolved);
  EXPECT_TRUE(n.detections.empty());
  EXPECT_EQ(insp.stats().frames, 4);
  EXPECT_EQ(insp.stats().frames_rejected, 3);
  EXPECT_EQ(insp.stats().frames_resolved, 0);
}

TEST(NetInspector, StatsCountDetectionsByKindAndTheCap) {
  SyntheticNet net;
  NetInspectorParams p;
  p.max_detections = 2;
  NetInspector insp{p};
  const FrameInspection f = insp.inspect(to_image(net.draw({{5, 5, 0}, {15, 20, 0}, {30, 10, 1}})), 0);
  EXPECT_EQ(f.detections.size(), 2u);
  EXPECT_EQ(insp.stats().detections_by_kind[static_cast<int>(NetDamageKind::kTornTwine)], 2);
  EXPECT_EQ(insp.stats().detections_dropped, 1);
}

TEST(NetInspectorParams, DefaultFileHoldsTheDefaults) {
  const auto p = load_net_inspector_params(std::string(NETPEN_CONFIG_DIR) + "/inspect/default.yaml");
  const NetInspectorParams d;
  EXPECT_EQ(p.polarity, d.polarity);
  EXPECT_EQ(p.window_pitches, d.window_pitches);
  EXPECT_EQ(p.default_window_px, d.default_window_px);
  EXPECT_EQ(p.presmooth_sigma_px, d.presmooth_sigma_px);
  EXPECT_EQ(p.offset_dn, d.offset_dn);
  EXPECT_EQ(p.noise_k, d.noise_k);
  EXPECT_EQ(p.line_px, d.line_px);
  EXPECT_EQ(p.close_gaps, d.close_gaps);
  EXPECT_EQ(p.min_contrast_k, d.min_contrast_k);
  EXPECT_EQ(p.confirm_ring_pitches, d.confirm_ring_pitches);
  EXPECT_EQ(p.confirm_min_intact_fraction, d.confirm_min_intact_fraction);
  EXPECT_EQ(p.min_openings, d.min_openings);
  EXPECT_EQ(p.torn_min_ratio, d.torn_min_ratio);
  EXPECT_EQ(p.hole_min_ratio, d.hole_min_ratio);
  EXPECT_EQ(p.min_robust_z, d.min_robust_z);
  EXPECT_EQ(p.max_hole_ratio, d.max_hole_ratio);
  EXPECT_EQ(p.solid_max_level, d.solid_max_level);
  EXPECT_EQ(p.fouling_cell_px, d.fouling_cell_px);
  EXPECT_EQ(p.fouling_min_fraction, d.fouling_min_fraction);
  EXPECT_EQ(p.max_detections, d.max_detections);
}

TEST(NetInspectorParams, ErrorsNameFileLineAndKey) {
  const auto expect_error = [](const std::string& yaml, const std::string& needle) {
    try {
      parse_net_inspector_params(io::YamlNode::parse_string(yaml, "insp.yaml"));
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const io::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("polarity: sideways\n", "insp.yaml:1: polarity");
  expect_error("min_openings: 30\ntorn_min_ratio: 0.5\n", "insp.yaml:2: torn_min_ratio");
  expect_error("hole_ratio: 3\n", "hole_ratio");
  expect_error("torn_min_ratio: 3\nhole_min_ratio: 2\n", "hole_min_ratio must be > torn_min_ratio");
  expect_error("min_window_px: 51\ndefault_window_px: 15\n", "default_window_px");
}

}  // namespace
}  // namespace netpen::inspect
