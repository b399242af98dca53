// Stage 4 of the renderer, the sensor (sensors/internal/sensor.hpp): the inverse-CDF knots against
// known normal quantiles and unit variance; noise of the configured variance over many pixels (read
// noise alone, and shot + read); rounding and clamping without noise; vignetting against cos^n of the
// pixel's off-axis angle; the frame key.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_set>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/sim/sensors/internal/lens_rays.hpp"
#include "netpen/sim/sensors/internal/sensor.hpp"

namespace netpen::sim::internal {
namespace {

const LensRays& pinhole_rays() {
  static const LensRays rays = undistorted_rays(camera_test::example_camera(false));
  return rays;
}

TEST(CameraSensor, KnotsAreNormalQuantilesWithUnitVariance) {
  const std::vector<float> k = normal_knots();
  ASSERT_EQ(k.size(), static_cast<std::size_t>(kNormalCells + 1));
  for (std::size_t i = 0; i + 1 < k.size(); ++i) EXPECT_LT(k[i], k[i + 1]) << i;
  for (std::size_t i = 0; i < k.size(); ++i) EXPECT_EQ(k[i], -k[k.size() - 1 - i]) << i;
  // Variance of the piecewise-uniform density (each cell mass 1/N, uniform between its knots).
  double var = 0;
  for (int i = 0; i < kNormalCells; ++i) {
    const double a = k[i], b = k[i + 1];
    var += (a * a + a * b + b * b) / 3;
  }
  EXPECT_NEAR(var / kNormalCells, 1.0, 1e-6);
  // Inner knots are quantiles up to the unit-variance scale (which differs from 1 by the tails' cut):
  // against reference values of the standard normal's quantile function at dyadic probabilities, and
  // every inner knot against the normal CDF (std::erfc).
  const double scale = k[3 * kNormalCells / 4] / 0.6744897501960817;  // Phi^-1(0.75)
  EXPECT_NEAR(scale, 1.0, 2e-3);
  EXPECT_NEAR(k[7 * kNormalCells / 8] / scale, 1.1503493803760079, 1e-5);     // Phi^-1(0.875)
  EXPECT_NEAR(k[15 * kNormalCells / 16] / scale, 1.5341205443525463, 1e-5);   // Phi^-1(0.9375)
  EXPECT_NEAR(k[31 * kNormalCells / 32] / scale, 1.8627318674216515, 1e-5);   // Phi^-1(0.96875)
  EXPECT_NEAR(k[63 * kNormalCells / 64] / scale, 2.1538746940614562, 1e-5);   // Phi^-1(0.984375)
  double worst = 0;
  for (int i = 1; i < kNormalCells; ++i) {
    const double cdf = 0.5 * std::erfc(-(k[i] / scale) / std::sqrt(2.0));
    worst = std::max(worst, std::abs(cdf - static_cast<double>(i) / kNormalCells) * kNormalCells);
  }
  EXPECT_LT(worst, 1e-3);  // in cells: float knots
  EXPECT_EQ(k[kNormalCells / 2], 0.0f);
  // The end knots bound the draws at about 3.9 sigma.
  EXPECT_GT(k.back(), 3.8f);
  EXPECT_LT(k.back(), 4.0f);
}

struct Moments {
  double mean, var;
};

Moments moments(const ImageU8& img) {
  double s = 0, s2 = 0;
  for (const auto p : img.pixels) s += p, s2 += double(p) * p;
  const double n = static_cast<double>(img.pixels.size());
  return {s / n, s2 / n - (s / n) * (s / n)};
}

// A flat radiance that the gain maps to `dn` (no vignetting).
cv::Mat flat(double dn, const CameraSimParams& p) {
  return cv::Mat(480, 640, CV_32F, cv::Scalar(static_cast<float>(dn / p.white_level_dn)));
}

TEST(CameraSensor, NoiseHasTheConfiguredVarianceOverManyPixels) {
  // Read noise alone: var = sigma^2 + 1/12 (the rounding of a continuous value to integers).
  {
    CameraSimParams p = CameraSimParams::clear_water();
    p.read_noise_dn = 2.0;
    const Sensor s(p, pinhole_rays());
    ASSERT_TRUE(s.noisy());
    const Moments m = moments(s.expose(flat(100.3, p), 7));
    EXPECT_NEAR(m.mean, 100.3, 0.02);
    EXPECT_NEAR(m.var, 4.0 + 1.0 / 12, 0.05);  // 307 200 pixels: sd of the variance estimate ~0.011
  }
  // Shot + read: var = DN / gain + read^2 + 1/12, the shot noise from the integer DN below the signal.
  {
    CameraSimParams p = CameraSimParams::clear_water();
    p.read_noise_dn = 1.0;
    p.gain_e_per_dn = 4.0;
    const Sensor s(p, pinhole_rays());
    const Moments m = moments(s.expose(flat(120.5, p), 8));
    EXPECT_NEAR(m.mean, 120.5, 0.03);
    EXPECT_NEAR(m.var, 120.0 / 4.0 + 1.0 + 1.0 / 12, 0.3);  // sd of the estimate ~0.08
  }
}

TEST(CameraSensor, WithoutNoiseRoundsHalfUpAndClamps) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.white_level_dn = 200.0;
  const Sensor s(p, pinhole_rays());
  EXPECT_FALSE(s.noisy());
  cv::Mat r(480, 640, CV_32F);
  const float values_dn[] = {-5.0f, 0.25f, 0.75f, 10.25f, 10.75f, 199.75f, 254.75f, 300.0f};
  const int expected[] = {0, 0, 1, 10, 11, 200, 255, 255};
  for (int i = 0; i < r.cols * r.rows; ++i) r.ptr<float>()[i] = values_dn[i % 8] / 200.0f;
  const ImageU8 img = s.expose(r, 0);
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  for (std::size_t i = 0; i < img.pixels.size(); i += 37) EXPECT_EQ(img.pixels[i], expected[i % 8]) << i;
}

TEST(CameraSensor, VignettingIsCosToTheNOfTheOffAxisAngle) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.vignetting_exponent = 4.0;
  p.white_level_dn = 210.0;
  const Sensor s(p, pinhole_rays());
  const auto K = camera_test::example_camera(false).intrinsics();
  for (int j = 0; j < 480; j += 53) {
    for (int i = 0; i < 640; i += 71) {
      const double theta = std::atan(std::hypot((i - K.cx) / K.fx, (j - K.cy) / K.fy));
      EXPECT_NEAR(s.gain().at<float>(j, i), 210.0 * std::pow(std::cos(theta), 4.0), 1e-4);
    }
  }
}

