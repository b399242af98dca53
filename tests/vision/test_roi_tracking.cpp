// TagDetector::track() (region-of-interest tracking) and the libapriltag quad-threshold parameters.
// The reference for every crop result is detect() on the same full frame: tracking is only allowed
// to save time, never to move a corner.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <apriltag/apriltag.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/tag_detector.hpp"
#include "synthetic_tag.hpp"

namespace netpen::vision {
namespace {

using testing::facing_pose;
using testing::SceneTag;

// Four tags over a net-like mesh with sensor noise, so that libapriltag's segmentation near the crop
// edges sees clutter (a crop that changed the threshold or the clusters would move corners).
cv::Mat cluttered(const std::vector<SceneTag>& tags, unsigned seed = 3) {
  const CameraModel cam = testing::pinhole_640x480(381.36);
  cv::Mat base(480, 640, CV_8UC1, cv::Scalar(90));
  for (int x = 0; x < 640; x += 11) cv::line(base, {x, 0}, {x + 40, 479}, cv::Scalar(150), 1, cv::LINE_AA);
  for (int y = 0; y < 480; y += 11) cv::line(base, {0, y}, {639, y + 30}, cv::Scalar(150), 1, cv::LINE_AA);
  cv::Mat img = testing::render_tags(cam, tags, "tag36h11", 3, 200, base);
  cv::Mat noise(img.size(), CV_16SC1), out;
  cv::theRNG().state = seed;
  cv::randn(noise, 0, 3);
  img.convertTo(out, CV_16SC1);
  out += noise;
  out.convertTo(out, CV_8UC1);
  return out;
}

std::vector<SceneTag> four_tags(double dx = 0.0) {
  return {{1, 0.12, facing_pose(-0.35 + dx, -0.2, 1.2, 5, 20)},
          {2, 0.12, facing_pose(0.35 + dx, -0.2, 1.3, -10, -25)},
          {3, 0.12, facing_pose(-0.3 + dx, 0.25, 1.1, 30, 10)},
          {4, 0.12, facing_pose(0.3 + dx, 0.25, 1.4, 0, 35)}};
}

double max_corner_diff(const std::vector<TagObservation>& a, const std::vector<TagObservation>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].hamming, b[i].hamming);
    EXPECT_NEAR(a[i].decision_margin, b[i].decision_margin, 1e-3);
    for (int k = 0; k < 4; ++k) m = std::max(m, (a[i].corners_px[k] - b[i].corners_px[k]).norm());
  }
  return m;
}

bool has_id(const std::vector<TagObservation>& v, int id) {
  return std::any_of(v.begin(), v.end(), [id](const TagObservation& o) { return o.id == id; });
}

TagDetectorParams tracking(double decimate, bool refine, int every = 10) {
  TagDetectorParams p;
  p.decimate = decimate;
  p.refine_edges = refine;
  p.roi.enabled = true;
  p.roi.full_frame_every = every;
  return p;
}

TEST(RoiTracking, CropCornersEqualFullFrameCorners) {
  const cv::Mat img = cluttered(four_tags());
  for (const auto& [decimate, refine] : {std::pair{2.0, true}, std::pair{2.0, false}, std::pair{1.0, false}, std::pair{1.0, true}, std::pair{3.0, true}}) {
    SCOPED_TRACE(::testing::Message() << "decimate " << decimate << " refine_edges " << refine);
    TagDetector tracker(tracking(decimate, refine));
    const TagDetector full(tracker.params());
    const auto want = full.detect(img);
    ASSERT_EQ(want.size(), 4u);
    DetectionStats st;
    const auto first = tracker.track(img, nullptr, &st);
    EXPECT_TRUE(st.full_frame);  // nothing tracked yet
    EXPECT_EQ(max_corner_diff(first, want), 0.0);
    for (int frame = 0; frame < 3; ++frame) {
      const auto got = tracker.track(img, nullptr, &st);
      EXPECT_FALSE(st.full_frame);
      EXPECT_GE(st.crops, 1);
      EXPECT_LT(st.searched_pixels, 640L * 480L / 2);  // the point of tracking
      EXPECT_LE(max_corner_diff(got, want), 1e-6);
    }
  }
}

