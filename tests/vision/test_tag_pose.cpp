// estimate_tag_pose against poses constructed by hand: exact corners must give the construction
// back; the rejection rules against configurations built to violate each one; and a seeded
// Monte-Carlo check that the ambiguity rule removes flipped poses.
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include <opencv2/calib3d.hpp>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/tag_detector.hpp"
#include "netpen/vision/tag_pose.hpp"
#include "synthetic_tag.hpp"

namespace netpen::vision {
namespace {

TagObservation observe(const CameraModel& cam, const Pose3& X_CT, double size_m) {
  TagObservation obs;
  obs.id = 1;
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(cam.project(X_CT * tag_corner_in_tag(i, size_m), &obs.corners_px[i]));
  }
  obs.corners_undistorted_px = obs.corners_px;
  for (int i = 0; i < 4; ++i) obs.corners_undistorted_px[i] = cam.undistort_px(obs.corners_px[i]);
  return obs;
}

double rotation_error_deg(const Pose3& a, const Pose3& b) {
  return rad_to_deg(Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle());
}

TEST(TagPose, ExactCornersGiveTheConstructedPose) {
  const CameraModel cam = testing::pinhole_640x480();
  for (double tilt : {0.0, 25.0, 50.0}) {
    const Pose3 truth = testing::facing_pose(0.1, -0.05, 1.2, 30.0, tilt);
    const TagPoseResult r = estimate_tag_pose(observe(cam, truth, 0.16), 0.16, cam);
    ASSERT_TRUE(r.accepted) << r.reason;
    EXPECT_EQ(r.status, TagPoseStatus::kAccepted);
    EXPECT_LT((r.X_CT().translation() - truth.translation()).norm(), 1e-6);
    EXPECT_LT(rotation_error_deg(r.X_CT(), truth), 1e-5);
    EXPECT_LT(r.solutions[0].reprojection_rms_px, 1e-6);
    // View angle by construction: the tag normal is the camera's -z tilted by `tilt` about the tag's y
    // axis, and the line of sight runs from the tag centre to the camera.
    const Eigen::Vector3d n = truth.linear().col(2);
    const Eigen::Vector3d los = -truth.translation().normalized();
    EXPECT_NEAR(r.view_angle_rad, std::acos(n.dot(los)), 1e-6);
    EXPECT_NEAR(r.distance_m, truth.translation().norm(), 1e-6);
    // The other solution mirrors the normal about the line of sight: twice the view angle away. The
    // mirror is exact for IPPE's solution (an affine approximation of the perspective view); the
    // second solution is now polished to the perspective cost's own second minimum, which sits a
    // degree or two from the mirror at this 1.2 m range (measured: 1.1 and 2.3 deg).
    ASSERT_EQ(r.num_solutions, 2);
    EXPECT_NEAR(r.flip_angle_rad, 2.0 * r.view_angle_rad, deg_to_rad(3.0));
    EXPECT_GE(r.ambiguity_ratio, 0.0);
    EXPECT_LE(r.ambiguity_ratio, 1.0);
  }
}

TEST(TagPose, ExactlyMirrorSymmetricQuadsAreSolved) {
  // A square centred on the optical axis and tilted about one of its own axes projects to an exactly
  // mirror-symmetric quad, on which OpenCV 4.6's IPPE alone is off by a large fraction of the tag
  // (checked below with OpenCV directly, so the workaround is exercised, not assumed).
  const CameraModel cam = testing::pinhole_640x480();
  double worst_raw = 0;
  for (double tilt : {20.0, 40.0}) {
    for (double size : {0.16, 0.08}) {
      const Pose3 truth = testing::facing_pose(0.0, 0.0, 1.2, 0.0, tilt);
      const TagObservation obs = observe(cam, truth, size);
      std::vector<cv::Point3d> obj;
      std::vector<cv::Point2d> img;
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d o = tag_corner_in_tag(i, size);
        obj.emplace_back(o.x(), o.y(), o.z());
        img.emplace_back(obs.corners_undistorted_px[i].x(), obs.corners_undistorted_px[i].y());
      }
      std::vector<cv::Mat> rv, tv;
      cv::solvePnPGeneric(obj, img, cam.K(), cv::noArray(), rv, tv, false, cv::SOLVEPNP_IPPE_SQUARE);
      double raw_best = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < rv.size(); ++k) {
        std::vector<cv::Point2d> proj;
        cv::projectPoints(obj, rv[k], tv[k], cam.K(), cv::noArray(), proj);
        double e = 0;
        for (int i = 0; i < 4; ++i) e += std::pow(cv::norm(proj[i] - img[i]), 2);
        if (std::isfinite(e)) raw_best = std::min(raw_best, std::sqrt(e / 4));
      }
      std::printf("tilt %.0f deg, %.2f m tag: raw IPPE best RMS %.3g px\n", tilt, size, raw_best);
      worst_raw = std::max(worst_raw, std::isfinite(raw_best) ? raw_best : 1e9);
      const TagPoseResult r = estimate_tag_pose(obs, size, cam);
      ASSERT_TRUE(r.accepted) << r.reason;
      EXPECT_LT((r.X_CT().translation() - truth.translation()).norm(), 1e-6) << tilt << " " << size;
      EXPECT_LT(rotation_error_deg(r.X_CT(), truth), 1e-4) << tilt << " " << size;
    }
  }
  EXPECT_GT(worst_raw, 1.0);  // the degenerate case really is exercised
}

