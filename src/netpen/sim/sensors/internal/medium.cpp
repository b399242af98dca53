#include "netpen/sim/sensors/internal/medium.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "netpen/core/angles.hpp"
#include "netpen/sim/sensors/internal/row_kernel.hpp"

namespace netpen::sim::internal {

Medium::Medium(const CameraSimParams& params, const LensRays& rays) {
  const double c = params.attenuation_per_m;
  bins_per_m_ = static_cast<float>(kLutSize / kLutMaxRangeM);
  lut_.resize(static_cast<std::size_t>(kLutSize) * kLutStride);
  for (int i = 0; i < kLutSize; ++i) {
    const double r = (i + 0.5) / bins_per_m_;
    const double T = std::exp(-c * r);
    const double rr = std::max(r, params.lamp_min_range_m);
    float* e = &lut_[static_cast<std::size_t>(i) * kLutStride];
    e[0] = static_cast<float>(params.ambient * T);
    e[1] = static_cast<float>(params.lamp_power * T * T / (rr * rr));
    e[2] = static_cast<float>(params.backscatter * (1.0 - T));
    e[3] = static_cast<float>(1.0 - std::exp(-params.forward_scatter_per_m * r));
  }
  far_backscatter_ = c > 0 ? static_cast<float>(params.backscatter) : 0.0f;
  far_scatter_w_ = params.forward_scatter_per_m > 0 ? 1.0f : 0.0f;
  forward_scatter_ = params.forward_scatter_sigma_px > 0 && params.forward_scatter_per_m > 0;
  forward_scatter_sigma_px_ = params.forward_scatter_sigma_px;

  // The lamp beam: Gaussian in the angle theta off the optical axis.
  const double sig = deg_to_rad(params.lamp_beam_sigma_deg);
  lamp_centre_.resize(rays.centre.size());
  for (std::size_t i = 0; i < rays.centre.size(); ++i) {
    const double x = rays.centre[i].x(), y = rays.centre[i].y();
    const double norm = std::sqrt(1 + x * x + y * y);
    const double theta = std::acos(1.0 / norm);
    lamp_centre_[i] = static_cast<float>(std::exp(-0.5 * theta * theta / (sig * sig)));
  }
  lamp_coarse_.resize(rays.coarse.size());
  for (std::size_t i = 0; i < rays.coarse.size(); ++i) {
    const double x = rays.coarse[i].x(), y = rays.coarse[i].y();
    const double theta = std::atan(std::sqrt(x * x + y * y));
    lamp_coarse_[i] = static_cast<float>(std::exp(-0.5 * theta * theta / (sig * sig)));
  }
}

void Medium::apply_forward_scatter(cv::Mat& radiance, const cv::Mat& weight, cv::Mat* blurred) const {
  if (!forward_scatter_ || weight.empty()) return;
  cv::GaussianBlur(radiance, *blurred, cv::Size(), forward_scatter_sigma_px_, 0, cv::BORDER_REPLICATE);
  float* r = radiance.ptr<float>();
  const float* b = blurred->ptr<float>();
  const float* w = weight.ptr<float>();
  const std::size_t n = radiance.total();
  for (std::size_t i = 0; i < n; ++i) r[i] += w[i] * (b[i] - r[i]);
}

namespace {

template <bool kWeights>
inline bool composite_row_impl(const float* __restrict prem, const float* __restrict alpha,
                               const float* __restrict range, const int* __restrict bin,
                               const float* __restrict lamp_ang, const float* __restrict lut, int n,
                               float* __restrict rad, float* __restrict wgt) {
  // `range > 0` is range_row's `bin >= 0` (the plane is in front), tested in float: GCC 12 does not
  // vectorise a mask combined from float and int comparisons. The index mask is a no-op on valid bins;
  // it bounds the index, which GCC needs to vectorise the lookup.
  static_assert(Medium::kLutStride == 4);
  constexpr int kMask = Medium::kLutSize - 1;
  float covered = 0;
  for (int i = 0; i < n; ++i) {
    const float al = alpha[i], pr = prem[i];
    const bool ok = (al > 0) & (range[i] > 0);
    const float a = ok ? al : 0.0f, pa = ok ? pr : 0.0f;
    const int e = 4 * (bin[i] & kMask);
    const float G = lut[e] + lut[e + 1] * lamp_ang[i];
    rad[i] = pa * G + a * lut[e + 2] + (1 - a) * rad[i];
    if constexpr (kWeights) wgt[i] = a * lut[e + 3] + (1 - a) * wgt[i];
    covered += a;
  }
  return covered > 0;
}

NETPEN_VECTOR_CLONES bool composite_row_rad(const float* __restrict prem, const float* __restrict alpha,
                                            const float* __restrict range, const int* __restrict bin,
                                            const float* __restrict lamp_ang, const float* __restrict lut, int n,
                                            float* __restrict rad) {
  return composite_row_impl<false>(prem, alpha, range, bin, lamp_ang, lut, n, rad, nullptr);
}

NETPEN_VECTOR_CLONES bool composite_row_rad_wgt(const float* __restrict prem, const float* __restrict alpha,
                                                const float* __restrict range, const int* __restrict bin,
                                                const float* __restrict lamp_ang, const float* __restrict lut,
                                                int n, float* __restrict rad, float* __restrict wgt) {
  return composite_row_impl<true>(prem, alpha, range, bin, lamp_ang, lut, n, rad, wgt);
}

}  // namespace

bool composite_row(const float* prem, const float* alpha, const float* range, const int* bin,
                   const float* lamp_ang, const float* lut, int n, float* rad, float* wgt) {
  return wgt ? composite_row_rad_wgt(prem, alpha, range, bin, lamp_ang, lut, n, rad, wgt)
             : composite_row_rad(prem, alpha, range, bin, lamp_ang, lut, n, rad);
}

}  // namespace netpen::sim::internal
