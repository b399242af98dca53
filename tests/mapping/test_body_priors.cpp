// Static bodies with pose priors, uncalibrated cameras, and their residuals (docs/mapping.md,
// "Pose priors and bodies"). Synthetic surveys without IMU or depth (as a TagSLAM project).
#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "netpen/mapping/internal/prior_residuals.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "synthetic.hpp"

namespace netpen::mapping {
namespace {

using testing::make_survey;
using testing::ring_of_tags;

Pose3 rot_z(double a, const Eigen::Vector3d& p = Eigen::Vector3d::Zero()) {
  return make_pose(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(), p);
}

// The survey without its IMU and depth streams: nothing but the tags and the priors set the frame.
testing::SyntheticSurvey vision_only_survey(const TagMap& truth, unsigned seed) {
  testing::SyntheticSurvey s = make_survey(truth, 900, 10.0, 0.3, seed);
  s.rec.imu.clear();
  s.rec.depth.clear();
  return s;
}

MapBuilderParams params_for(const TagMap& truth) {
  MapBuilderParams p;
  p.default_tag_size_m = truth.all_tags().front().size_m;
  p.use_gravity_prior = false;
  p.use_depth_prior = false;
  p.compute_covariance = false;
  p.num_threads = 1;
  // Without gravity a single tag's planar flip is decided by the keyframe next in time (as with
  // config/mapping/map-builder-tagslam.yaml).
  p.flip_neighbour_max_s = 0.5;
  return p;
}

// A body at X_WB holding the given tags at their true poses, with a tight prior.
MapBuilderParams::StaticBody body_with(const TagMap& truth, const std::vector<int>& ids, const Pose3& X_WB) {
  MapBuilderParams::StaticBody b;
  b.name = "wall";
  MapBuilderParams::PosePrior pr;
  pr.X = X_WB;
  pr.position_sigma_m.setConstant(1e-4);
  pr.rotation_sigma_rad.setConstant(1e-5);
  b.prior = pr;
  for (int id : ids) {
    MapBuilderParams::BodyTag bt;
    bt.id = id;
    bt.X_BT.X = X_WB.inverse() * truth.find(id)->X_WT;
    bt.X_BT.position_sigma_m.setConstant(1e-4);
    bt.X_BT.rotation_sigma_rad.setConstant(1e-5);
    b.tags.push_back(bt);
  }
  return b;
}

double max_position_error(const TagMap& built, const TagMap& truth, int* mapped) {
  double worst = 0;
  *mapped = 0;
  for (const auto& t : truth.all_tags()) {
    if (const MapTag* m = built.find(t.id)) {
      worst = std::max(worst, (m->X_WT.translation() - t.X_WT.translation()).norm());
      ++*mapped;
    }
  }
  return worst;
}

TEST(BodyPriors, PriorsSetTheGaugeWithoutAlignment) {
  const TagMap truth = ring_of_tags(24, 2.0, 0.15, 1.0, 1.6);
  const auto s = vision_only_survey(truth, 3);
  MapBuilderParams p = params_for(truth);
  // The body frame is not the map frame: a rotation and an offset.
  p.bodies.push_back(body_with(truth, {0, 3}, rot_z(0.7, Eigen::Vector3d(0.5, -0.2, 1.0))));
  MapBuildReport rep;
  const TagMap built = MapBuilder(p).build(s.rec, &rep);
  EXPECT_TRUE(rep.gauge_from_priors);
  EXPECT_EQ(rep.body_priors, 1);
  EXPECT_EQ(rep.tags_in_bodies, 2);
  EXPECT_EQ(rep.prior_alignment_support, 2);
  int mapped = 0;
  // Compared with truth as it is, no alignment: the priors alone put the map in the world frame. The
  // two prior tags are held at 0.1 mm; the others carry the ring's vision-only drift (centimetres);
  // the unanchored frame (the first keyframe's, 0.8 m from the ring's centre, yawed) would be metres off.
  EXPECT_LT(max_position_error(built, truth, &mapped), 0.15);
  EXPECT_EQ(mapped, 24);
  for (int id : {0, 3}) EXPECT_LT((built.find(id)->X_WT.translation() - truth.find(id)->X_WT.translation()).norm(), 1e-3);
  EXPECT_TRUE(rep.suspect_prior_tags.empty());
  ASSERT_EQ(rep.body_poses.size(), 1u);
  EXPECT_LT((rep.body_poses[0].second.translation() - Eigen::Vector3d(0.5, -0.2, 1.0)).norm(), 1e-3);
}

TEST(BodyPriors, AContradictingPriorTagIsReported) {
  const TagMap truth = ring_of_tags(24, 2.0, 0.15, 1.0, 1.6);
  const auto s = vision_only_survey(truth, 5);
  MapBuilderParams p = params_for(truth);
  MapBuilderParams::StaticBody b = body_with(truth, {0, 2, 4}, Pose3::Identity());
  // Tag 4's surveyed pose is wrong by 0.2 m and 30 deg: the two others outvote it in the alignment,
  // and its views cannot agree with a prior held at 0.1 mm.
  b.tags[2].X_BT.X = b.tags[2].X_BT.X * rot_z(0.52, Eigen::Vector3d(0.2, 0.0, 0.0));
  p.bodies.push_back(b);
  MapBuildReport rep;
  const TagMap built = MapBuilder(p).build(s.rec, &rep);
  EXPECT_EQ(rep.prior_alignment_support, 2);
  ASSERT_EQ(rep.suspect_prior_tags.size(), 1u);
  EXPECT_EQ(rep.suspect_prior_tags[0], 4);
  // The consistent priors still hold the map: tag 0 where it is. (A sparse vision-only ring bends to
  // meet the held prior of tag 4 with little reprojection cost: the alignment is what tells.)
  EXPECT_LT((built.find(0)->X_WT.translation() - truth.find(0)->X_WT.translation()).norm(), 5e-3);
}

TEST(BodyPriors, ARigidBodyWithoutPriorKeepsItsLayout) {
  const TagMap truth = ring_of_tags(24, 2.0, 0.15, 1.0, 1.6);
  const auto s = vision_only_survey(truth, 7);
  MapBuilderParams p = params_for(truth);
  MapBuilderParams::StaticBody b = body_with(truth, {1, 2}, Pose3::Identity());
  b.prior.reset();
  // A layout that disagrees with the views by 5 cm: held at 0.1 mm, the layout wins.
  b.tags[1].X_BT.X.translation() += Eigen::Vector3d(0.0, 0.0, 0.05);
  p.bodies.push_back(b);
  MapBuildReport rep;
  const TagMap built = MapBuilder(p).build(s.rec, &rep);
  EXPECT_FALSE(rep.gauge_from_priors);
  const Pose3 X_12 = built.find(1)->X_WT.inverse() * built.find(2)->X_WT;
  const Pose3 want = b.tags[0].X_BT.X.inverse() * b.tags[1].X_BT.X;
  EXPECT_LT((X_12.translation() - want.translation()).norm(), 1e-3);
}

TEST(BodyPriors, AnUncalibratedCameraIsPlacedFromTheData) {
  const TagMap truth = ring_of_tags(24, 2.0, 0.15, 1.0, 1.6);
  testing::SyntheticSurvey s = vision_only_survey(truth, 11);
  // A second camera looking 40 deg to the side, 12 cm off the rig origin; same stamps.
  const Pose3 X_GC1 = rot_z(0.0, Eigen::Vector3d(0.05, 0.12, -0.03)) *
                      make_pose(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d::Zero());
  const vision::CameraModel cam1(s.rec.cameras[0].intrinsics(), X_GC1);
  std::mt19937 rng(99);
  const std::size_t n = s.rec.frames.size();
  for (std::size_t i = 0; i < n; ++i) {
    DetectionFrame f = testing::observe_frame(cam1, s.truth[i], truth, 0.3, rng, s.rec.frames[i].capture_stamp);
    f.camera_index = 1;
    s.rec.frames.push_back(f);
  }
  // The uncalibrated camera's file states no mount.
  s.rec.cameras.push_back(vision::CameraModel(s.rec.cameras[0].intrinsics()));
  std::stable_sort(s.rec.frames.begin(), s.rec.frames.end(),
                   [](const DetectionFrame& a, const DetectionFrame& b) { return a.capture_stamp < b.capture_stamp; });
  MapBuilderParams p = params_for(truth);
  p.uncalibrated_cameras = {1};
  p.optimize_extrinsics = true;
  MapBuildReport rep;
  MapBuilder(p).build(s.rec, &rep);
  ASSERT_EQ(rep.cameras_initialized_from_data, std::vector<int>{1});
  EXPECT_TRUE(rep.cameras_unplaced.empty());
  const Pose3& got = rep.camera_extrinsics[1];
  EXPECT_LT((got.translation() - X_GC1.translation()).norm(), 3e-3);
  EXPECT_LT(Eigen::AngleAxisd(got.linear().transpose() * X_GC1.linear()).angle(), 3e-3);
}

// The residuals against a separate computation of the same error (Eigen's AngleAxis).
TEST(BodyPriors, ResidualsAreTheLocalPoseErrorOverSigma) {
  const Pose3 X_WB = rot_z(0.3, Eigen::Vector3d(1, 2, 3));
  const Pose3 X_BT0 = make_pose(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix(),
                                Eigen::Vector3d(0.2, -0.1, 0.05));
  const Eigen::Vector3d dth(0.01, -0.02, 0.005), dp(0.003, 0.001, -0.002);
  const Pose3 X_BT = make_pose(X_BT0.linear() * Eigen::AngleAxisd(dth.norm(), dth.normalized()).toRotationMatrix(),
                               X_BT0.translation() + X_BT0.linear() * dp);
  const Pose3 X_WT = X_WB * X_BT;
  internal::TagInBodyResidual r;
  r.R0 = Eigen::Quaterniond(X_BT0.linear());
  r.p0 = X_BT0.translation();
  r.inv_sigma_rot = Eigen::Vector3d(100, 200, 300);
  r.inv_sigma_pos = Eigen::Vector3d(10, 20, 30);
  const Eigen::Quaterniond qb(X_WB.linear()), qt(X_WT.linear());
  const double xb[7] = {qb.x(), qb.y(), qb.z(), qb.w(), X_WB.translation().x(), X_WB.translation().y(), X_WB.translation().z()};
  const double q[4] = {qt.x(), qt.y(), qt.z(), qt.w()};
  const double pt[3] = {X_WT.translation().x(), X_WT.translation().y(), X_WT.translation().z()};
  double res[6];
  ASSERT_TRUE(r(xb, q, pt, res));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(res[i], dth[i] * r.inv_sigma_rot[i], 1e-9);
    EXPECT_NEAR(res[3 + i], dp[i] * r.inv_sigma_pos[i], 1e-9);
  }
  internal::PosePriorResidual pp;
  pp.R0 = Eigen::Quaterniond(X_BT0.linear());
  pp.p0 = X_BT0.translation();
  const Eigen::Quaterniond qbt(X_BT.linear());
  const double x[7] = {qbt.x(), qbt.y(), qbt.z(), qbt.w(), X_BT.translation().x(), X_BT.translation().y(), X_BT.translation().z()};
  ASSERT_TRUE(pp(x, res));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(res[i], dth[i], 1e-9);
    EXPECT_NEAR(res[3 + i], dp[i], 1e-9);
  }
}

TEST(BodyPriors, BadParametersAreRejected) {
  MapBuilderParams p;
  MapBuilderParams::StaticBody b;
  b.name = "x";
  b.prior = MapBuilderParams::PosePrior{};
  b.prior->position_sigma_m.x() = 0.0;
  p.bodies.push_back(b);
  EXPECT_THROW(MapBuilder{p}, std::invalid_argument);
  p.bodies[0].prior->position_sigma_m.x() = 1e-3;
  p.reference_tag_id = 3;  // two gauges
  EXPECT_THROW(MapBuilder{p}, std::invalid_argument);
  p.reference_tag_id = -1;
  p.uncalibrated_cameras = {0};
  EXPECT_THROW(MapBuilder{p}, std::invalid_argument);
}

}  // namespace
}  // namespace netpen::mapping
