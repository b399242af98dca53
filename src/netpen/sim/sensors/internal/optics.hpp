#pragma once
// Stage 3 of the renderer, the lens over the exposure: defocus and motion blur of the radiance.
//
// Contract: motion blur is one kernel for the whole image, the path of the central pixel's point over
// the exposure: a static point P at range r on the central ray, seen from a camera moving at v_C and
// turning at w_C (camera frame C), moves as dP/dt = -v_C - w_C x P, whose image flows at
// (fx (dPx Pz - Px dPz), fy (dPy Pz - Py dPz)) / Pz^2 px/s; the path is that flow times exposure_s,
// centred on the pixel, splatted bilinearly at 4 samples per pixel of length, normalised to sum 1
// and cut to its non-zero box (motion_kernel; empty below 0.5 px or with exposure_s = 0). Defocus is
// a Gaussian of defocus_sigma_px (cv::GaussianBlur's size for float images). apply() runs defocus then
// motion, both with a replicated border; a path along a pixel row or column is convolved into the
// Gaussian's kernel along that axis and both run as one cv::sepFilter2D pass (the same sums up to
// float rounding, except within the kernel's reach of the border). With neither effect the radiance
// is left untouched. A non-finite range counts as 1e6 m.
#include <opencv2/core.hpp>

#include <Eigen/Core>

#include "netpen/sim/sensors/camera_sim_params.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::sim::internal {

struct MotionKernel {
  cv::Mat kernel;  // CV_32F, empty for no blur
  cv::Point anchor;
};

class Optics {
 public:
  // d_C: the central pixel's ray (x, y, 1) in C.
  Optics(const CameraSimParams& params, const vision::CameraIntrinsics& K, const Eigen::Vector3d& d_C);

  // Length (px) of the central point's path over the exposure.
  double motion_blur_px(const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_C_rad_s, double range_m) const;
  MotionKernel motion_kernel(const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_C_rad_s,
                             double range_m) const;
  // Defocus and motion blur of `radiance` (CV_32F) in place; `scratch` is swapped with it.
  void apply(cv::Mat& radiance, const MotionKernel& motion, cv::Mat* scratch) const;

 private:
  // fx (dPx Pz - Px dPz), fy (dPy Pz - Py dPz), and Pz.
  Eigen::Vector3d flow_terms(const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_C_rad_s, double range_m) const;

  double fx_ = 0, fy_ = 0;
  Eigen::Vector3d d_C_;
  double exposure_s_ = 0, defocus_sigma_px_ = 0;
};

}  // namespace netpen::sim::internal
