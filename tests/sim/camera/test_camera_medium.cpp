// Stage 2 of the renderer, the medium (sensors/internal/medium.hpp), against the closed forms:
// Beer-Lambert attenuation and backscatter of a uniform patch, the lamps' inverse-square law and its
// cap, the Gaussian beam, open water; compositing leaves uncovered pixels bit for bit; forward scatter
// with zero weight leaves the image unchanged and with weight 1 is the Gaussian blur.
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "netpen/core/angles.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/sim/sensors/internal/lens_rays.hpp"
#include "netpen/sim/sensors/internal/medium.hpp"

namespace netpen::sim::internal {
namespace {

const LensRays& pinhole_rays() {
  static const LensRays rays = undistorted_rays(camera_test::example_camera(false));
  return rays;
}

// The range at the centre of the lookup table's bin that r_m falls in (the table's sample point).
double bin_centre(const Medium& m, double r_m) { return (m.lut_index(static_cast<float>(r_m)) + 0.5) / m.bins_per_m(); }

TEST(CameraMedium, UniformPatchFollowsBeerLambertWithBackscatter) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.attenuation_per_m = 0.8;
  p.backscatter = 0.25;
  p.ambient = 0.6;
  const Medium m(p, pinhole_rays());
  const float albedo = 0.5f;
  for (const double r : {0.05, 0.3, 1.0, 2.5, 7.0, 20.0}) {
    SCOPED_TRACE(r);
    float rad = 0, w = 0;
    m.shade(albedo, static_cast<float>(r), 1.0f, &rad, &w);
    const double rc = bin_centre(m, r);
    const double T = std::exp(-p.attenuation_per_m * rc);
    EXPECT_NEAR(rad, albedo * p.ambient * T + p.backscatter * (1 - T), 2e-7);
    // And at the patch's own range, within the table's bin (80 m / 32768 bins).
    const double Tr = std::exp(-p.attenuation_per_m * r);
    const double slope = p.attenuation_per_m * std::abs(albedo * p.ambient - p.backscatter) * Tr;
    EXPECT_NEAR(rad, albedo * p.ambient * Tr + p.backscatter * (1 - Tr), slope * 80.0 / 32768 + 2e-7);
    EXPECT_EQ(w, 0.0f);  // no forward scatter configured
  }
  // log-linear in range: equal range steps attenuate the direct light by equal factors.
  float a = 0, b = 0, c = 0, w = 0;
  const Medium m0 = [&] {
    CameraSimParams q = p;
    q.backscatter = 0;
    return Medium(q, pinhole_rays());
  }();
  const double r0 = bin_centre(m0, 1.0), step = 256 / m0.bins_per_m();  // whole bins apart
  m0.shade(albedo, static_cast<float>(r0), 0, &a, &w);
  m0.shade(albedo, static_cast<float>(r0 + step), 0, &b, &w);
  m0.shade(albedo, static_cast<float>(r0 + 2 * step), 0, &c, &w);
  EXPECT_NEAR(b / a, std::exp(-p.attenuation_per_m * step), 1e-5);
  EXPECT_NEAR(c / b, std::exp(-p.attenuation_per_m * step), 1e-5);
}

TEST(CameraMedium, LampsFollowTheInverseSquareLawAndItsCap) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.ambient = 0;
  p.lamp_power = 0.7;
  p.lamp_min_range_m = 0.3;
  p.attenuation_per_m = 0.2;
  const Medium m(p, pinhole_rays());
  for (const double r : {0.1, 0.2, 0.5, 1.0, 3.0}) {
    float rad = 0, w = 0;
    m.shade(1.0f, static_cast<float>(r), 1.0f, &rad, &w);
    const double rc = bin_centre(m, r), rr = std::max(rc, p.lamp_min_range_m);
    EXPECT_NEAR(rad, p.lamp_power * std::exp(-2 * p.attenuation_per_m * rc) / (rr * rr), 1e-6 * rad) << r;
  }
  float near = 0, nearer = 0, w = 0;
  m.shade(1.0f, 0.1f, 1.0f, &near, &w);
  m.shade(1.0f, 0.01f, 1.0f, &nearer, &w);
  EXPECT_NEAR(nearer / near, std::exp(-2 * p.attenuation_per_m * (bin_centre(m, 0.01) - bin_centre(m, 0.1))), 1e-5);
}

TEST(CameraMedium, LampBeamIsGaussianInTheOffAxisAngle) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.lamp_beam_sigma_deg = 25.0;
  const vision::CameraModel cam = camera_test::example_camera(false);
  const LensRays& rays = pinhole_rays();
  const Medium m(p, rays);
  const auto& K = cam.intrinsics();
  const double sig = deg_to_rad(p.lamp_beam_sigma_deg);
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{320, 240}, {0, 0}, {639, 100}, {200, 479}}) {
    // Pinhole: the angle off the axis straight from the pixel.
    const double theta = std::atan(std::hypot((i - K.cx) / K.fx, (j - K.cy) / K.fy));
    EXPECT_NEAR(m.lamp_centre()[static_cast<std::size_t>(j) * 640 + i], std::exp(-0.5 * theta * theta / (sig * sig)),
                1e-6);
  }
  for (const float b : m.lamp_coarse()) {
    EXPECT_GT(b, 0.0f);
    EXPECT_LE(b, 1.0f);
  }
}

