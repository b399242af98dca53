#pragma once
// Stage 4 of the renderer, the image sensor: radiance to 8-bit DN.
//
// Contract: DN = radiance x gain, gain = white_level_dn cos^n(theta) per pixel (vignetting, theta the
// pixel-centre ray's angle off the optical axis), plus shot noise of variance DN / gain_e_per_dn
// (the DN before noise, clamped to [0, 255] and truncated) and read noise of variance read_noise_dn^2,
// rounded half up and clamped to [0, 255]. Every pixel draws its own standard normal: pixel index i,
// two keyed rounds of lowbias32, h = mix32(mix32(i ^ k1) + k2), with (k1, k2) the frame key
// (frame_noise_key: frame seed XOR the scenario key, through splitmix64's finaliser); the top
// kNormalCellsLog2 bits of h pick a cell of a piecewise-linear inverse normal CDF, the low bits the
// position in it (normal_knots). Deterministic: the same radiance and frame seed give the same bytes.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "netpen/core/msgs.hpp"
#include "netpen/sim/sensors/camera_sim_params.hpp"
#include "netpen/sim/sensors/internal/lens_rays.hpp"

namespace netpen::sim::internal {

inline constexpr int kNormalCellsLog2 = 12;  // 4096 cells
inline constexpr int kNormalCells = 1 << kNormalCellsLog2;

// kNormalCells + 1 knots: the inner ones exact quantiles i / kNormalCells; the two end cells hold the
// tails beyond +-3.49 sigma (mass 1 / kNormalCells each) with the normal's exact conditional mean, so
// draws are bounded at about +-3.9 sigma; all scaled so that the piecewise-uniform density has
// variance exactly 1.
std::vector<float> normal_knots();

struct NoiseKey {
  std::uint32_t k1, k2;
};
// The scenario's part of every frame key (from camera_sim.seed).
std::uint64_t scenario_noise_key(int seed);
NoiseKey frame_noise_key(std::uint64_t frame_seed, std::uint64_t scenario_key);

// Chris Wellons' lowbias32: a bijective 32-bit integer hash with low bias (32-bit multiplies only, so
// it vectorises with SSE2/AVX2).
inline std::uint32_t mix32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// The row kernels: n pixels of radiance r and gain g to DN, without noise, or with the noise of
// pixels first .. first + n - 1 (inv_gain = 1 / gain_e_per_dn or 0, read_var = read_noise_dn^2).
void sensor_row_clean(const float* r, const float* g, int n, std::uint8_t* out);
void sensor_row_noisy(const float* r, const float* g, int n, std::uint32_t first, NoiseKey key, const float* knots,
                      float inv_gain, float read_var, std::uint8_t* out);

class Sensor {
 public:
  Sensor(const CameraSimParams& params, const LensRays& rays);

  // The frame from its radiance (CV_32F, W x H, continuous).
  ImageU8 expose(const cv::Mat& radiance, std::uint64_t frame_seed) const;

  const cv::Mat& gain() const { return gain_; }  // CV_32F: white level x vignetting
  bool noisy() const { return noisy_; }

 private:
  int W_ = 0, H_ = 0;
  cv::Mat gain_;
  bool noisy_ = false;
  std::vector<float> knots_;
  std::uint64_t scenario_key_ = 0;
  float inv_gain_ = 0, read_var_ = 0;
};

}  // namespace netpen::sim::internal