TEST(CameraSensor, FrameKeysDifferPerFrameAndScenarioAndTheHashIsABijection) {
  const std::uint64_t a = scenario_noise_key(0), b = scenario_noise_key(1);
  EXPECT_NE(a, b);
  std::unordered_set<std::uint64_t> keys;
  for (std::uint64_t f = 0; f < 1000; ++f) {
    for (const std::uint64_t s : {a, b}) {
      const NoiseKey k = frame_noise_key(f, s);
      keys.insert((std::uint64_t{k.k2} << 32) | k.k1);
    }
  }
  EXPECT_EQ(keys.size(), 2000u);
  // lowbias32 is a bijection: no two of 2^20 consecutive inputs collide.
  std::vector<std::uint32_t> h(1u << 20);
  for (std::uint32_t i = 0; i < h.size(); ++i) h[i] = mix32(i + 0x9e3779b9u);
  std::sort(h.begin(), h.end());
  EXPECT_EQ(std::adjacent_find(h.begin(), h.end()), h.end());
  // Same frame seed, same bytes; another frame seed, other noise.
  CameraSimParams p = CameraSimParams::clear_water();
  p.read_noise_dn = 1.5;
  const Sensor s(p, pinhole_rays());
  const cv::Mat r = flat(90.0, p);
  EXPECT_EQ(s.expose(r, 3).pixels, s.expose(r, 3).pixels);
  EXPECT_NE(s.expose(r, 3).pixels, s.expose(r, 4).pixels);
}

}  // namespace
}  // namespace netpen::sim::internal