TEST(RoiTracking, NewTagIsFoundWithinFullFrameEveryFrames) {
  const int every = 4;
  auto two = four_tags();
  two.resize(2);
  const cv::Mat before = cluttered(two), after = cluttered(four_tags());
  for (int appear = 1; appear <= every + 1; ++appear) {
    SCOPED_TRACE(::testing::Message() << "new tags appear at frame " << appear);
    TagDetector tracker(tracking(2.0, true, every));
    int found_at = -1;
    for (int frame = 0; frame < appear + every && found_at < 0; ++frame) {
      const auto obs = tracker.track(frame < appear ? before : after);
      ASSERT_TRUE(has_id(obs, 1) && has_id(obs, 2)) << "frame " << frame;
      if (has_id(obs, 3) && has_id(obs, 4)) found_at = frame;
    }
    ASSERT_GE(found_at, appear);
    EXPECT_LT(found_at - appear, every);
  }
}

TEST(RoiTracking, MotionWithinTheAllowanceStaysInCropsWithFullFrameCorners) {
  const cv::Mat a = cluttered(four_tags()), b = cluttered(four_tags(0.015), 4);  // ~5 px, new noise
  TagDetector tracker(tracking(2.0, true));
  tracker.track(a);
  DetectionStats st;
  const auto got = tracker.track(b, nullptr, &st);
  EXPECT_FALSE(st.full_frame);
  EXPECT_LE(max_corner_diff(got, TagDetector(tracker.params()).detect(b)), 1e-6);
}

TEST(RoiTracking, LostTagTriggersFullFrameOnTheSameFrame) {
  const cv::Mat a = cluttered(four_tags()), b = cluttered(four_tags(0.3));  // ~90 px jump > the crops' reach
  TagDetector tracker(tracking(2.0, true));
  tracker.track(a);
  DetectionStats st;
  const auto got = tracker.track(b, nullptr, &st);
  EXPECT_TRUE(st.lost_tag_fallback);
  EXPECT_TRUE(st.full_frame);
  EXPECT_EQ(max_corner_diff(got, TagDetector(tracker.params()).detect(b)), 0.0);
  // The tags are tracked again from their new places.
  tracker.track(b, nullptr, &st);
  EXPECT_FALSE(st.full_frame);
  EXPECT_EQ(st.accepted, 4);
}

TEST(RoiTracking, DisabledTrackIsDetectAndResetForgets) {
  const cv::Mat img = cluttered(four_tags());
  TagDetectorParams p;
  TagDetector det(p);
  DetectionStats st;
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(max_corner_diff(det.track(img, nullptr, &st), det.detect(img)), 0.0);
    EXPECT_TRUE(st.full_frame);
  }
  TagDetector tracker(tracking(2.0, true));
  tracker.track(img);
  tracker.reset_tracking();
  tracker.track(img, nullptr, &st);
  EXPECT_TRUE(st.full_frame);
  // Bad input keeps detect()'s behaviour.
  ImageU8 bad{10, 10, std::vector<std::uint8_t>(5)};
  EXPECT_TRUE(tracker.track(bad, nullptr, &st).empty());
  EXPECT_TRUE(st.frame_rejected);
  EXPECT_TRUE(tracker.track(cv::Mat()).empty());
  const CameraModel other = testing::pinhole_640x480();
  EXPECT_THROW(tracker.track(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), &other), std::invalid_argument);
}

// netpen's QuadThresholdParams defaults must be libapriltag's own, so that leaving `quad:` out changes
// nothing.
TEST(QuadThreshold, DefaultsAreLibapriltags) {
  apriltag_detector_t* td = apriltag_detector_create();
  const QuadThresholdParams q;
  EXPECT_EQ(q.min_cluster_pixels, td->qtp.min_cluster_pixels);
  EXPECT_EQ(q.max_nmaxima, td->qtp.max_nmaxima);
  // libapriltag 3.3's create() sets only the cosine (critical_rad stays 0); the fit reads the cosine.
  EXPECT_NEAR(std::cos(q.critical_angle_deg * std::numbers::pi / 180.0), td->qtp.cos_critical_rad, 1e-6);
  EXPECT_NEAR(q.max_line_fit_mse, td->qtp.max_line_fit_mse, 1e-6);
  EXPECT_EQ(q.min_white_black_diff, td->qtp.min_white_black_diff);
  EXPECT_EQ(q.deglitch, td->qtp.deglitch != 0);
  apriltag_detector_destroy(td);
}

