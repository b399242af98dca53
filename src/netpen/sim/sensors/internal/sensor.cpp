#include "netpen/sim/sensors/internal/sensor.hpp"

#include <algorithm>
#include <cmath>

#include "netpen/core/angles.hpp"
#include "netpen/sim/sensors/internal/row_kernel.hpp"

namespace netpen::sim::internal {

std::vector<float> normal_knots() {
  // Inside the table's range the knots are exact quantiles, found from std::erfc by bisection.
  const auto quantile = [](double u) {
    double lo = -10, hi = 10;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < u) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return 0.5 * (lo + hi);
  };
  std::vector<double> knot(kNormalCells + 1);
  for (int i = 1; i < kNormalCells / 2; ++i) {
    knot[i] = quantile(static_cast<double>(i) / kNormalCells);
    knot[kNormalCells - i] = -knot[i];
  }
  knot[kNormalCells / 2] = 0;
  // Tail cell [knot0, knot1] holds the mass below knot1; its mean, (knot0 + knot1) / 2, is set to the
  // normal's conditional mean there, -N phi(knot1).
  const double phi1 = std::exp(-0.5 * knot[1] * knot[1]) / std::sqrt(2 * kPi);
  knot[0] = -2.0 * kNormalCells * phi1 - knot[1];
  knot[kNormalCells] = -knot[0];
  double var = 0;  // of the piecewise-uniform density: each cell has mass 1/N, uniform on [a, b]
  for (int i = 0; i < kNormalCells; ++i) {
    const double a = knot[i], b = knot[i + 1];
    var += (a * a + a * b + b * b) / 3.0;
  }
  var /= kNormalCells;
  std::vector<float> out(knot.size());
  for (std::size_t i = 0; i < knot.size(); ++i) out[i] = static_cast<float>(knot[i] / std::sqrt(var));
  return out;
}

std::uint64_t scenario_noise_key(int seed) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(seed)) * 0xD1B54A32D192ED03ULL) ^ 0xA5A5A5A5ULL;
}

NoiseKey frame_noise_key(std::uint64_t frame_seed, std::uint64_t scenario_key) {
  std::uint64_t z = frame_seed ^ scenario_key;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z ^= z >> 31;
  return {static_cast<std::uint32_t>(z), static_cast<std::uint32_t>(z >> 32)};
}

NETPEN_VECTOR_CLONES void sensor_row_clean(const float* __restrict r, const float* __restrict g, int n,
                                           std::uint8_t* __restrict out) {
  for (int i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(std::min(std::max(r[i] * g[i] + 0.5f, 0.0f), 255.0f));
}

NETPEN_VECTOR_CLONES void sensor_row_noisy(const float* __restrict r, const float* __restrict g, int n,
                                           std::uint32_t first, NoiseKey key, const float* __restrict knots,
                                           float inv_gain, float read_var, std::uint8_t* __restrict out) {
  for (int i = 0; i < n; ++i) {
    float v = r[i] * g[i];
    // The DN the shot noise is computed from, clamped before the conversion (branch-free).
    const float q = static_cast<float>(static_cast<int>(std::min(std::max(v, 0.0f), 255.0f)));
    const float sigma = std::sqrt(q * inv_gain + read_var);
    const std::uint32_t h = mix32(mix32((first + static_cast<std::uint32_t>(i)) ^ key.k1) + key.k2);
    const int cell = static_cast<int>(h >> (32 - kNormalCellsLog2));
    const float f = static_cast<float>(static_cast<int>(h & ((1u << (32 - kNormalCellsLog2)) - 1))) *
                    (1.0f / static_cast<float>(1u << (32 - kNormalCellsLog2)));
    const float a = knots[cell], b = knots[cell + 1];
    v += sigma * (a + f * (b - a)) + 0.5f;
    out[i] = static_cast<std::uint8_t>(std::min(std::max(v, 0.0f), 255.0f));
  }
}

Sensor::Sensor(const CameraSimParams& params, const LensRays& rays) : W_(rays.width_px), H_(rays.height_px) {
  gain_.create(H_, W_, CV_32F);
  for (std::size_t i = 0; i < rays.centre.size(); ++i) {
    const double x = rays.centre[i].x(), y = rays.centre[i].y();
    const double norm = std::sqrt(1 + x * x + y * y);
    gain_.ptr<float>()[i] =
        static_cast<float>(params.white_level_dn * std::pow(1.0 / norm, params.vignetting_exponent));
  }
  noisy_ = params.gain_e_per_dn > 0 || params.read_noise_dn > 0;
  if (noisy_) {
    knots_ = normal_knots();
    scenario_key_ = scenario_noise_key(params.seed);
    inv_gain_ = params.gain_e_per_dn > 0 ? static_cast<float>(1.0 / params.gain_e_per_dn) : 0.0f;
    read_var_ = static_cast<float>(params.read_noise_dn * params.read_noise_dn);
  }
}

ImageU8 Sensor::expose(const cv::Mat& radiance, std::uint64_t frame_seed) const {
  ImageU8 img;
  img.width = W_;
  img.height = H_;
  img.pixels.resize(static_cast<std::size_t>(W_) * H_);
  const float* r = radiance.ptr<float>();
  const float* g = gain_.ptr<float>();
  std::uint8_t* o = img.pixels.data();
  if (!noisy_) {
    sensor_row_clean(r, g, static_cast<int>(img.pixels.size()), o);
  } else {
    const NoiseKey key = frame_noise_key(frame_seed, scenario_key_);
    for (int y = 0; y < H_; ++y) {
      const std::size_t at = static_cast<std::size_t>(y) * W_;
      sensor_row_noisy(r + at, g + at, W_, static_cast<std::uint32_t>(at), key, knots_.data(), inv_gain_, read_var_,
                       o + at);
    }
  }
  return img;
}

}  // namespace netpen::sim::internal
