// TagDetector against an independent supersampled reference rendering (synthetic_tag.hpp): corner
// order, pixel convention, undistorted corners, filters, bad input, parameter parsing.
#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/tag_detector.hpp"
#include "netpen/vision/tag_pose.hpp"
#include "synthetic_tag.hpp"

namespace netpen::vision {
namespace {

using testing::SceneTag;

TagDetectorParams exact_params() {
  TagDetectorParams p;
  p.decimate = 1.0;
  p.refine_edges = false;
  return p;
}

struct CornerErrors {
  double max_px = 0.0;
  Eigen::Vector2d mean_signed = Eigen::Vector2d::Zero();
  int n = 0;
};

void accumulate(CornerErrors* e, const std::array<Eigen::Vector2d, 4>& got, const std::array<Eigen::Vector2d, 4>& want) {
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d d = got[i] - want[i];
    e->max_px = std::max(e->max_px, d.norm());
    e->mean_signed = (e->mean_signed * e->n + d) / (e->n + 1);
    ++e->n;
  }
}

// A wrong corner order would show as errors of a whole tag side (tens of px); a wrong pixel
// convention as a mean offset of half a pixel. Rolls of 95 and 180 deg make the order unambiguous.
// Full-resolution edge refinement is the most accurate libapriltag 3.3 mode on tilted tags (without
// it, the quad fit is biased by up to 0.55 px at 35 deg tilt; see docs/vision-frontend.md).
TEST(TagDetector, CornerOrderAndPixelConventionMatchProjection) {
  const CameraModel cam = testing::pinhole_640x480();
  TagDetectorParams p;
  p.decimate = 1.0;
  const TagDetector det(p);
  CornerErrors err;
  for (double roll : {0.0, 20.0, 95.0, 180.0, -70.0}) {
    for (double tilt : {0.0, 35.0}) {
      const SceneTag tag{7, 0.16, testing::facing_pose(0.05, -0.03, 1.0, roll, tilt)};
      const auto obs = det.detect(testing::render_tags(cam, {tag}), &cam);
      ASSERT_EQ(obs.size(), 1u) << "roll " << roll << " tilt " << tilt;
      EXPECT_EQ(obs[0].id, 7);
      EXPECT_EQ(obs[0].hamming, 0);
      CornerErrors one;
      accumulate(&one, obs[0].corners_px, testing::true_corners(cam, tag));
      EXPECT_LT(one.max_px, 0.3) << "roll " << roll << " tilt " << tilt;
      accumulate(&err, obs[0].corners_px, testing::true_corners(cam, tag));
    }
  }
  EXPECT_LT(err.mean_signed.norm(), 0.15) << err.mean_signed.transpose();
}

TEST(TagDetector, DefaultParamsAreSubPixelToo) {
  const CameraModel cam = testing::pinhole_640x480();
  const TagDetector det;  // decimate 2, refine_edges on
  CornerErrors err;
  for (double roll : {0.0, 30.0, 120.0}) {
    const SceneTag tag{3, 0.16, testing::facing_pose(-0.1, 0.05, 1.2, roll, 25.0)};
    const auto obs = det.detect(testing::render_tags(cam, {tag}), &cam);
    ASSERT_EQ(obs.size(), 1u);
    accumulate(&err, obs[0].corners_px, testing::true_corners(cam, tag));
  }
  EXPECT_LT(err.max_px, 0.35);
  EXPECT_LT(err.mean_signed.norm(), 0.2) << err.mean_signed.transpose();
}

TEST(TagDetector, UndistortedCornersAreTheIdealPinholeProjection) {
  CameraIntrinsics in = testing::pinhole_640x480().intrinsics();
  in.model = DistortionModel::kPlumbBob;
  in.distortion = {-0.25, 0.08, 0.0, 0.0, 0.0};  // strong barrel, so that a mix-up shows
  const CameraModel cam(in);
  TagDetectorParams p;
  p.decimate = 1.0;
  const TagDetector det(p);
  const SceneTag tag{11, 0.16, testing::facing_pose(0.30, 0.18, 1.0, 10.0, 20.0)};  // near a corner
  const auto obs = det.detect(testing::render_tags(cam, {tag}), &cam);
  ASSERT_EQ(obs.size(), 1u);
  CornerErrors dist, ideal;
  accumulate(&dist, obs[0].corners_px, testing::true_corners(cam, tag));
  std::array<Eigen::Vector2d, 4> want{};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = tag.X_CT * tag_corner_in_tag(i, tag.size_m);
    want[i] = Eigen::Vector2d(in.fx * p.x() / p.z() + in.cx, in.fy * p.y() / p.z() + in.cy);
  }
  accumulate(&ideal, obs[0].corners_undistorted_px, want);
  EXPECT_LT(dist.max_px, 0.35);
  EXPECT_LT(ideal.max_px, 0.5);
  // And the distortion is large there: distorted and ideal corners are pixels apart.
  EXPECT_GT((obs[0].corners_px[0] - obs[0].corners_undistorted_px[0]).norm(), 1.0);
}

