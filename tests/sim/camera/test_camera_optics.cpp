// Stage 3 of the renderer, the optics (sensors/internal/optics.hpp): no blur leaves the radiance
// untouched; the motion-blur length against a finite-difference re-projection of the central point
// from the moved camera; the path kernel's mass, centre and spread against a uniform line; defocus
// spreads an impulse with the configured variance and keeps its mass.
#include <cmath>
#include <limits>
#include <tuple>

#include <gtest/gtest.h>

#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/sim/sensors/internal/optics.hpp"

namespace netpen::sim::internal {
namespace {

const vision::CameraIntrinsics kK = camera_test::example_camera(false).intrinsics();
const Eigen::Vector3d kAxis(0.0, 0.0, 1.0);  // the central pixel's ray of the example camera (cx, cy = centre)

Optics optics(double exposure_s, double defocus_px, const Eigen::Vector3d& d_C = kAxis) {
  CameraSimParams p = CameraSimParams::clear_water();
  p.exposure_s = exposure_s;
  p.defocus_sigma_px = defocus_px;
  return Optics(p, kK, d_C);
}

cv::Mat random_image() {
  cv::Mat img(60, 80, CV_32F);
  cv::randu(img, 0.0f, 1.0f);
  return img;
}

TEST(CameraOptics, NoBlurLeavesTheRadianceUntouched) {
  const Optics o = optics(0.0, 0.0);
  const Eigen::Vector3d v(0.3, -0.2, 0.1), w(0.2, 0.1, -0.3);
  EXPECT_EQ(o.motion_blur_px(v, w, 1.0), 0.0);
  const MotionKernel k = o.motion_kernel(v, w, 1.0);
  EXPECT_TRUE(k.kernel.empty());
  const cv::Mat img = random_image();
  cv::Mat a = img.clone(), scratch;
  const uchar* data = a.data;
  o.apply(a, k, &scratch);
  EXPECT_EQ(cv::norm(a, img, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.data, data);  // not even swapped
  // A path shorter than half a pixel is no blur either.
  const Optics slow = optics(0.001, 0.0);
  EXPECT_LT(slow.motion_blur_px({0.1, 0, 0}, kAxis * 0, 1.0), 0.5);
  EXPECT_TRUE(slow.motion_kernel({0.1, 0, 0}, kAxis * 0, 1.0).kernel.empty());
}

// The central point P (range r on the central ray) seen from the camera after it moved by v dt and
// turned by w dt: its pixel from the pinhole projection of P in the moved frame, differenced.
double finite_difference_blur_px(const Eigen::Vector3d& d_C, const Eigen::Vector3d& v, const Eigen::Vector3d& w,
                                 double r, double exposure_s) {
  const Eigen::Vector3d P = d_C.normalized() * r;
  const auto pixel = [&](double t) {
    // Camera pose after t in the old camera frame: R = exp(w t), p = v t; the point in the new frame.
    const Eigen::Matrix3d R = w.norm() > 0 ? Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix()
                                           : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d q = R.transpose() * (P - v * t);
    return Eigen::Vector2d(kK.fx * q.x() / q.z(), kK.fy * q.y() / q.z());
  };
  const double h = 1e-6;
  return (pixel(h) - pixel(-h)).norm() / (2 * h) * exposure_s;
}

TEST(CameraOptics, BlurLengthIsTheImageFlowOfTheCentralPoint) {
  const double exposure = 0.02;
  const Eigen::Vector3d d_off(0.12, -0.08, 1.0);  // a distorted lens's central ray need not be the axis
  for (const Eigen::Vector3d& d : {kAxis, d_off}) {
    const Optics o = optics(exposure, 0.0, d);
    for (const auto& [v, w, r] : {std::tuple{Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::Zero().eval(), 0.5},
                                  std::tuple{Eigen::Vector3d(0, 0.2, 0.05), Eigen::Vector3d::Zero().eval(), 2.0},
                                  std::tuple{Eigen::Vector3d(0.05, 0.1, 0.2), Eigen::Vector3d(0.1, 0.3, 0.05), 1.3},
                                  std::tuple{Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(0, 0.2, 0), 4.0}}) {
      const double expected = finite_difference_blur_px(d, v, w, r, exposure);
      EXPECT_NEAR(o.motion_blur_px(v, w, r), expected, 1e-6 * std::max(1.0, expected));
    }
  }
  // A point at infinity moves with the rotation only.
  const Optics o = optics(exposure, 0.0);
  EXPECT_NEAR(o.motion_blur_px({5.0, 0, 0}, {0, 0.1, 0}, std::numeric_limits<double>::infinity()),
              kK.fx * 0.1 * exposure, 1e-4);  // infinity counts as 1e6 m: 5 m/s adds 2e-5 px
}

TEST(CameraOptics, PathKernelIsAUniformLineOfTheBlurLength) {
  const double exposure = 0.01;
  const Optics o = optics(exposure, 0.0);
  // Sway: a row; heave: a column; both: a slanted line.
  for (const Eigen::Vector3d& v : {Eigen::Vector3d(0.6, 0, 0), Eigen::Vector3d(0, 0.9, 0), Eigen::Vector3d(0.5, 0.4, 0)}) {
    const double r = 1.0;
    const double L = o.motion_blur_px(v, Eigen::Vector3d::Zero(), r);
    const MotionKernel k = o.motion_kernel(v, Eigen::Vector3d::Zero(), r);
    ASSERT_FALSE(k.kernel.empty());
    if (v.y() == 0) {
      EXPECT_EQ(k.kernel.rows, 1);
    }
    if (v.x() == 0) {
      EXPECT_EQ(k.kernel.cols, 1);
    }
    double sum = 0, mx = 0, my = 0;
    for (int y = 0; y < k.kernel.rows; ++y) {
      for (int x = 0; x < k.kernel.cols; ++x) {
        const double a = k.kernel.at<float>(y, x);
        EXPECT_GE(a, 0.0);
        sum += a;
        mx += a * (x - k.anchor.x);
        my += a * (y - k.anchor.y);
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-6);
    EXPECT_NEAR(mx, 0.0, 1e-5);  // centred on the pixel
    EXPECT_NEAR(my, 0.0, 1e-5);
    // Spread along the path: a uniform line of length L (variance L^2 / 12, less the midpoint rule's
    // 1 / (12 n^2)) splatted bilinearly (each sample adds f (1 - f) per axis, 1/6 on average).
    const Eigen::Vector2d dir = Eigen::Vector2d(kK.fx * -v.x(), kK.fy * -v.y()).normalized();
    double along = 0;
    for (int y = 0; y < k.kernel.rows; ++y) {
      for (int x = 0; x < k.kernel.cols; ++x) {
        const double s = dir.dot(Eigen::Vector2d(x - k.anchor.x, y - k.anchor.y));
        along += k.kernel.at<float>(y, x) * s * s;
      }
    }
    const int n = static_cast<int>(std::ceil(4 * L)) + 1;
    EXPECT_GT(along, L * L / 12.0 * (1 - 1.0 / (n * n)) - 1e-4) << "L = " << L;
    EXPECT_LT(along, L * L / 12.0 + 0.25) << "L = " << L;
  }
}

TEST(CameraOptics, DefocusSpreadsAnImpulseWithItsSigma) {
  const double sigma = 1.3;
  const Optics o = optics(0.0, sigma);
  cv::Mat img = cv::Mat::zeros(41, 41, CV_32F), scratch;
  img.at<float>(20, 20) = 1.0f;
  o.apply(img, MotionKernel{}, &scratch);
  double sum = 0, vx = 0, vy = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const double a = img.at<float>(y, x);
      sum += a;
      vx += a * (x - 20) * (x - 20);
      vy += a * (y - 20) * (y - 20);
    }
  }
  EXPECT_NEAR(sum, 1.0, 1e-6);
  EXPECT_NEAR(vx, sigma * sigma, 0.02);  // a sampled Gaussian of 4 sigma half-width
  EXPECT_NEAR(vy, sigma * sigma, 0.02);
}

}  // namespace
}  // namespace netpen::sim::internal