TEST(TagPose, DistortedCameraUsesUndistortedCorners) {
  CameraIntrinsics in = testing::pinhole_640x480().intrinsics();
  in.model = DistortionModel::kPlumbBob;
  in.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
  const CameraModel cam(in);
  const Pose3 truth = testing::facing_pose(0.35, 0.2, 1.0, -15.0, 30.0);
  TagObservation obs = observe(cam, truth, 0.16);
  const TagPoseResult r = estimate_tag_pose(obs, 0.16, cam);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_LT((r.X_CT().translation() - truth.translation()).norm(), 1e-6);
  // Feeding the distorted corners as if undistorted gives a visibly worse pose: the check is real.
  obs.corners_undistorted_px = obs.corners_px;
  const TagPoseResult wrong = estimate_tag_pose(obs, 0.16, cam);
  EXPECT_GT((wrong.X_CT().translation() - truth.translation()).norm(), 1e-3);
}

TEST(TagPose, SecondSolutionIsTheMirrorOfTheFirst) {
  const CameraModel cam = testing::pinhole_640x480();
  const Pose3 truth = testing::facing_pose(0.0, 0.0, 1.0, 0.0, 30.0);
  const TagPoseResult r = estimate_tag_pose(observe(cam, truth, 0.16), 0.16, cam);
  ASSERT_EQ(r.num_solutions, 2);
  // The flipped pose mirrors the tilt about the line of sight: about 2 x 30 deg between normals.
  EXPECT_NEAR(rad_to_deg(r.flip_angle_rad), 60.0, 5.0);
  EXPECT_GT(r.solutions[1].reprojection_rms_px, r.solutions[0].reprojection_rms_px);
}

