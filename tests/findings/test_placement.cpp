// Placement on the net against the forward model: a known net point projected through the camera
// must land back at its arc/depth; the covariance against a Monte Carlo of the same model.
#include <random>

#include <gtest/gtest.h>

#include "common.hpp"
#include "netpen/findings/placement.hpp"

namespace netpen::findings {
namespace {

using test::distorted;
using test::facing_panel0;
using test::pinhole;
using test::pixel_of;
using test::square_net;

inspect::ImageDetection at_pixel(const Eigen::Vector2d& px) {
  inspect::ImageDetection d;
  d.centroid_px = px;
  d.score = 0.5;
  return d;
}

TEST(Placement, ImageCentreLandsOnTheAnalyticPoint) {
  const NetFrame net = square_net();
  const auto cam = pinhole();
  CameraPoseEstimate pose;
  pose.X_WC = facing_panel0(4.0, 2.0, 3.0);
  const auto r = place_detection(cam, net, pose, at_pixel({319.5, 239.5}), PlacementParams{});
  ASSERT_EQ(r.outcome, PlacementOutcome::kPlaced);
  EXPECT_EQ(r.placement->at.panel, 0);
  EXPECT_NEAR(r.placement->at.arc_m, 4.0, 1e-9);
  EXPECT_NEAR(r.placement->at.depth_m, 3.0, 1e-9);
  EXPECT_NEAR(r.placement->range_m, 2.0, 1e-9);
  EXPECT_NEAR(r.placement->cos_incidence, 1.0, 1e-12);
  EXPECT_NEAR(r.placement->metres_per_px, 2.0 / 400.0, 1e-12);
  // Off-centre pixel, pinhole: arc = 4 + D du / f, depth = 3 + D dv / f.
  const auto r2 = place_detection(cam, net, pose, at_pixel({319.5 + 100.0, 239.5 - 60.0}), PlacementParams{});
  ASSERT_EQ(r2.outcome, PlacementOutcome::kPlaced);
  EXPECT_NEAR(r2.placement->at.arc_m, 4.0 + 2.0 * 100.0 / 400.0, 1e-9);
  EXPECT_NEAR(r2.placement->at.depth_m, 3.0 - 2.0 * 60.0 / 400.0, 1e-9);
}

TEST(Placement, ProjectedNetPointsComeBackThroughTheDistortedCamera) {
  const NetFrame net = square_net();
  const auto cam = distorted();
  CameraPoseEstimate pose;
  // Oblique: turned 30 deg and tilted 10 deg, looking toward the corner at vertex 1 (arc 10).
  pose.X_WC = facing_panel0(8.5, 1.8, 3.0, 0.5, 0.17);
  int placed = 0;
  for (double arc : {7.9, 8.6, 9.4, 9.95, 10.4, 11.0}) {
    for (double depth : {2.2, 3.0, 3.7}) {
      const Eigen::Vector2d px = pixel_of(cam, pose.X_WC, net.point_W_m(arc, depth));
      if (!px.allFinite() || !cam.in_image(px)) continue;
      const auto r = place_detection(cam, net, pose, at_pixel(px), PlacementParams{});
      ASSERT_EQ(r.outcome, PlacementOutcome::kPlaced) << arc << " " << depth;
      EXPECT_NEAR(r.placement->at.arc_m, arc, 1e-6) << arc << " " << depth;
      EXPECT_NEAR(r.placement->at.depth_m, depth, 1e-6);
      EXPECT_EQ(r.placement->at.panel, arc < 10.0 ? 0 : 1);
      ++placed;
    }
  }
  EXPECT_GE(placed, 12);
}

TEST(Placement, OutlineGivesTheSizeOnTheNet) {
  const NetFrame net = square_net();
  const auto cam = distorted();
  CameraPoseEstimate pose;
  pose.X_WC = facing_panel0(5.0, 1.5, 4.0, 0.3, -0.1);
  // A 0.3 m circle on the net (a regular 32-gon: its Feret diameter is exactly 0.3 m).
  inspect::ImageDetection d = at_pixel(pixel_of(cam, pose.X_WC, net.point_W_m(5.2, 4.1)));
  const int n = 32;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    d.outline_px.push_back(pixel_of(cam, pose.X_WC, net.point_W_m(5.2 + 0.15 * std::cos(a), 4.1 + 0.15 * std::sin(a))));
  }
  const auto r = place_detection(cam, net, pose, d, PlacementParams{});
  ASSERT_EQ(r.outcome, PlacementOutcome::kPlaced);
  EXPECT_NEAR(r.placement->size_m, 0.3, 1e-6);
  EXPECT_NEAR(r.placement->area_m2, 0.5 * n * 0.15 * 0.15 * std::sin(2.0 * M_PI / n), 1e-6);
}

TEST(Placement, MissesAreRefusedAndCounted) {
  const NetFrame net = square_net();
  const auto cam = pinhole();
  CameraPoseEstimate pose;
  pose.X_WC = facing_panel0(4.0, 5.0, 3.0);  // panel 0 is 5 m away
  PlacementParams p;
  p.max_range_m = 4.0;
  EXPECT_EQ(place_detection(cam, net, pose, at_pixel({319.5, 239.5}), p).outcome, PlacementOutcome::kTooFar);
  pose.X_WC = facing_panel0(4.0, 2.0, 0.5);  // top rows of the image look above the net's top (z < 0)
  EXPECT_EQ(place_detection(cam, net, pose, at_pixel({319.5, 0.0}), PlacementParams{}).outcome,
            PlacementOutcome::kNoHit);
  pose.X_WC = facing_panel0(4.0, 0.3, 3.0, 1.35);  // nearly along the panel: cos(incidence) 0.22
  EXPECT_EQ(place_detection(cam, net, pose, at_pixel({319.5, 239.5}), PlacementParams{}).outcome,
            PlacementOutcome::kGrazing);
  EXPECT_EQ(place_detection(cam, net, pose, at_pixel({NAN, 3.0}), PlacementParams{}).outcome,
            PlacementOutcome::kBadInput);
}

TEST(Placement, AnalyticCovarianceHeadOn) {
  // Head-on at range D, pinhole: a position error along the panel moves the point one-to-one, the
  // normal one not at all; a yaw error (about y_C) of s rad moves it D s along the net; pixel noise
  // maps by D / f.
  const NetFrame net = square_net();
  const auto cam = pinhole();
  const double D = 2.0;
  CameraPoseEstimate pose;
  pose.X_WC = facing_panel0(4.0, D, 3.0);
  pose.covariance.setZero();
  pose.covariance(3, 3) = 0.04 * 0.04;   // p_x (along the net)
  pose.covariance(4, 4) = 0.5 * 0.5;     // p_y (normal): no effect
  pose.covariance(1, 1) = 0.01 * 0.01;   // rotation about y_C (= W z, yaw)
  PlacementParams p;
  p.pixel_sigma_px = 2.0;
  const auto r = place_detection(cam, net, pose, at_pixel({319.5, 239.5}), p);
  ASSERT_EQ(r.outcome, PlacementOutcome::kPlaced);
  const double px_m = 2.0 * D / 400.0;
  EXPECT_NEAR(r.placement->covariance(0, 0), 0.04 * 0.04 + (D * 0.01) * (D * 0.01) + px_m * px_m, 1e-8);
  EXPECT_NEAR(r.placement->covariance(1, 1), px_m * px_m, 1e-8);
  EXPECT_NEAR(r.placement->covariance(0, 1), 0.0, 1e-8);
}

TEST(Placement, CovarianceMatchesMonteCarloOfTheSameModel) {
  const NetFrame net = square_net();
  const auto cam = distorted();
  CameraPoseEstimate pose;
  pose.X_WC = facing_panel0(5.0, 1.6, 3.5, 0.4, 0.15);
  // A correlated pose covariance (rotation first), from a random factor.
  Eigen::Matrix<double, 6, 6> L = Eigen::Matrix<double, 6, 6>::Zero();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double scale[6] = {0.01, 0.01, 0.015, 0.03, 0.03, 0.02};
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j <= i; ++j) L(i, j) = (i == j ? 1.0 : 0.4 * n01(rng)) * scale[i];
  pose.covariance = L * L.transpose();
  PlacementParams p;
  p.pixel_sigma_px = 1.5;
  const Eigen::Vector2d px = pixel_of(cam, pose.X_WC, net.point_W_m(5.4, 3.2));
  const auto r = place_detection(cam, net, pose, at_pixel(px), p);
  ASSERT_EQ(r.outcome, PlacementOutcome::kPlaced);

