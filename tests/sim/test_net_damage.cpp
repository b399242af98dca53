// Net damage in the simulated world (sim/net_damage.hpp, world.hpp): the world file's explicit list
// and per-seed draw, their validation, the draw's own random stream; the renderer's damaged mesh
// (sensors/internal/net_damage_kernel.hpp) against a numerical integral, and whole frames.
#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "netpen/io/yaml_node.hpp"
#include "netpen/sim/perturbation.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/sim/sensors/internal/net_damage_kernel.hpp"
#include "netpen/sim/sim_world.hpp"
#include "netpen/sim/world.hpp"

namespace netpen::sim {
namespace {

// A 4 x 2 m rectangular net (perimeter 12 m) from 0 to 3 m depth.
const char* kNet = R"(
net:
  polygon_m: [[0, 0], [4, 0], [4, 2], [0, 2]]
  top_depth_m: 0.0
  bottom_depth_m: 3.0
net_appearance: {mesh_size_m: 0.025, twine_diameter_m: 0.003, reflectance: 0.5}
)";

WorldSpec parse(const std::string& extra) { return parse_world_spec(io::YamlNode::parse_string(std::string(kNet) + extra, "w.yaml")); }

std::string error_of(const std::string& extra) {
  try {
    parse(extra);
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(NetDamage, ExplicitListIsParsedWithIds) {
  const WorldSpec w = parse(R"(net_damage:
  - {kind: hole, arc_m: 1.5, depth_m: 1.0, size_m: 0.1}
  - {kind: torn_twine, arc_m: 5.0, depth_m: 2.0, angle_deg: 90}
  - {kind: fouling, arc_m: 11.5, depth_m: 0.2, size_m: 0.8, density: 0.6}
)");
  ASSERT_EQ(w.net_damage.size(), 3u);
  EXPECT_EQ(w.net_damage[0].id, 1);
  EXPECT_EQ(w.net_damage[0].kind, NetDamageKind::kHole);
  EXPECT_DOUBLE_EQ(w.net_damage[0].size_m, 0.1);
  EXPECT_DOUBLE_EQ(w.net_damage[0].density, 1.0);
  EXPECT_EQ(w.net_damage[1].kind, NetDamageKind::kTornTwine);
  EXPECT_DOUBLE_EQ(w.net_damage[1].size_m, 0.025);  // one mesh by default
  EXPECT_NEAR(w.net_damage[1].angle_rad, M_PI / 2, 1e-12);
  EXPECT_EQ(w.net_damage[2].id, 3);
  EXPECT_DOUBLE_EQ(w.net_damage[2].density, 0.6);
  EXPECT_FALSE(w.net_damage_draw.has_value());
}

TEST(NetDamage, BadEntriesNameFileLineAndKey) {
  EXPECT_NE(error_of("net_damage:\n  - {kind: hole, arc_m: 12.5, depth_m: 1, size_m: 0.1}\n").find("w.yaml:8: net_damage[0].arc_m: is off the net"),
            std::string::npos)
      << error_of("net_damage:\n  - {kind: hole, arc_m: 12.5, depth_m: 1, size_m: 0.1}\n");
  EXPECT_NE(error_of("net_damage:\n  - {kind: hole, arc_m: 1, depth_m: 3.5, size_m: 0.1}\n").find("depth_m: is outside the net's depths"),
            std::string::npos);
  EXPECT_NE(error_of("net_damage:\n  - {kind: hole, arc_m: 1, depth_m: 1, size_m: -0.1}\n").find("size_m"), std::string::npos);
  EXPECT_NE(error_of("net_damage:\n  - {kind: hole, arc_m: 1, depth_m: 2.95, size_m: 0.2}\n").find("reaches beyond the net's depths"),
            std::string::npos);
  EXPECT_NE(error_of("net_damage:\n  - {kind: hole, arc_m: 1, depth_m: 1, size_m: 0.1, density: 0.5}\n").find("density: is only for fouling"),
            std::string::npos);
  EXPECT_NE(error_of("net_damage:\n  - {kind: rip, arc_m: 1, depth_m: 1, size_m: 0.1}\n").find("kind"), std::string::npos);
  EXPECT_NE(error_of("net_damage:\n  - {kind: fouling, arc_m: 1, depth_m: 1, size_m: 0.5}\n").find("density"), std::string::npos);
  EXPECT_NE(error_of("net_damage_draw: {depth_m: [1, 4]}\n").find("net_damage_draw.depth_m"), std::string::npos);
  EXPECT_NE(error_of("net_damage_draw: {holes: {count: 2, size_m: [0.5, 0.1]}}\n").find("size_m: the first value"),
            std::string::npos);
  EXPECT_NE(error_of("net_damage_draw: {holes: {count: 2}, colour: red}\n").find("colour"), std::string::npos);
}

const char* kDraw = R"(net_damage:
  - {kind: hole, arc_m: 1.5, depth_m: 1.0, size_m: 0.1}
net_damage_draw:
  holes: {count: 20, size_m: [0.02, 0.5]}
  torn_twines: {count: 5}
  fouling: {count: 4, size_m: [0.2, 1.0], density: [0.3, 0.9]}
  depth_m: [0.5, 2.5]
)";

TEST(NetDamage, DrawIsPerSeedWithinItsRangesAfterTheList) {
  const WorldSpec w = parse(kDraw);
  const auto a = draw_net_damage(w, 7), b = draw_net_damage(w, 7), c = draw_net_damage(w, 8);
  ASSERT_EQ(a.size(), 1u + 20u + 5u + 4u);
  EXPECT_EQ(a[0].id, 1);
  EXPECT_DOUBLE_EQ(a[0].arc_m, 1.5);  // the explicit list first, unchanged
  std::set<int> ids;
  int holes = 0, torn = 0, foul = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const NetDamage& d = a[i];
    EXPECT_TRUE(ids.insert(d.id).second);
    EXPECT_DOUBLE_EQ(d.arc_m, b[i].arc_m);
    EXPECT_DOUBLE_EQ(d.size_m, b[i].size_m);
    EXPECT_GE(d.arc_m, 0.0);
    EXPECT_LT(d.arc_m, 12.0);
    if (i == 0) continue;
    EXPECT_GE(d.depth_m, 0.5);
    EXPECT_LE(d.depth_m, 2.5);
    if (d.kind == NetDamageKind::kHole) {
      ++holes;
      EXPECT_GE(d.size_m, 0.02);
      EXPECT_LE(d.size_m, 0.5);
    } else if (d.kind == NetDamageKind::kTornTwine) {
      ++torn;
      EXPECT_DOUBLE_EQ(d.size_m, 0.025);
    } else {
      ++foul;
      EXPECT_GE(d.density, 0.3);
      EXPECT_LE(d.density, 0.9);
    }
  }
  EXPECT_EQ(holes, 20);
  EXPECT_EQ(torn, 5);
  EXPECT_EQ(foul, 4);
  bool differs = false;
  for (std::size_t i = 1; i < a.size(); ++i) differs |= a[i].arc_m != c[i].arc_m;
  EXPECT_TRUE(differs);
  // Log-uniform hole sizes: about half below the geometric mean of the range (0.1 m).
  int small = 0;
  for (const auto& d : a) small += (d.kind == NetDamageKind::kHole && d.size_m < 0.1) ? 1 : 0;
  EXPECT_GE(small, 5);
}

TEST(NetDamage, TheDrawUsesItsOwnStream) {
  // The same seed's perturbation draw is the same with and without damage to draw.
  SimWorld design = load_sim_world("sea-cage");
  design.perturbations.enabled = true;
  SimWorld damaged = design;
  damaged.world.net_damage_draw = NetDamageDrawSpec{};
  damaged.world.net_damage_draw->holes = 10;
  PerturbationDraw da, db;
  draw_true_world(design, 5, &da);
  draw_true_world(damaged, 5, &db);
  ASSERT_FALSE(da.values.empty());
  ASSERT_EQ(da.values.size(), db.values.size());
  for (std::size_t i = 0; i < da.values.size(); ++i) EXPECT_EQ(da.values[i], db.values[i]);
  // And it is PerturbationRng's stream "net_damage".
  std::mt19937_64 rng = PerturbationRng(5).stream(kNetDamageStream);
  const auto want = draw_net_damage(*damaged.world.net_damage_draw, damaged.world.net,
                                    damaged.world.net_appearance.mesh_size_m, rng, 1);
  const auto got = draw_net_damage(damaged.world, 5);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_DOUBLE_EQ(got[i].arc_m, want[i].arc_m);
}

// ---- the renderer's damaged mesh ----

using internal::DamageLook;
using internal::NetShape;
using internal::PanelDamage;

// The damaged mesh's twine indicator at a point, written out directly from the rules in
// net_damage_kernel.hpp (no fouling): twine bands [0, w) every p in s and t, a vertical segment
// below knot (k, j) removed when a hole's disc holds its midpoint, and so on.
bool twine_at(float s, float t, float p, float w, const std::vector<PanelDamage>& items) {
  const int k = static_cast<int>(std::floor(s / p)), j = static_cast<int>(std::floor(t / p));
  const float fs = s - k * p, ft = t - j * p;
  const bool in_s = fs < w, in_t = ft < w;
  if (!in_s && !in_t) return false;
  double ms, mt;  // the midpoint of the segment or knot holding the point
  bool knot = in_s && in_t, vertical = in_s;
  if (knot) {
    ms = k * p + 0.5 * w;
    mt = j * p + 0.5 * w;
  } else if (vertical) {
    ms = k * p + 0.5 * w;
    mt = j * p + 0.5 * (w + p);
  } else {
    ms = k * p + 0.5 * (w + p);
    mt = j * p + 0.5 * w;
  }
  for (const auto& d : items) {
    const double es = ms - d.s, et = mt - d.t;
    if (d.kind == NetDamageKind::kHole && es * es + et * et < d.r * d.r) return false;
    if (d.kind == NetDamageKind::kTornTwine && !knot) {
      const double along = es * d.ds + et * d.dt, across = -es * d.dt + et * d.ds;
      const bool crosses = vertical ? std::abs(d.ds) >= std::abs(d.dt) : std::abs(d.dt) > std::abs(d.ds);
      if (crosses && std::abs(along) < std::max<double>(d.r, 0.5 * p) && std::abs(across) < 0.5 * p) return false;
    }
  }
  return true;
}

TEST(NetDamageKernel, CoverageMatchesANumericalIntegralOfTheDamagedMesh) {
  const float p = 0.025f, w = 0.003f;
  const NetShape q{4.0f, 3.0f, p, 1.0f / p, w};
  const DamageLook look{0.5f, 0.15f};
  std::vector<PanelDamage> items(2);
  items[0].kind = NetDamageKind::kHole;
  items[0].s = 1.0f;
  items[0].t = 1.0f;
  items[0].r = 0.06f;
  items[1].kind = NetDamageKind::kTornTwine;
  items[1].s = 1.2f;
  items[1].t = 1.0f;
  items[1].r = 0.5f * p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> pos(0.9f, 1.25f), size(0.002f, 0.03f);
  double worst = 0;
  int removed_seen = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const float s0 = pos(rng), t0 = 0.9f + (pos(rng) - 0.9f) * 0.6f, ds = size(rng), dt = size(rng);
    float prem = 0;
    const float a = internal::damaged_net_pixel(q, look, items.data(), 2, s0, s0 + ds, t0, t0 + dt, 1.0f, &prem);
    // Midpoint rule on a 400 x 400 grid.
    int hits = 0;
    const int n = 400;
    for (int jy = 0; jy < n; ++jy)
      for (int ix = 0; ix < n; ++ix) hits += twine_at(s0 + (ix + 0.5f) * ds / n, t0 + (jy + 0.5f) * dt / n, p, w, items) ? 1 : 0;
    const double want = static_cast<double>(hits) / (n * n);
    const float clean_s = internal::twine_coverage(s0, s0 + ds, p, 1 / p, w, 1 / ds);
    const float clean_t = internal::twine_coverage(t0, t0 + dt, p, 1 / p, w, 1 / dt);
    if (a < 1 - (1 - clean_s) * (1 - clean_t) - 1e-3f) ++removed_seen;
    worst = std::max(worst, std::abs(a - want));
    EXPECT_NEAR(prem, a * 0.5f, 1e-6f);
  }
  EXPECT_LT(worst, 0.006);        // the integral's own resolution: 1/400 of a footprint side, twice
  EXPECT_GT(removed_seen, 40);    // the footprints do fall on removed twine (64 of 400 here)
}