// Review defect: only the best solution was polished, so the chi-square gap between the two
// (mapping's single-tag flip test) compared a least-squares optimum with IPPE's approximation of the
// other, inflating the gap under noise. Now both are local optima: a further LM step from either
// cannot lower its error, and the second stays the mirror (its own basin), not a copy of the best.
TEST(TagPose, BothSolutionsArePolishedEachInItsOwnBasin) {
  const CameraModel cam = testing::pinhole_640x480();
  std::mt19937 rng(3);
  std::normal_distribution<double> N(0.0, 0.5);
  int checked = 0;
  for (int i = 0; i < 30; ++i) {
    const Pose3 truth = testing::facing_pose(0.05 * (i % 5), -0.04, 1.4, 10.0 * (i % 3), 15.0 + i % 10);
    TagObservation obs = observe(cam, truth, 0.12);
    for (auto& c : obs.corners_undistorted_px) c += Eigen::Vector2d(N(rng), N(rng));
    const TagPoseResult r = estimate_tag_pose(obs, 0.12, cam);
    if (r.num_solutions != 2) continue;
    ++checked;
    EXPECT_LE(r.solutions[0].reprojection_rms_px, r.solutions[1].reprojection_rms_px);
    EXPECT_GT(rotation_error_deg(r.solutions[0].X_CT, r.solutions[1].X_CT), 5.0) << i;
    std::vector<cv::Point3d> object;
    std::vector<cv::Point2d> image;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d o = tag_corner_in_tag(k, 0.12);
      object.emplace_back(o.x(), o.y(), o.z());
      image.emplace_back(obs.corners_undistorted_px[k].x(), obs.corners_undistorted_px[k].y());
    }
    for (int s = 0; s < 2; ++s) {
      const Pose3& X = r.solutions[static_cast<std::size_t>(s)].X_CT;
      const Eigen::AngleAxisd aa(X.linear());
      const Eigen::Vector3d rv = aa.angle() * aa.axis();
      cv::Mat rvec = (cv::Mat_<double>(3, 1) << rv.x(), rv.y(), rv.z());
      cv::Mat tvec = (cv::Mat_<double>(3, 1) << X.translation().x(), X.translation().y(), X.translation().z());
      cv::solvePnPRefineLM(object, image, cam.K(), cv::noArray(), rvec, tvec);
      std::vector<cv::Point2d> proj;
      cv::projectPoints(object, rvec, tvec, cam.K(), cv::noArray(), proj);
      double sum = 0.0;
      for (int k = 0; k < 4; ++k) sum += std::pow(cv::norm(proj[k] - image[k]), 2);
      const double refined_rms = std::sqrt(sum / 4.0);
      EXPECT_GT(refined_rms, r.solutions[static_cast<std::size_t>(s)].reprojection_rms_px - 1e-3)
          << "solution " << s << " of view " << i << " is not a local optimum";
    }
  }
  EXPECT_GE(checked, 20);
}

TEST(TagPose, RejectionRules) {
  const CameraModel cam = testing::pinhole_640x480();
  // 0.05 m tag at 3 m: about 8 px.
  EXPECT_EQ(estimate_tag_pose(observe(cam, testing::facing_pose(0, 0, 3.0, 0, 10), 0.05), 0.05, cam).status,
            TagPoseStatus::kTooSmall);
  // Seen 80 deg off its normal.
  const TagPoseResult edge_on =
      estimate_tag_pose(observe(cam, testing::facing_pose(0.05, 0, 0.5, 0, 80), 0.16), 0.16, cam);
  EXPECT_EQ(edge_on.status, TagPoseStatus::kShallowView) << edge_on.reason;
  EXPECT_NE(edge_on.reason.find("view angle"), std::string::npos);
  // Corners that no square explains: one corner dragged by 20 px.
  TagObservation bent = observe(cam, testing::facing_pose(0, 0, 1.0, 0, 10), 0.16);
  bent.corners_undistorted_px[2] += Eigen::Vector2d(20, 0);
  EXPECT_EQ(estimate_tag_pose(bent, 0.16, cam).status, TagPoseStatus::kBadFit);
  TagObservation nan = observe(cam, testing::facing_pose(0, 0, 1.0, 0, 10), 0.16);
  nan.corners_undistorted_px[1].x() = std::nan("");
  EXPECT_EQ(estimate_tag_pose(nan, 0.16, cam).status, TagPoseStatus::kInvalidInput);
  EXPECT_EQ(estimate_tag_pose(observe(cam, testing::facing_pose(0, 0, 1.0, 0, 10), 0.16), 0.0, cam).status,
            TagPoseStatus::kInvalidInput);
}