TEST(TagDetector, SeveralTagsSortedById) {
  const CameraModel cam = testing::pinhole_640x480();
  const TagDetector det;
  const std::vector<SceneTag> tags{{21, 0.12, testing::facing_pose(0.25, 0.0, 1.5, 0, 10)},
                                   {4, 0.12, testing::facing_pose(-0.25, 0.0, 1.5, 0, -10)},
                                   {13, 0.12, testing::facing_pose(0.0, 0.2, 1.5, 45, 0)},
                                   {0, 0.12, testing::facing_pose(0.0, -0.2, 1.5, 0, 0)}};
  DetectionStats st;
  const auto obs = det.detect(testing::render_tags(cam, tags), &cam, &st);
  ASSERT_EQ(obs.size(), 4u);
  EXPECT_EQ(obs[0].id, 0);
  EXPECT_EQ(obs[1].id, 4);
  EXPECT_EQ(obs[2].id, 13);
  EXPECT_EQ(obs[3].id, 21);
  EXPECT_EQ(st.decoded, 4);
  EXPECT_EQ(st.accepted, 4);
  EXPECT_FALSE(st.frame_rejected);
}

TEST(TagDetector, OtherFamilyIsDetectedOnlyByItsDetector) {
  const CameraModel cam = testing::pinhole_640x480();
  const SceneTag tag{42, 0.16, testing::facing_pose(0.0, 0.0, 1.0, 15, 10)};
  const cv::Mat img = testing::render_tags(cam, {tag}, "tagStandard41h12");
  TagDetectorParams p = exact_params();
  p.family = "tagStandard41h12";
  const auto obs = TagDetector(p).detect(img, &cam);
  ASSERT_EQ(obs.size(), 1u);
  EXPECT_EQ(obs[0].id, 42);
  CornerErrors err;
  accumulate(&err, obs[0].corners_px, testing::true_corners(cam, tag));
  EXPECT_LT(err.max_px, 0.3);
  EXPECT_TRUE(TagDetector(exact_params()).detect(img, &cam).empty());
}

TEST(TagDetector, FiltersRejectAndCount) {
  const CameraModel cam = testing::pinhole_640x480();
  const cv::Mat img = testing::render_tags(cam, {{5, 0.16, testing::facing_pose(0, 0, 1.0, 0, 0)}});
  // The black square is 80 px wide, so 6400 px^2.
  TagDetectorParams p;
  p.min_area_px = 7000.0;
  DetectionStats st;
  EXPECT_TRUE(TagDetector(p).detect(img, nullptr, &st).empty());
  EXPECT_EQ(st.decoded, 1);
  EXPECT_EQ(st.rejected_area, 1);
  p.min_area_px = 6000.0;
  EXPECT_EQ(TagDetector(p).detect(img).size(), 1u);
  p.min_margin = 1e6;
  EXPECT_TRUE(TagDetector(p).detect(img, nullptr, &st).empty());
  EXPECT_EQ(st.rejected_margin, 1);
  EXPECT_EQ(st.accepted, 0);
}

TEST(TagDetector, QuadAreaIsShoelace) {
  const std::array<Eigen::Vector2d, 4> sq{Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 0), Eigen::Vector2d(4, 3),
                                          Eigen::Vector2d(0, 3)};
  EXPECT_DOUBLE_EQ(quad_area_px(sq), 12.0);
}

