// vision::internal::refine_pose_lm against OpenCV's cv::solvePnPRefineLM (an independent
// implementation of the same least-squares problem), and against two invariants: a zero gradient
// at the optimum (central differences of the cost), and the exact pose from noise-free corners.
#include <cmath>
#include <limits>
#include <iomanip>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "netpen/core/tag_geometry.hpp"
#include "netpen/vision/internal/pose_refine.hpp"

namespace {

using namespace netpen;
using netpen::vision::internal::PinholeK;
using netpen::vision::internal::refine_pose_lm;
using netpen::vision::internal::reprojection_cost;

constexpr double kSize = 0.16;
const PinholeK kK{600.0, 590.0, 322.0, 241.0};

struct View {
  Pose3 truth, start;
  std::array<Eigen::Vector3d, 4> p_O;
  std::array<Eigen::Vector2d, 4> u;
};

Eigen::Matrix3d rot(const Eigen::Vector3d& w) {
  return w.norm() < 1e-15 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
}

View make_view(std::mt19937& rng, double noise_px) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, noise_px);
  View v;
  const double z = 0.6 + 2.0 * (u(rng) + 1.0);
  v.truth.setIdentity();
  v.truth.linear() = rot(Eigen::Vector3d(0.8 * u(rng), 0.8 * u(rng), 3.0 * u(rng)));
  v.truth.translation() = Eigen::Vector3d(0.25 * z * u(rng), 0.2 * z * u(rng), z);
  for (int i = 0; i < 4; ++i) {
    v.p_O[static_cast<std::size_t>(i)] = tag_corner_in_tag(i, kSize);
    const Eigen::Vector3d p = v.truth * v.p_O[static_cast<std::size_t>(i)];
    v.u[static_cast<std::size_t>(i)] =
        Eigen::Vector2d(kK.fx * p.x() / p.z() + kK.cx + n(rng), kK.fy * p.y() / p.z() + kK.cy + n(rng));
  }
  // A start as IPPE gives one under noise: a few degrees and centimetres off.
  v.start = v.truth;
  v.start.linear() = rot(Eigen::Vector3d(0.04 * u(rng), 0.04 * u(rng), 0.04 * u(rng))) * v.truth.linear();
  v.start.translation() += Eigen::Vector3d(0.01 * u(rng), 0.01 * u(rng), 0.03 * u(rng));
  return v;
}

Pose3 opencv_refine(const View& v) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (int i = 0; i < 4; ++i) {
    obj.emplace_back(v.p_O[static_cast<std::size_t>(i)].x(), v.p_O[static_cast<std::size_t>(i)].y(),
                     v.p_O[static_cast<std::size_t>(i)].z());
    img.emplace_back(v.u[static_cast<std::size_t>(i)].x(), v.u[static_cast<std::size_t>(i)].y());
  }
  const cv::Matx33d K(kK.fx, 0, kK.cx, 0, kK.fy, kK.cy, 0, 0, 1);
  const Eigen::AngleAxisd aa(v.start.linear());
  const Eigen::Vector3d rv = aa.angle() * aa.axis();
  cv::Mat rvec = (cv::Mat_<double>(3, 1) << rv.x(), rv.y(), rv.z());
  cv::Mat tvec = (cv::Mat_<double>(3, 1) << v.start.translation().x(), v.start.translation().y(),
                  v.start.translation().z());
  // Tight criteria, so that OpenCV's own stopping rule does not limit the comparison.
  cv::solvePnPRefineLM(obj, img, K, cv::noArray(), rvec, tvec,
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 200, 1e-15));
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Pose3 X = Pose3::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = R(r, c);
  }
  X.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return X;
}