TEST(NetDamageKernel, FoulingThickensAndDarkensTheTwine) {
  const float p = 0.025f, w = 0.003f;
  const NetShape q{4.0f, 3.0f, p, 1.0f / p, w};
  const DamageLook look{0.5f, 0.1f};
  PanelDamage f;
  f.kind = NetDamageKind::kFouling;
  f.s = 1.0f;
  f.t = 1.0f;
  f.r = 0.3f;
  f.density = 0.6f;
  // A footprint of exactly one mesh at the centre: covered fraction = density; albedo fully fouled.
  float prem = 0;
  const float a = internal::damaged_net_pixel(q, look, &f, 1, 1.0f - 0.5f * p, 1.0f + 0.5f * p, 1.0f - 0.5f * p,
                                              1.0f + 0.5f * p, 1.0f, &prem);
  EXPECT_NEAR(a, 0.6f, 2e-3f);
  EXPECT_NEAR(prem, a * 0.1f, 1e-5f);
  // Outside the patch: the clean mesh, 1 - (1 - w/p)^2.
  const float c = internal::damaged_net_pixel(q, look, &f, 1, 2.0f, 2.0f + p, 1.0f, 1.0f + p, 1.0f, &prem);
  EXPECT_NEAR(c, 1 - (1 - w / p) * (1 - w / p), 1e-4f);
  EXPECT_NEAR(prem, c * 0.5f, 1e-6f);
}

