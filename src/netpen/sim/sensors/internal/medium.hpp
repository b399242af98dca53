#pragma once
// Stage 2 of the renderer, the water and the light: what a surface of albedo a at range r along a
// pixel's ray contributes to that pixel's radiance, and forward scatter.
//
// Contract: radiance = a e^{-c r} (ambient + lamp beam(theta) e^{-c r} / max(r, r_min)^2)
// + B_inf (1 - e^{-c r}) (Beer-Lambert attenuation, the vehicle lamps' inverse-square falloff with a
// Gaussian beam about the optical axis, veiling-light backscatter), and the forward-scatter blend
// weight 1 - e^{-k r}, read from one lookup table over range: kLutSize bins over kLutMaxRangeM, four
// floats per bin (ambient gain, lamp gain, veiling light, scatter weight), each evaluated at its bin's
// centre. An infinite range (a ray that hits nothing) gives the open water's veiling light B_inf
// (0 in clear water) and scatter weight 1 (0 without forward scatter). beam(theta) is precomputed per
// pixel-centre ray and per coarse background ray. composite_row puts a row of a primitive over the
// frame with these gains; forward_scatter blends the radiance with its Gaussian blur by the weight.
// Nothing here changes after construction.
#include <cstddef>
#include <limits>
#include <vector>

#include <opencv2/core.hpp>

#include "netpen/sim/sensors/camera_sim_params.hpp"
#include "netpen/sim/sensors/internal/lens_rays.hpp"

namespace netpen::sim::internal {

inline constexpr float kFarRange = std::numeric_limits<float>::infinity();  // a ray that hits nothing

class Medium {
 public:
  static constexpr int kLutSize = 1 << 15;
  static constexpr int kLutStride = 4;
  static constexpr double kLutMaxRangeM = 80.0;

  Medium(const CameraSimParams& params, const LensRays& rays);

  // Radiance and scatter weight of a surface of the given albedo at range r_m (kFarRange = open water)
  // seen along a ray of lamp beam weight `lamp`.
  void shade(float albedo, float r_m, float lamp, float* rad, float* w) const {
    if (!(r_m < kFarRange)) {
      *rad = far_backscatter_;
      *w = far_scatter_w_;
      return;
    }
    const float* e = &lut_[static_cast<std::size_t>(lut_index(r_m)) * kLutStride];
    *rad = albedo * (e[0] + e[1] * lamp) + e[2];
    *w = e[3];
  }
  int lut_index(float r_m) const {
    const float f = r_m * bins_per_m_;
    return f >= static_cast<float>(kLutSize - 1) ? kLutSize - 1 : static_cast<int>(f);
  }

  const float* lut() const { return lut_.data(); }  // kLutSize x kLutStride
  float bins_per_m() const { return bins_per_m_; }
  // Whether forward scatter is on (sigma and k both > 0); the scene then fills a weight image.
  bool forward_scatter() const { return forward_scatter_; }
  const std::vector<float>& lamp_centre() const { return lamp_centre_; }  // beam(theta), W x H
  const std::vector<float>& lamp_coarse() const { return lamp_coarse_; }  // beam(theta), coarse grid

  // radiance += weight (GaussianBlur(radiance, sigma) - radiance), replicated border; `blurred` is
  // scratch. Does nothing when forward scatter is off or `weight` is empty.
  void apply_forward_scatter(cv::Mat& radiance, const cv::Mat& weight, cv::Mat* blurred) const;

 private:
  std::vector<float> lut_;
  float bins_per_m_ = 0;
  float far_backscatter_ = 0, far_scatter_w_ = 0;
  bool forward_scatter_ = false;
  double forward_scatter_sigma_px_ = 0;
  std::vector<float> lamp_centre_, lamp_coarse_;
};

// Composites one row of n pixels of a primitive over the frame: rad = prem G + alpha B
// + (1 - alpha) rad, with G = lut[0] + lut[1] beam and B = lut[2] of each pixel's range bin (likewise
// wgt = alpha lut[3] + (1 - alpha) wgt when wgt is not null). A pixel with alpha = 0, or with
// range <= 0 (bin -1: the plane is behind the camera), is left exactly as it was. Returns whether any
// pixel was covered.
bool composite_row(const float* prem, const float* alpha, const float* range, const int* bin,
                   const float* lamp_ang, const float* lut, int n, float* rad, float* wgt);

}  // namespace netpen::sim::internal