  // Monte Carlo: perturb the pose and the pixel, intersect with the real ray-net routine.
  const int N = 40000;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  std::vector<Eigen::Vector2d> samples;
  samples.reserve(N);
  for (int k = 0; k < N; ++k) {
    Vector6d z;
    for (int i = 0; i < 6; ++i) z(i) = n01(rng);
    const Pose3 X = perturb_camera_pose(pose.X_WC, L * z);
    const Eigen::Vector2d q = px + p.pixel_sigma_px * Eigen::Vector2d(n01(rng), n01(rng));
    const PixelRay ray = pixel_ray(cam, X, q);
    const auto hit = net.intersect_ray(ray.origin_W_m, ray.direction_W, 1e-6);
    ASSERT_TRUE(hit.has_value());
    samples.emplace_back(r.placement->at.arc_m + net.arc_difference_m(hit->at.arc_m, r.placement->at.arc_m),
                         hit->at.depth_m);
    mean += samples.back();
  }
  mean /= N;
  for (const auto& s : samples) second += (s - mean) * (s - mean).transpose();
  const Eigen::Matrix2d mc = second / (N - 1);
  const Eigen::Matrix2d& P = r.placement->covariance;
  // Sampling error of a variance at N = 40000 is ~0.7 %; the linearisation adds a little.
  EXPECT_NEAR(P(0, 0), mc(0, 0), 0.04 * mc(0, 0));
  EXPECT_NEAR(P(1, 1), mc(1, 1), 0.04 * mc(1, 1));
  EXPECT_NEAR(P(0, 1), mc(0, 1), 0.04 * std::sqrt(mc(0, 0) * mc(1, 1)));
  EXPECT_GT(std::abs(mc(0, 1)), 0.05 * std::sqrt(mc(0, 0) * mc(1, 1)));  // the case has a real correlation
}

}  // namespace
}  // namespace netpen::findings