// Small and mid-size tags under 0.2 px corner noise: some best solutions are the flipped pose. The
// default rules (size, then ambiguity) must remove most of them while keeping a useful share.
TEST(TagPose, DefaultRulesRemoveMostFlips) {
  const CameraModel cam = testing::pinhole_640x480();
  std::mt19937 rng(1234);
  std::normal_distribution<double> noise(0.0, 0.2);
  int trials = 0, flips_all = 0, flips_accepted = 0, accepted = 0, ambiguous = 0, small = 0;
  for (double size : {0.1, 0.15, 0.2}) {      // 20, 30, 40 px at 2.5 m
    for (double tilt : {10.0, 20.0, 40.0}) {
      for (int k = 0; k < 100; ++k, ++trials) {
        const Pose3 truth = testing::facing_pose(0.0, 0.0, 2.5, 0.0, tilt);
        TagObservation obs = observe(cam, truth, size);
        for (auto& c : obs.corners_undistorted_px) c += Eigen::Vector2d(noise(rng), noise(rng));
        const TagPoseResult r = estimate_tag_pose(obs, size, cam);
        const bool flipped = rotation_error_deg(r.X_CT(), truth) > 15.0;
        flips_all += flipped;
        if (r.accepted) {
          ++accepted;
          flips_accepted += flipped;
        }
        ambiguous += r.status == TagPoseStatus::kAmbiguous;
        small += r.status == TagPoseStatus::kTooSmall;
      }
    }
  }
  const double rate_all = static_cast<double>(flips_all) / trials;
  const double rate_accepted = static_cast<double>(flips_accepted) / std::max(accepted, 1);
  std::printf("flips: %d/%d overall, %d/%d accepted; rejected %d too small, %d ambiguous\n", flips_all, trials,
              flips_accepted, accepted, small, ambiguous);
  EXPECT_GT(flips_all, trials / 20);  // the situation is genuinely ambiguous
  EXPECT_GT(ambiguous, 0);
  EXPECT_GT(small, 0);
  EXPECT_GT(accepted, trials / 4);
  EXPECT_LT(rate_accepted, 0.25 * rate_all);
}

TEST(TagPose, DetectedSyntheticTagGivesPoseWithinMillimetres) {
  const CameraModel cam = testing::pinhole_640x480();
  const testing::SceneTag tag{17, 0.16, testing::facing_pose(0.1, 0.05, 1.0, 25.0, 30.0)};
  TagDetectorParams dp;
  dp.decimate = 1.0;
  const auto obs = TagDetector(dp).detect(testing::render_tags(cam, {tag}), &cam);
  ASSERT_EQ(obs.size(), 1u);
  const TagPoseResult r = estimate_tag_pose(obs[0], tag.size_m, cam);
  ASSERT_TRUE(r.accepted) << r.reason;
  EXPECT_LT((r.X_CT().translation() - tag.X_CT.translation()).norm(), 0.005);
  EXPECT_LT(rotation_error_deg(r.X_CT(), tag.X_CT), 1.5);
}

TEST(TagPoseParams, ParsesAndRejects) {
  const TagPoseParams p = parse_tag_pose_params(io::YamlNode::parse_string(
      "max_view_angle_deg: 60\nmin_side_px: 20\nmax_ambiguity_ratio: 0.3\nmax_flip_angle_deg: 5\n"
      "max_reprojection_rms_px: 1\n",
      "p.yaml"));
  EXPECT_DOUBLE_EQ(p.max_view_angle_deg, 60.0);
  EXPECT_DOUBLE_EQ(p.min_side_px, 20.0);
  EXPECT_DOUBLE_EQ(p.max_ambiguity_ratio, 0.3);
  EXPECT_DOUBLE_EQ(p.max_flip_angle_deg, 5.0);
  EXPECT_DOUBLE_EQ(p.max_reprojection_rms_px, 1.0);
  EXPECT_THROW(parse_tag_pose_params(io::YamlNode::parse_string("max_ambiguity_ratio: 2\n", "p.yaml")), io::ConfigError);
  EXPECT_THROW(parse_tag_pose_params(io::YamlNode::parse_string("max_view_angle: 2\n", "p.yaml")), io::ConfigError);
  EXPECT_NO_THROW(validate(TagPoseParams{}));
}

}  // namespace
}  // namespace netpen::vision