TEST(TagDetector, BadInputGivesNoDetectionsOrClearErrors) {
  const TagDetector det;
  DetectionStats st;
  EXPECT_TRUE(det.detect(ImageU8{}, nullptr, &st).empty());
  EXPECT_FALSE(st.frame_rejected);
  ImageU8 broken{64, 48, std::vector<std::uint8_t>(10, 0)};
  EXPECT_TRUE(det.detect(broken, nullptr, &st).empty());
  EXPECT_TRUE(st.frame_rejected);
  EXPECT_TRUE(det.detect(cv::Mat(), nullptr, &st).empty());
  // A blank frame: nothing to find.
  EXPECT_TRUE(det.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))).empty());
  EXPECT_THROW(det.detect(cv::Mat(48, 64, CV_16UC1, cv::Scalar(0))), std::invalid_argument);
  const CameraModel cam = testing::pinhole_640x480();
  EXPECT_THROW(det.detect(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), &cam), std::invalid_argument);
}

// Red-team finding (issue 19): libapriltag's quad threshold segfaulted on images under 5 rows at
// decimate 2 (3 at decimate 1). Every small size, both ways and at every decimate, through
// detect() and track() (with and without ROI tracking), gives no tags and a rejected frame.
TEST(TagDetector, ImagesTooSmallForLibapriltagAreRejectedNotSearched) {
  for (double decimate : {1.0, 1.5, 2.0, 3.0, 8.0}) {
    for (bool roi : {false, true}) {
      TagDetectorParams p;
      p.decimate = decimate;
      p.roi.enabled = roi;
      TagDetector det(p);
      const int min_px = det.min_image_side_px();
      EXPECT_GE(min_px, 4);
      for (int small = 1; small < min_px; ++small) {
        for (const auto& [w, h] : {std::pair{640, small}, std::pair{small, 480}, std::pair{small, small}}) {
          const ImageU8 img{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h, 128)};
          DetectionStats st;
          EXPECT_TRUE(det.detect(img, nullptr, &st).empty());
          EXPECT_TRUE(st.frame_rejected) << w << "x" << h << " at decimate " << decimate;
          st = {};
          EXPECT_TRUE(det.track(img, nullptr, &st).empty());
          EXPECT_TRUE(st.frame_rejected) << w << "x" << h << " at decimate " << decimate << " roi " << roi;
        }
      }
      // The smallest accepted size is searched (and has nothing to find).
      const ImageU8 ok{min_px, min_px, std::vector<std::uint8_t>(static_cast<std::size_t>(min_px) * min_px, 128)};
      DetectionStats st;
      EXPECT_TRUE(det.detect(ok, nullptr, &st).empty());
      EXPECT_FALSE(st.frame_rejected);
      EXPECT_EQ(st.searched_pixels, static_cast<long>(min_px) * min_px);
    }
  }
}

TEST(TagDetector, ImageU8ColourAndMovedDetectorAgree) {
  const CameraModel cam = testing::pinhole_640x480();
  const cv::Mat img = testing::render_tags(cam, {{9, 0.16, testing::facing_pose(0.02, 0.01, 0.9, 33, 20)}});
  TagDetector a;
  const auto ref = a.detect(img);
  ASSERT_EQ(ref.size(), 1u);
  ImageU8 u8{img.cols, img.rows, std::vector<std::uint8_t>(img.datastart, img.dataend)};
  TagDetector b(std::move(a));
  cv::Mat bgr;
  cv::Mat channels[] = {img, img, img};
  cv::merge(channels, 3, bgr);
  for (const auto& obs : {b.detect(u8), b.detect(bgr)}) {
    ASSERT_EQ(obs.size(), 1u);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(obs[0].corners_px[i], ref[0].corners_px[i]);
  }
}