double angle_between(const Pose3& a, const Pose3& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

// Small far tags (30-40 px here) have a flat cost with two minima a few tenths of a radian apart;
// from the same start the two methods can stop in different ones. So: never a worse optimum than
// OpenCV's, and the same pose in all but such views.
TEST(PoseRefine, AgreesWithOpenCvsLevenbergMarquardt) {
  std::mt19937 rng(11);
  int same = 0, lower = 0;
  for (int k = 0; k < 200; ++k) {
    const View v = make_view(rng, 0.7);
    Pose3 mine = v.start;
    ASSERT_TRUE(refine_pose_lm(v.p_O, v.u, kK, &mine));
    const Pose3 cv_pose = opencv_refine(v);
    const double c_mine = reprojection_cost(v.p_O, v.u, kK, mine);
    const double c_cv = reprojection_cost(v.p_O, v.u, kK, cv_pose);
    EXPECT_LE(c_mine, c_cv * (1 + 1e-7) + 1e-12) << "view " << k << std::setprecision(12) << ": " << c_mine << " against " << c_cv;
    if (angle_between(mine, cv_pose) < 1e-6 &&
        (mine.translation() - cv_pose.translation()).norm() < 1e-6 * v.truth.translation().norm()) {
      ++same;
    } else if (c_mine < c_cv * (1 - 1e-3)) {
      ++lower;  // OpenCV stopped in a worse minimum
    }
  }
  EXPECT_GE(same, 195);
  EXPECT_GE(same + lower, 199) << same << " same, " << lower << " lower";
}

TEST(PoseRefine, GradientVanishesAtTheResult) {
  std::mt19937 rng(5);
  for (int k = 0; k < 50; ++k) {
    const View v = make_view(rng, 1.0);
    Pose3 X = v.start;
    ASSERT_TRUE(refine_pose_lm(v.p_O, v.u, kK, &X));
    // Central differences in the same left-rotation / additive-translation coordinates.
    const double c0 = reprojection_cost(v.p_O, v.u, kK, X);
    for (int j = 0; j < 6; ++j) {
      const double h = j < 3 ? 1e-6 : 1e-6 * X.translation().norm();
      Pose3 a = X, b = X;
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(j % 3) = h;
      if (j < 3) {
        a.linear() = rot(d) * X.linear();
        b.linear() = rot(-d) * X.linear();
      } else {
        a.translation() += d;
        b.translation() -= d;
      }
      const double g = (reprojection_cost(v.p_O, v.u, kK, a) - reprojection_cost(v.p_O, v.u, kK, b)) / (2 * h);
      // Relative to the cost's scale per unit step (c0 / h would be the size of a non-optimal slope).
      EXPECT_LT(std::abs(g) * h, 1e-6 * std::max(c0, 1e-3)) << "view " << k << " coordinate " << j;
    }
  }
}

TEST(PoseRefine, NoiseFreeCornersGiveTheExactPose) {
  std::mt19937 rng(3);
  for (int k = 0; k < 50; ++k) {
    const View v = make_view(rng, 0.0);
    Pose3 X = v.start;
    ASSERT_TRUE(refine_pose_lm(v.p_O, v.u, kK, &X));
    EXPECT_LT(angle_between(X, v.truth), 1e-9);
    EXPECT_LT((X.translation() - v.truth.translation()).norm(), 1e-9);
    EXPECT_NEAR((X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  }
}

TEST(PoseRefine, RejectsBadInputAndLeavesThePose) {
  std::mt19937 rng(9);
  View v = make_view(rng, 0.5);
  Pose3 X = v.start;
  v.u[2].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(refine_pose_lm(v.p_O, v.u, kK, &X));
  EXPECT_TRUE(X.isApprox(v.start, 0.0));
  v = make_view(rng, 0.5);
  X = v.start;
  X.translation().z() = -X.translation().z();  // behind the camera
  const Pose3 behind = X;
  EXPECT_FALSE(refine_pose_lm(v.p_O, v.u, kK, &X));
  EXPECT_TRUE(X.isApprox(behind, 0.0));
  EXPECT_EQ(reprojection_cost(v.p_O, v.u, kK, behind), std::numeric_limits<double>::infinity());
  X = v.start;
  EXPECT_FALSE(refine_pose_lm(v.p_O, v.u, PinholeK{0.0, 500.0, 320.0, 240.0}, &X));
}

}  // namespace