TEST(CameraMedium, OpenWaterIsTheVeilingLight) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.attenuation_per_m = 0.3;
  p.backscatter = 0.2;
  p.forward_scatter_per_m = 0.1;
  p.forward_scatter_sigma_px = 1.0;
  const Medium m(p, pinhole_rays());
  EXPECT_TRUE(m.forward_scatter());
  float rad = 0, w = 0;
  m.shade(0.9f, kFarRange, 1.0f, &rad, &w);
  EXPECT_FLOAT_EQ(rad, 0.2f);
  EXPECT_EQ(w, 1.0f);
  m.shade(0.9f, 2.0f, 1.0f, &rad, &w);
  EXPECT_NEAR(w, 1 - std::exp(-0.1 * bin_centre(m, 2.0)), 1e-7);
  // Clear water: no veiling light even with backscatter set.
  p.attenuation_per_m = 0;
  const Medium clear(p, pinhole_rays());
  clear.shade(0.9f, kFarRange, 1.0f, &rad, &w);
  EXPECT_EQ(rad, 0.0f);
}

TEST(CameraMedium, CompositeLeavesUncoveredPixelsExactly) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.attenuation_per_m = 0.5;
  p.backscatter = 0.1;
  p.lamp_power = 0.3;
  const Medium m(p, pinhole_rays());
  constexpr int kN = 64;
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> alpha(kN), prem(kN), range(kN), lamp(kN), rad(kN), wgt(kN);
  std::vector<int> bin(kN);
  for (int i = 0; i < kN; ++i) {
    alpha[i] = i % 3 == 0 ? 0.0f : (i % 3 == 1 ? 1.0f : u(rng));
    prem[i] = alpha[i] * 0.6f;
    range[i] = i % 7 == 0 ? -1.0f : 0.2f + 3 * u(rng);
    bin[i] = range[i] > 0 ? m.lut_index(range[i]) : -1;
    lamp[i] = u(rng);
    rad[i] = u(rng);
    wgt[i] = u(rng);
  }
  const std::vector<float> rad0 = rad, wgt0 = wgt;
  EXPECT_TRUE(composite_row(prem.data(), alpha.data(), range.data(), bin.data(), lamp.data(), m.lut(), kN, rad.data(),
                            wgt.data()));
  for (int i = 0; i < kN; ++i) {
    SCOPED_TRACE(i);
    if (alpha[i] == 0 || range[i] <= 0) {
      EXPECT_EQ(std::memcmp(&rad[i], &rad0[i], sizeof(float)), 0);
      EXPECT_EQ(std::memcmp(&wgt[i], &wgt0[i], sizeof(float)), 0);
      continue;
    }
    float surf = 0, w = 0;
    m.shade(0.6f, range[i], lamp[i], &surf, &w);  // the surface's radiance (albedo 0.6)
    EXPECT_NEAR(rad[i], alpha[i] * surf + (1 - alpha[i]) * rad0[i], 1e-6);
    EXPECT_NEAR(wgt[i], alpha[i] * w + (1 - alpha[i]) * wgt0[i], 1e-6);
  }
  // Nothing covered: false, nothing written.
  std::vector<float> zero(kN, 0.0f);
  EXPECT_FALSE(composite_row(zero.data(), zero.data(), range.data(), bin.data(), lamp.data(), m.lut(), kN, rad.data(),
                             nullptr));
}

TEST(CameraMedium, ForwardScatterBlendsByTheWeight) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.forward_scatter_sigma_px = 2.0;
  p.forward_scatter_per_m = 0.3;
  const Medium m(p, pinhole_rays());
  cv::Mat img(48, 64, CV_32F);
  cv::randu(img, 0.0f, 1.0f);
  cv::Mat scratch;
  // Weight 0: unchanged, bit for bit.
  cv::Mat a = img.clone();
  m.apply_forward_scatter(a, cv::Mat::zeros(img.size(), CV_32F), &scratch);
  EXPECT_EQ(cv::norm(a, img, cv::NORM_INF), 0.0);
  // Weight 1: the Gaussian blur.
  cv::Mat b = img.clone(), blurred;
  m.apply_forward_scatter(b, cv::Mat::ones(img.size(), CV_32F), &scratch);
  cv::GaussianBlur(img, blurred, cv::Size(), 2.0, 0, cv::BORDER_REPLICATE);
  EXPECT_LT(cv::norm(b, blurred, cv::NORM_INF), 1e-6);
  // A uniform image stays uniform whatever the weight.
  cv::Mat c(48, 64, CV_32F, cv::Scalar(0.37f)), w(48, 64, CV_32F);
  cv::randu(w, 0.0f, 1.0f);
  m.apply_forward_scatter(c, w, &scratch);
  EXPECT_LT(cv::norm(c - 0.37f, cv::NORM_INF), 1e-6);
  // Off (no sigma): nothing happens even with a weight image.
  p.forward_scatter_sigma_px = 0;
  const Medium off(p, pinhole_rays());
  cv::Mat d = img.clone();
  off.apply_forward_scatter(d, cv::Mat::ones(img.size(), CV_32F), &scratch);
  EXPECT_EQ(cv::norm(d, img, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace netpen::sim::internal