TEST(TagDetectorParams, ParsesEveryKeyAndRejectsBadOnes) {
  const auto node = io::YamlNode::parse_string(
      "family: tagStandard41h12\ndecimate: 1.5\nsigma: 0.8\nrefine_edges: false\nsharpening: 0.5\n"
      "threads: 2\nmin_area_px: 50\nmax_hamming: 0\nmin_margin: 25\n",
      "detector.yaml");
  const TagDetectorParams p = parse_tag_detector_params(node);
  EXPECT_EQ(p.family, "tagStandard41h12");
  EXPECT_DOUBLE_EQ(p.decimate, 1.5);
  EXPECT_DOUBLE_EQ(p.sigma, 0.8);
  EXPECT_FALSE(p.refine_edges);
  EXPECT_DOUBLE_EQ(p.sharpening, 0.5);
  EXPECT_EQ(p.threads, 2);
  EXPECT_DOUBLE_EQ(p.min_area_px, 50.0);
  EXPECT_EQ(p.max_hamming, 0);
  EXPECT_DOUBLE_EQ(p.min_margin, 25.0);
  auto error_of = [](const std::string& text) {
    try {
      parse_tag_detector_params(io::YamlNode::parse_string(text, "d.yaml"));
    } catch (const io::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of("{}"), "");
  EXPECT_NE(error_of("family: aruco4x4\n").find("tag36h11"), std::string::npos);
  EXPECT_NE(error_of("decimate: 0.5\n").find("d.yaml:1: decimate"), std::string::npos);
  EXPECT_NE(error_of("max_hamming: 4\n").find("max_hamming"), std::string::npos);
  EXPECT_NE(error_of("min_margin: .nan\n").find("finite"), std::string::npos);
  EXPECT_NE(error_of("decimat: 2\n").find("unknown key"), std::string::npos);
  TagDetectorParams bad;
  bad.family = "nope";
  EXPECT_THROW(TagDetector{bad}, std::invalid_argument);
}

// The speed profile must parse and differ from the defaults only where it says it does.
TEST(TagDetectorParams, FastFileParses) {
  const auto root = io::YamlNode::load_file(std::filesystem::path(NETPEN_CONFIG_DIR) / "detectors" / "fast.yaml");
  const TagDetectorParams d = parse_tag_detector_params(root.at("detector"));
  root.expect_done();
  EXPECT_TRUE(d.roi.enabled);
  EXPECT_GT(d.quad.min_white_black_diff, TagDetectorParams{}.quad.min_white_black_diff);
  EXPECT_NO_THROW(TagDetector{d});
}

// The documented defaults file must parse and agree with the built-in defaults it documents.
TEST(TagDetectorParams, DefaultsFileMatchesBuiltInDefaults) {
  const auto root = io::YamlNode::load_file(std::filesystem::path(NETPEN_CONFIG_DIR) / "detectors" / "default.yaml");
  const TagDetectorParams d = parse_tag_detector_params(root.at("detector"));
  const TagPoseParams p = parse_tag_pose_params(root.at("tag_pose"));
  root.expect_done();
  const TagDetectorParams bd;
  EXPECT_EQ(d.family, bd.family);
  EXPECT_EQ(d.decimate, bd.decimate);
  EXPECT_EQ(d.sigma, bd.sigma);
  EXPECT_EQ(d.refine_edges, bd.refine_edges);
  EXPECT_EQ(d.sharpening, bd.sharpening);
  EXPECT_EQ(d.threads, bd.threads);
  EXPECT_EQ(d.min_area_px, bd.min_area_px);
  EXPECT_EQ(d.max_hamming, bd.max_hamming);
  EXPECT_EQ(d.min_margin, bd.min_margin);
  EXPECT_EQ(d.subpixel_refine, bd.subpixel_refine);
  EXPECT_EQ(d.subpixel_window_px, bd.subpixel_window_px);
  EXPECT_EQ(d.quad.min_cluster_pixels, bd.quad.min_cluster_pixels);
  EXPECT_EQ(d.quad.max_nmaxima, bd.quad.max_nmaxima);
  EXPECT_EQ(d.quad.critical_angle_deg, bd.quad.critical_angle_deg);
  EXPECT_EQ(d.quad.max_line_fit_mse, bd.quad.max_line_fit_mse);
  EXPECT_EQ(d.quad.min_white_black_diff, bd.quad.min_white_black_diff);
  EXPECT_EQ(d.quad.deglitch, bd.quad.deglitch);
  EXPECT_EQ(d.roi.enabled, bd.roi.enabled);
  EXPECT_EQ(d.roi.full_frame_every, bd.roi.full_frame_every);
  EXPECT_EQ(d.roi.margin_px, bd.roi.margin_px);
  EXPECT_EQ(d.roi.margin_tag_fraction, bd.roi.margin_tag_fraction);
  EXPECT_EQ(d.roi.max_motion_px, bd.roi.max_motion_px);
  const TagPoseParams bp;
  EXPECT_EQ(p.max_view_angle_deg, bp.max_view_angle_deg);
  EXPECT_EQ(p.min_side_px, bp.min_side_px);
  EXPECT_EQ(p.max_ambiguity_ratio, bp.max_ambiguity_ratio);
  EXPECT_EQ(p.max_flip_angle_deg, bp.max_flip_angle_deg);
  EXPECT_EQ(p.max_reprojection_rms_px, bp.max_reprojection_rms_px);
}

}  // namespace
}  // namespace netpen::vision
