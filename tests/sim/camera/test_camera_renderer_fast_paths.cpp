// The renderer's fast paths against independent derivations: the sensor noise (a counter-based hash
// through an inverse normal CDF) against the normal distribution and for independence between frames
// and pixels; the background slab exit (camera inside the tank) against a double-precision ray-box
// intersection; the separable defocus + motion blur pass against the two filters applied in turn.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"

namespace netpen::sim {
namespace {

using camera_test::example_camera;
using camera_test::example_world;
using camera_test::look_at;

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

// An empty tank whose every face has one albedo, no texture: a flat field of `dn` DN (no vignetting).
struct FlatField {
  WorldSpec world;
  CameraSimParams params;
  Pose3 X_WC;
};

FlatField flat_field(double dn, double read_noise_dn) {
  FlatField f;
  f.world.tank = TankSpec{4.0, 3.0, 2.0};
  f.world.seabed_depth_m = 2.0;
  f.params = CameraSimParams::clear_water();
  f.params.texture_contrast = 0.0;
  f.params.wall = f.params.floor = f.params.surface = dn / f.params.white_level_dn;
  f.params.read_noise_dn = read_noise_dn;
  f.X_WC = look_at(Eigen::Vector3d(1.0, 1.5, 1.0), Eigen::Vector3d(4.0, 1.5, 1.0));
  return f;
}

std::vector<double> centred(const ImageU8& img, double mean) {
  std::vector<double> v(img.pixels.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = img.pixels[i] - mean;
  return v;
}

// Correlation coefficient of a[i] and b[i + shift] over the overlap.
double correlation(const std::vector<double>& a, const std::vector<double>& b, std::size_t shift) {
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i + shift < a.size(); ++i) {
    ab += a[i] * b[i + shift];
    aa += a[i] * a[i];
    bb += b[i + shift] * b[i + shift];
  }
  return ab / std::sqrt(aa * bb);
}

TEST(CameraRendererNoise, ReadNoiseIsNormalWithTheConfiguredSigma) {
  // sigma 20 DN about 128 DN: 8-bit rounding adds 1/12 to the variance; clipping is > 6 sigma away.
  const double sigma = 20.0, mean = 128.0;
  const FlatField f = flat_field(mean, sigma);
  const CameraRenderer r(f.world, example_camera(false), f.params);
  const ImageU8 img = r.render(f.X_WC, kZero, kZero, f.params.frame_seed(1));
  const double n = static_cast<double>(img.pixels.size());
  double s1 = 0, s2 = 0, s4 = 0, in1 = 0, in2 = 0, out3 = 0;
  for (const auto p : img.pixels) {
    const double d = p - mean;  // rounding is floor(x + 0.5), so the mean stays at 128
    s1 += d;
    s2 += d * d;
    s4 += d * d * d * d;
    const double z = std::abs(d) / sigma;
    in1 += z < 1.0 ? 1 : 0;
    in2 += z < 2.0 ? 1 : 0;
    out3 += z > 3.0 ? 1 : 0;
  }
  const double var = s2 / n - (s1 / n) * (s1 / n);
  EXPECT_NEAR(s1 / n, 0.0, 0.15);                              // standard error 0.036
  EXPECT_NEAR(var, sigma * sigma + 1.0 / 12.0, 0.01 * sigma * sigma);  // standard error 0.26 %
  EXPECT_NEAR(s4 / n / (var * var), 3.0, 0.05);                // kurtosis of a normal (std. error 0.009)
  // Normal probabilities of the rounded values: |round(sigma z)| < k sigma  <=>  |z| < k - 0.5 / sigma.
  // Tolerances: four binomial standard errors.
  const auto p_within = [&](double k) { return std::erf((k - 0.5 / sigma) / std::sqrt(2.0)); };
  EXPECT_NEAR(in1 / n, p_within(1.0), 0.0034);
  EXPECT_NEAR(in2 / n, p_within(2.0), 0.0015);
  EXPECT_NEAR(out3 / n, std::erfc((3.0 + 0.5 / sigma) / std::sqrt(2.0)), 0.0004);
}

TEST(CameraRendererNoise, FramesAndPixelsAreIndependent) {
  const double sigma = 10.0, mean = 128.0;
  const FlatField f = flat_field(mean, sigma);
  const CameraRenderer r(f.world, example_camera(false), f.params);
  // Consecutive frames, and seeds that differ by the old noise table's length (2^19) and by one bit.
  const std::vector<std::uint64_t> seeds = {f.params.frame_seed(1), f.params.frame_seed(2), 7, 7 + (1u << 19),
                                            7 ^ (1ull << 40)};
  std::vector<std::vector<double>> frames;
  for (const auto s : seeds) frames.push_back(centred(r.render(f.X_WC, kZero, kZero, s), mean));
  // A correlation's standard error is 1 / sqrt(307200) = 0.0018.
  const double limit = 0.01;
  for (std::size_t a = 0; a < frames.size(); ++a) {
    // Neighbours in a row and in a column, within one frame.
    EXPECT_LT(std::abs(correlation(frames[a], frames[a], 1)), limit);
    EXPECT_LT(std::abs(correlation(frames[a], frames[a], 640)), limit);
    for (std::size_t b = a + 1; b < frames.size(); ++b) {
      // Not the same noise, nor a shifted copy of it (shifts along the row, by rows, and odd strides).
      for (const std::size_t shift : {0u, 1u, 2u, 3u, 5u, 17u, 64u, 639u, 640u, 641u, 1280u, 4099u, 65536u}) {
        EXPECT_LT(std::abs(correlation(frames[a], frames[b], shift)), limit) << a << " " << b << " " << shift;
        EXPECT_LT(std::abs(correlation(frames[b], frames[a], shift)), limit) << a << " " << b << " " << shift;
      }
    }
  }
}

TEST(CameraRendererNoise, ShotNoiseVarianceFollowsTheSignal) {
  // var = DN / gain (+ 1/12 for rounding), at two levels.
  for (const double mean : {40.0, 160.0}) {
    FlatField f = flat_field(mean, 0.0);
    f.params.gain_e_per_dn = 2.0;
    const CameraRenderer r(f.world, example_camera(false), f.params);
    const ImageU8 img = r.render(f.X_WC, kZero, kZero, 5);
    double s1 = 0, s2 = 0;
    for (const auto p : img.pixels) {
      s1 += p;
      s2 += double(p) * p;
    }
    const double n = static_cast<double>(img.pixels.size());
    const double var = s2 / n - (s1 / n) * (s1 / n);
    EXPECT_NEAR(s1 / n, mean, 0.1);
    EXPECT_NEAR(var, mean / 2.0 + 1.0 / 12.0, 0.02 * mean / 2.0) << mean;
  }
}

// Range from c along d to the inside of the box [0, size]: the nearest exit, in double.
double box_exit(const Eigen::Vector3d& c, const Eigen::Vector3d& d, const Eigen::Vector3d& size, int* axis,
                bool* far_side) {
  double best = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) continue;
    const double t = ((d[a] > 0 ? size[a] : 0.0) - c[a]) / d[a];
    if (t < best) {
      best = t;
      *axis = a;
      *far_side = d[a] > 0;
    }
  }
  return best * d.norm();
}