TEST(QuadThreshold, ParametersReachLibapriltag) {
  cv::Mat img;
  cluttered(four_tags()).convertTo(img, -1, 0.25, 100.0);  // murky: tag contrast <= 64 grey levels
  TagDetectorParams p;
  p.quad.min_white_black_diff = 30;
  EXPECT_EQ(TagDetector(p).detect(img).size(), 4u);
  p.quad.min_white_black_diff = 70;  // more than any contrast in this image
  EXPECT_TRUE(TagDetector(p).detect(img).empty());
  p = {};
  p.quad.min_cluster_pixels = 100000;  // larger than any boundary in a 640x480 image
  EXPECT_TRUE(TagDetector(p).detect(img).empty());
}

TEST(TagDetectorParams, ParsesQuadAndRoiTrackingSections) {
  const auto node = io::YamlNode::parse_string(
      "quad: {min_cluster_pixels: 40, max_nmaxima: 6, critical_angle_deg: 20, max_line_fit_mse: 4,\n"
      "       min_white_black_diff: 30, deglitch: true}\n"
      "roi_tracking: {enabled: true, full_frame_every: 7, margin_px: 5, margin_tag_fraction: 0.3, max_motion_px: 12}\n",
      "detector.yaml");
  const TagDetectorParams p = parse_tag_detector_params(node);
  EXPECT_EQ(p.quad.min_cluster_pixels, 40);
  EXPECT_EQ(p.quad.max_nmaxima, 6);
  EXPECT_DOUBLE_EQ(p.quad.critical_angle_deg, 20.0);
  EXPECT_DOUBLE_EQ(p.quad.max_line_fit_mse, 4.0);
  EXPECT_EQ(p.quad.min_white_black_diff, 30);
  EXPECT_TRUE(p.quad.deglitch);
  EXPECT_TRUE(p.roi.enabled);
  EXPECT_EQ(p.roi.full_frame_every, 7);
  EXPECT_DOUBLE_EQ(p.roi.margin_px, 5.0);
  EXPECT_DOUBLE_EQ(p.roi.margin_tag_fraction, 0.3);
  EXPECT_DOUBLE_EQ(p.roi.max_motion_px, 12.0);
  auto error_of = [](const std::string& text) {
    try {
      parse_tag_detector_params(io::YamlNode::parse_string(text, "d.yaml"));
    } catch (const io::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of("quad: {}\nroi_tracking: {}\n"), "");
  EXPECT_NE(error_of("quad: {max_nmaxima: 3}\n").find("max_nmaxima"), std::string::npos);
  EXPECT_NE(error_of("quad: {critical_angle_deg: 90}\n").find("critical_angle_deg"), std::string::npos);
  EXPECT_NE(error_of("quad: {max_line_fit_mse: .inf}\n").find("max_line_fit_mse"), std::string::npos);
  EXPECT_NE(error_of("quad: {min_white_black_diff: 256}\n").find("min_white_black_diff"), std::string::npos);
  EXPECT_NE(error_of("quad: {min_cluster: 3}\n").find("unknown key"), std::string::npos);
  EXPECT_NE(error_of("roi_tracking: {full_frame_every: 0}\n").find("full_frame_every"), std::string::npos);
  EXPECT_NE(error_of("roi_tracking: {max_motion_px: -1}\n").find("max_motion_px"), std::string::npos);
  EXPECT_NE(error_of("roi_tracking: {margin_px: .nan}\n").find("margin_px"), std::string::npos);
  EXPECT_NE(error_of("roi_tracking: {enable: true}\n").find("unknown key"), std::string::npos);
  TagDetectorParams bad;
  bad.roi.full_frame_every = 0;
  EXPECT_THROW(TagDetector{bad}, std::invalid_argument);
  bad = {};
  bad.quad.max_nmaxima = 2;
  EXPECT_THROW(TagDetector{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace netpen::vision
