// CameraRenderer, bytes pinned: a handful of seeded frames (every code path of the four stages: tank
// slab exit and general background cast, net interior and outline rows, tag fronts, backs and edges,
// Beer-Lambert, lamps, backscatter, forward scatter, defocus, row / column / 2-D motion blur,
// vignetting, shot + read noise) hashed (FNV-1a 64) and compared with the hashes the renderer gave
// before it was split into stages (commit "tests/sim/camera: render hashes pinned", the unsplit
// camera_renderer.cpp). A change that alters a single bit of a render fails here; if the change is
// meant, re-derive the hashes and say why in the commit.
//
// The hashes hold for this toolchain and OpenCV build (Debian 12: GCC 12, OpenCV 4.6): OpenCV's
// filters and resize, libm's exp/pow and cv::RNG all feed the bytes.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"

namespace netpen::sim {
namespace {

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ULL) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::uint64_t hash_image(const ImageU8& img) { return fnv1a(img.pixels.data(), img.pixels.size()); }

std::uint64_t hash_mat(const cv::Mat& m) {
  if (m.empty()) return 0;
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (int y = 0; y < m.rows; ++y) h = fnv1a(m.ptr(y), m.cols * m.elemSize(), h);
  return h;
}

// Every effect on, strong enough to matter at a few metres.
CameraSimParams murky() {
  CameraSimParams p;
  p.seed = 11;
  p.water_type = WaterType::kCustom;
  p.attenuation_per_m = 0.5;
  p.backscatter = 0.2;
  p.ambient = 0.7;
  p.lamp_power = 0.5;
  p.lamp_beam_sigma_deg = 25.0;
  p.forward_scatter_sigma_px = 1.5;
  p.forward_scatter_per_m = 0.2;
  p.defocus_sigma_px = 0.6;
  p.exposure_s = 0.01;
  p.vignetting_exponent = 3.0;
  p.gain_e_per_dn = 4.0;
  p.read_noise_dn = 1.5;
  return p;
}

struct Case {
  const char* name;
  WorldSpec world;
  bool distorted;
  CameraSimParams params;
  Pose3 X_WC;
  Eigen::Vector3d v_C_m_s, w_C_rad_s;
  std::uint64_t frame_seed;
  std::uint64_t scene_hash, image_hash;  // expected; scene = radiance, scatter weight, centre range
};

std::vector<Case> cases() {
  using camera_test::example_world;
  using camera_test::look_at;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  std::vector<Case> c;
  // Clear water, pinhole: geometry and the noiseless sensor only.
  c.push_back({"clear_tags", example_world(), false, CameraSimParams::clear_water(),
               look_at({3.0, 1.45, 0.95}, {4.0, 1.5, 1.0}), zero, zero, 1, 0x4be37558319cd418ULL,
               0x8eb9490403cb6793ULL});
  // Distorted camera, every effect, sway along the image rows (defocus and motion in one pass).
  c.push_back({"murky_sway", example_world(), true, murky(), look_at({2.9, 1.4, 1.0}, {4.0, 1.55, 1.05}),
               {0.2, 0.0, 0.0}, zero, 2, 0x13af0fbf72961257ULL, 0x7fe80e7e0d3653a5ULL});
  // Heave: a path along the columns.
  c.push_back({"murky_heave", example_world(), true, murky(), look_at({2.9, 1.4, 1.0}, {4.0, 1.55, 1.05}),
               {0.0, 0.25, 0.0}, zero, 3, 0x13af0fbf72961257ULL, 0xb0f035359cf3164cULL});
  // Surge, sway and a turn: a 2-D motion kernel.
  c.push_back({"murky_turn", example_world(), true, murky(), look_at({3.2, 1.5, 0.9}, {4.0, 1.45, 1.0}),
               {0.05, 0.1, 0.2}, {0.1, 0.3, 0.05}, 4, 0x27378a19a7867296ULL, 0xf7a6e9722b11dca8ULL});
  // The net up close, oblique (interior and outline rows), tags behind it on the wall.
  {
    WorldSpec w = example_world();
    w.net.polygon_W_m = {Eigen::Vector2d(3.6, 0.5), Eigen::Vector2d(3.6, 2.6)};
    c.push_back({"net_close", w, true, murky(), look_at({3.15, 1.2, 0.8}, {3.6, 1.6, 1.1}), {0.0, 0.05, 0.0},
                 zero, 5, 0x08f4c8add56c9055ULL, 0xed0e7a1d9fc95450ULL});
  }
  // From outside the tank behind the north wall: the general background cast and the tags' backs.
  c.push_back({"outside_backs", example_world(), false, murky(), look_at({5.0, 1.5, 1.0}, {4.0, 1.5, 1.0}), zero,
               zero, 6, 0x351baa61bd5886ddULL, 0x5781852472d94564ULL});
  // Open water over a seabed: no tank, the surface above, the net and tags in front.
  {
    WorldSpec w = example_world();
    w.tank.reset();
    w.seabed_depth_m = 3.0;
    w.net.polygon_W_m = {Eigen::Vector2d(3.8, 0.0), Eigen::Vector2d(3.8, 3.0)};
    c.push_back({"open_water", w, false, murky(), look_at({2.8, 1.5, 0.7}, {4.0, 1.5, 1.6}), {0.1, 0.0, 0.0},
                 {0.0, 0.0, 0.2}, 7, 0x159eda070665a2b1ULL, 0xab2df976dc5eedbdULL});
  }
  return c;
}

TEST(CameraRendererGolden, RendersAreByteIdenticalToThePinnedHashes) {
  for (const Case& k : cases()) {
    SCOPED_TRACE(k.name);
    const CameraRenderer r(k.world, camera_test::example_camera(k.distorted), k.params);
    SceneBuffers scene;
    r.render_scene(k.X_WC, &scene);
    std::uint64_t scene_hash = hash_mat(scene.radiance);
    scene_hash = fnv1a(&scene_hash, sizeof scene_hash, hash_mat(scene.scatter_weight));
    scene_hash = fnv1a(&scene.centre_range_m, sizeof scene.centre_range_m, scene_hash);
    const ImageU8 img = r.render(k.X_WC, k.v_C_m_s, k.w_C_rad_s, k.frame_seed);
    const std::uint64_t image_hash = hash_image(img);
    std::printf("  %-14s scene 0x%016llxULL image 0x%016llxULL  primitives %d\n", k.name,
                static_cast<unsigned long long>(scene_hash), static_cast<unsigned long long>(image_hash),
                scene.primitives_drawn);
    EXPECT_EQ(scene_hash, k.scene_hash);
    EXPECT_EQ(image_hash, k.image_hash);
  }
}

}  // namespace
}  // namespace netpen::sim