TEST(CameraRendererBackground, InsideTheTankMatchesRayBoxIntersection) {
  // Looking into a bottom corner of the tank, so walls, floor and (for the second pose) the surface
  // are in view. Each face has its own albedo; attenuation makes the radiance depend on the range:
  // L = a_face exp(-c r). Checked at pixels where every ray within 12 px (three coarse-grid steps)
  // hits the same face: there the bilinear upsampling only interpolates the smooth range.
  WorldSpec world;
  world.tank = TankSpec{4.0, 3.0, 2.0};
  world.seabed_depth_m = 2.0;
  auto params = CameraSimParams::clear_water();
  params.texture_contrast = 0.0;
  params.water_type = WaterType::kCustom;
  params.attenuation_per_m = 0.3;
  params.wall = 0.45;
  params.floor = 0.3;
  params.surface = 0.9;
  const auto cam = example_camera(true);
  const CameraRenderer r(world, cam, params);
  const Eigen::Vector3d size(4.0, 3.0, 2.0);
  const auto albedo = [&](int axis, bool far_side) {
    return axis < 2 ? params.wall : (far_side ? params.floor : params.surface);
  };
  for (const auto& [eye, target] : {std::pair{Eigen::Vector3d(1.0, 1.0, 1.2), Eigen::Vector3d(4.0, 3.0, 2.0)},
                                    std::pair{Eigen::Vector3d(3.0, 2.5, 0.6), Eigen::Vector3d(0.0, 0.0, 0.0)}}) {
    const Pose3 X_WC = look_at(eye, target);
    SceneBuffers scene;
    r.render_scene(X_WC, &scene);
    // The face every ray on a 3 px grid hits (one undistortion per grid point).
    constexpr int kStep = 3, kGw = 640 / kStep, kGh = 480 / kStep;
    std::vector<int> face(kGw * kGh);
    std::vector<double> range(kGw * kGh);
    for (int gy = 0; gy < kGh; ++gy) {
      for (int gx = 0; gx < kGw; ++gx) {
        int a = -1;
        bool s = false;
        range[gy * kGw + gx] =
            box_exit(eye, X_WC.linear() * cam.ray_C(Eigen::Vector2d(gx * kStep, gy * kStep)), size, &a, &s);
        face[gy * kGw + gx] = 2 * a + (s ? 1 : 0);
      }
    }
    int checked = 0;
    double worst = 0;
    std::vector<int> faces_seen(6, 0);
    for (int gy = 4; gy < kGh - 4; ++gy) {
      for (int gx = 4; gx < kGw - 4; ++gx) {
        const int f = face[gy * kGw + gx];
        bool one_face = true;
        for (int dy = -4; dy <= 4; dy += 2)
          for (int dx = -4; dx <= 4; dx += 2) one_face = one_face && face[(gy + dy) * kGw + gx + dx] == f;
        if (!one_face) continue;
        const double expected = albedo(f / 2, f % 2 == 1) * std::exp(-0.3 * range[gy * kGw + gx]);
        const double got = scene.radiance.at<float>(gy * kStep, gx * kStep);
        worst = std::max(worst, std::abs(got - expected) / expected);
        ++checked;
        ++faces_seen[f];
      }
    }
    // Bilinear interpolation of the range over 4 px and the 2.4 mm range bins: well under 0.5 %.
    EXPECT_LT(worst, 5e-3);
    EXPECT_GT(checked, 10000);
    const int faces = static_cast<int>(std::count_if(faces_seen.begin(), faces_seen.end(), [](int c) { return c > 100; }));
    EXPECT_GE(faces, 3);
    std::printf("background vs ray-box: %d px, %d faces, worst relative error %.2e\n", checked, faces, worst);
  }
}