// ---- whole frames ----

WorldSpec panel_world() {
  WorldSpec w;
  w.tank = TankSpec{6.0, 6.0, 4.0};
  w.seabed_depth_m = 4.0;
  w.net.polygon_W_m = {{1, 1}, {5, 1}, {5, 5}, {1, 5}};
  w.net.top_depth_m = 0.2;
  w.net.bottom_depth_m = 3.8;
  w.net_appearance = NetAppearance{0.0275, 0.003, 0.55, 0.15};
  return w;
}

TEST(NetDamageRender, DamageOutOfViewChangesNoByteAndAHoleShowsWhatIsBehind) {
  const vision::CameraModel cam = camera_test::example_camera();
  CameraSimParams params = CameraSimParams::clear_water();
  WorldSpec clean = panel_world();
  WorldSpec damaged = clean;
  // Panel 0 runs along x at y = 1 (arc 0..4); a hole of 0.3 m at arc 2 m, 2 m deep; damage on panel 2 too.
  NetDamage hole;
  hole.kind = NetDamageKind::kHole;
  hole.arc_m = 2.0;
  hole.depth_m = 2.0;
  hole.size_m = 0.3;
  damaged.net_damage.push_back(hole);
  NetDamage far = hole;
  far.arc_m = 10.0;
  damaged.net_damage.push_back(far);
  WorldSpec no_net = clean;
  no_net.net.polygon_W_m.clear();
  const CameraRenderer rc(clean, cam, params), rd(damaged, cam, params), rn(no_net, cam, params);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  // Looking at the hole from 1.5 m inside the cage.
  const Pose3 at_hole = camera_test::look_at({3.0, 2.5, 2.0}, {3.0, 1.0, 2.0});
  const ImageU8 c = rc.render(at_hole, zero, zero, 1), d = rd.render(at_hole, zero, zero, 1),
                n = rn.render(at_hole, zero, zero, 1);
  // Away from the hole, looking at another stretch of panel 0 (the hole's box out of view): same bytes.
  const Pose3 away = camera_test::look_at({1.8, 1.6, 1.0}, {1.8, 1.0, 1.0});
  EXPECT_EQ(rc.render(away, zero, zero, 1).pixels, rd.render(away, zero, zero, 1).pixels);
  // The hole's centre (the image centre): with the net removed there, the view is the no-net view.
  const int W = c.width, H = c.height;
  int differs_clean = 0, max_from_no_net = 0;
  for (int y = H / 2 - 20; y <= H / 2 + 20; ++y)
    for (int x = W / 2 - 20; x <= W / 2 + 20; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      differs_clean += c.pixels[i] != d.pixels[i] ? 1 : 0;
      max_from_no_net = std::max(max_from_no_net, std::abs(int(d.pixels[i]) - int(n.pixels[i])));
    }
  EXPECT_GT(differs_clean, 300);     // the twine was there
  EXPECT_LE(max_from_no_net, 1);     // and is gone (0.3 m at 1.5 m: 80 px across; +-20 px is inside)
  // Far from the hole in the same frame: the clean bytes.
  for (int x = 0; x < 40; ++x) EXPECT_EQ(c.pixels[static_cast<std::size_t>(H / 2) * W + x], d.pixels[static_cast<std::size_t>(H / 2) * W + x]);
}

}  // namespace
}  // namespace netpen::sim
