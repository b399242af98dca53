#include "netpen/sim/sensors/internal/optics.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace netpen::sim::internal {

Optics::Optics(const CameraSimParams& params, const vision::CameraIntrinsics& K, const Eigen::Vector3d& d_C)
    : fx_(K.fx), fy_(K.fy), d_C_(d_C), exposure_s_(params.exposure_s), defocus_sigma_px_(params.defocus_sigma_px) {}

Eigen::Vector3d Optics::flow_terms(const Eigen::Vector3d& v_C, const Eigen::Vector3d& w_C, double range_m) const {
  const double r = std::isfinite(range_m) ? range_m : 1e6;
  const Eigen::Vector3d P = d_C_.normalized() * r;
  // A static point seen from a moving camera: dP/dt = -v - w x P.
  const Eigen::Vector3d Pd = -v_C - w_C.cross(P);
  return {fx_ * (Pd.x() * P.z() - P.x() * Pd.z()), fy_ * (Pd.y() * P.z() - P.y() * Pd.z()), P.z()};
}

double Optics::motion_blur_px(const Eigen::Vector3d& v_C, const Eigen::Vector3d& w_C, double range_m) const {
  if (!(exposure_s_ > 0)) return 0.0;
  const Eigen::Vector3d f = flow_terms(v_C, w_C, range_m);
  const double ud = f.x() / (f.z() * f.z());
  const double vd = f.y() / (f.z() * f.z());
  return std::hypot(ud, vd) * exposure_s_;
}

MotionKernel Optics::motion_kernel(const Eigen::Vector3d& v_C, const Eigen::Vector3d& w_C, double range_m) const {
  MotionKernel out;
  const double blur_len = motion_blur_px(v_C, w_C, range_m);
  if (!(blur_len >= 0.5)) return out;
  // The exposure's path, splatted bilinearly.
  const Eigen::Vector3d f = flow_terms(v_C, w_C, range_m);
  Eigen::Vector2d dir(f.x(), f.y());
  dir.normalize();
  const int half = static_cast<int>(std::ceil(blur_len / 2)) + 1;
  cv::Mat kernel = cv::Mat::zeros(2 * half + 1, 2 * half + 1, CV_32F);
  const int steps = static_cast<int>(std::ceil(4 * blur_len)) + 1;
  for (int s = 0; s < steps; ++s) {
    const double t = (s + 0.5) / steps - 0.5;
    const double x = half + t * blur_len * dir.x(), y = half + t * blur_len * dir.y();
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
    kernel.at<float>(y0, x0) += (1 - ax) * (1 - ay);
    kernel.at<float>(y0, x0 + 1) += ax * (1 - ay);
    kernel.at<float>(y0 + 1, x0) += (1 - ax) * ay;
    kernel.at<float>(y0 + 1, x0 + 1) += ax * ay;
  }
  kernel /= cv::sum(kernel)[0];
  // Short paths leave most of the square kernel zero: filter with its non-zero box only (same sums).
  cv::Mat nz;
  cv::findNonZero(kernel != 0, nz);
  const cv::Rect box = cv::boundingRect(nz);
  out.kernel = kernel(box).clone();
  out.anchor = cv::Point(half - box.x, half - box.y);
  return out;
}

void Optics::apply(cv::Mat& rad, const MotionKernel& m, cv::Mat* scratch) const {
  // Filters write to the scratch buffer, which is then swapped with the radiance (OpenCV copies the
  // source of an in-place filter first).
  cv::Mat& out = *scratch;
  const cv::Mat& motion = m.kernel;
  const bool defocus = defocus_sigma_px_ > 0;
  if (defocus && !motion.empty() && (motion.rows == 1 || motion.cols == 1)) {
    // A path along a pixel row or column (sway, heave, pan) is separable like the defocus Gaussian:
    // one separable pass with the Gaussian convolved with the path (the same sums as the two filters
    // in turn, up to float rounding, except within the kernel's reach of the image border, where
    // the border is replicated once instead of twice).
    const double sigma = defocus_sigma_px_;
    const int ks = cvRound(sigma * 4 * 2 + 1) | 1;  // cv::GaussianBlur's size for float images
    const cv::Mat g = cv::getGaussianKernel(ks, sigma, CV_64F);
    const cv::Mat path = motion.reshape(1, 1);  // as a row either way
    cv::Mat both(1, ks + path.cols - 1, CV_32F);
    for (int n = 0; n < both.cols; ++n) {
      double c = 0;
      for (int i = std::max(0, n - path.cols + 1); i <= std::min(n, ks - 1); ++i) {
        c += g.at<double>(i) * path.at<float>(n - i);
      }
      both.at<float>(n) = static_cast<float>(c);
    }
    cv::Mat gauss;
    g.convertTo(gauss, CV_32F);
    if (motion.rows == 1) {
      cv::sepFilter2D(rad, out, CV_32F, both, gauss, cv::Point(ks / 2 + m.anchor.x, ks / 2), 0, cv::BORDER_REPLICATE);
    } else {
      cv::sepFilter2D(rad, out, CV_32F, gauss, both, cv::Point(ks / 2, ks / 2 + m.anchor.y), 0, cv::BORDER_REPLICATE);
    }
    cv::swap(rad, out);
  } else {
    if (defocus) {
      cv::GaussianBlur(rad, out, cv::Size(), defocus_sigma_px_, 0, cv::BORDER_REPLICATE);
      cv::swap(rad, out);
    }
    if (!motion.empty()) {
      cv::filter2D(rad, out, -1, motion, m.anchor, 0, cv::BORDER_REPLICATE);
      cv::swap(rad, out);
    }
  }
}

}  // namespace netpen::sim::internal