TEST(CameraRendererSensor, DefocusAndRowMotionInOnePassMatchTheFiltersInTurn) {
  // Sideways motion makes a one-row motion kernel, which the renderer folds into the defocus
  // Gaussian's row kernel. Expected: cv::GaussianBlur, then the motion path splatted as documented
  // (4 L + 1 steps along a line of L px, bilinear) with cv::filter2D, then 8-bit rounding.
  WorldSpec world = example_world(0.1, true);
  auto params = CameraSimParams::clear_water();
  params.defocus_sigma_px = 0.7;
  params.exposure_s = 0.01;
  const auto cam = example_camera(false);
  const CameraRenderer r(world, cam, params);
  const Pose3 X_WC = look_at(Eigen::Vector3d(3.0, 1.4, 0.95), Eigen::Vector3d(4.0, 1.5, 1.0));
  for (const Eigen::Vector3d& v_C : {Eigen::Vector3d(1.0, 0, 0), Eigen::Vector3d(0, 0.8, 0)}) {
    SceneBuffers scene;
    r.render_scene(X_WC, &scene);
    const double L = r.motion_blur_px(v_C, kZero, scene.centre_range_m);
    ASSERT_GT(L, 2.0);
    cv::Mat expected;
    cv::GaussianBlur(scene.radiance, expected, cv::Size(), 0.7, 0, cv::BORDER_REPLICATE);
    const int half = static_cast<int>(std::ceil(L / 2)) + 1;
    const int steps = static_cast<int>(std::ceil(4 * L)) + 1;
    const bool along_x = v_C.x() != 0;
    cv::Mat k = cv::Mat::zeros(along_x ? 1 : 2 * half + 2, along_x ? 2 * half + 2 : 1, CV_32F);
    for (int s = 0; s < steps; ++s) {
      const double p = half + ((s + 0.5) / steps - 0.5) * L;  // the path is symmetric: sign-free
      const int p0 = static_cast<int>(std::floor(p));
      k.at<float>(along_x ? 0 : p0, along_x ? p0 : 0) += static_cast<float>(1 - (p - p0));
      k.at<float>(along_x ? 0 : p0 + 1, along_x ? p0 + 1 : 0) += static_cast<float>(p - p0);
    }
    k /= cv::sum(k)[0];
    cv::filter2D(expected, expected, -1, k, cv::Point(along_x ? half : 0, along_x ? 0 : half), 0, cv::BORDER_REPLICATE);
    const ImageU8 img = r.apply_sensor(scene, X_WC, v_C, kZero, 1);
    int differ = 0, worst = 0, n = 0;
    for (int y = 16; y < 480 - 16; ++y) {
      for (int x = 16; x < 640 - 16; ++x) {
        const float e = expected.at<float>(y, x) * static_cast<float>(params.white_level_dn) + 0.5f;
        const int want = static_cast<int>(std::min(std::max(e, 0.0f), 255.0f));
        const int d = std::abs(want - img.pixels[static_cast<std::size_t>(y) * 640 + x]);
        differ += d != 0;
        worst = std::max(worst, d);
        ++n;
      }
    }
    // Only float rounding differs (a one-pixel anchor error would change thousands of edge pixels).
    EXPECT_LE(worst, 1);
    EXPECT_LT(differ, n / 1000);
    std::printf("defocus + motion (%s, %.1f px): %d of %d px differ by 1 DN\n", along_x ? "row" : "column", L, differ, n);
  }
}

}  // namespace
}  // namespace netpen::sim
