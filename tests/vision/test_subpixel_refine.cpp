// refine_tag_corners and TagDetectorParams::subpixel_refine against analytically known edges: a dark
// quadrilateral rendered by area coverage (64 x 64 sub-samples in boundary pixels, pixel centres at
// integers), and the reference tag renderer of synthetic_tag.hpp.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/tag_detector.hpp"
#include "synthetic_tag.hpp"

namespace netpen::vision {
namespace {

using Corners = std::array<Eigen::Vector2d, 4>;

// Inside test for a convex quad given clockwise on screen (y down): every edge has the point on its
// right-hand side (cross product >= 0).
bool inside(const Corners& q, double x, double y) {
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d a = q[i], b = q[(i + 1) % 4];
    if ((b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x()) < 0.0) return false;
  }
  return true;
}

double distance_to_boundary(const Corners& q, double x, double y) {
  double m = 1e9;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d a = q[i], b = q[(i + 1) % 4], p(x, y);
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    m = std::min(m, (a + t * (b - a) - p).norm());
  }
  return m;
}

// Grey 200 outside, 20 inside; pixel (i, j) covers [i - 0.5, i + 0.5] x [j - 0.5, j + 0.5]. Pixels the
// boundary passes through get 64 x 64 sub-samples, so an edge's position is resolved to 1/128 px.
cv::Mat render_quad(const Corners& q, int w = 200, int h = 160) {
  cv::Mat img(h, w, CV_8UC1);
  constexpr int ss = 64;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double frac = inside(q, x, y) ? 1.0 : 0.0;
      if (distance_to_boundary(q, x, y) < 0.75) {
        int in = 0;
        for (int sy = 0; sy < ss; ++sy) {
          for (int sx = 0; sx < ss; ++sx) {
            in += inside(q, x - 0.5 + (sx + 0.5) / ss, y - 0.5 + (sy + 0.5) / ss) ? 1 : 0;
          }
        }
        frac = static_cast<double>(in) / (ss * ss);
      }
      img.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(200.0 - 180.0 * frac);
    }
  }
  return img;
}

Corners square(const Eigen::Vector2d& centre, double side, double angle_deg) {
  const double a = angle_deg * std::numbers::pi / 180.0;
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(a).toRotationMatrix();
  Corners c;
  const double h = side / 2.0;
  c[0] = centre + R * Eigen::Vector2d(-h, -h);  // clockwise on screen: TL, TR, BR, BL
  c[1] = centre + R * Eigen::Vector2d(h, -h);
  c[2] = centre + R * Eigen::Vector2d(h, h);
  c[3] = centre + R * Eigen::Vector2d(-h, h);
  return c;
}

double max_err(const Corners& a, const Corners& b) {
  double m = 0.0;
  for (int k = 0; k < 4; ++k) m = std::max(m, (a[k] - b[k]).norm());
  return m;
}

TEST(SubpixelRefine, RecoversAnalyticEdgesFromOffsetStart) {
  for (double angle : {0.0, 17.0, 45.0, 71.0}) {
    for (double blur : {0.0, 0.8}) {
      SCOPED_TRACE(::testing::Message() << "angle " << angle << " blur " << blur);
      // A sub-pixel centre, so that edges fall at every phase of the pixel grid.
      const Corners truth = square({99.37, 80.21}, 60.0, angle);
      cv::Mat img = render_quad(truth);
      if (blur > 0.0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur);
      Corners c = truth;
      const Eigen::Vector2d offs[4] = {{0.4, -0.3}, {-0.35, 0.25}, {0.3, 0.4}, {-0.2, -0.45}};
      for (int k = 0; k < 4; ++k) c[k] += offs[k];
      ASSERT_TRUE(refine_tag_corners(img, &c));
      std::printf("angle %4.0f blur %.1f: max corner error %.4f px\n", angle, blur, max_err(c, truth));
      EXPECT_LT(max_err(c, truth), 0.025);  // measured <= 0.018 (8-bit rounding of the blur)
    }
  }
}

TEST(SubpixelRefine, ProjectiveQuadToo) {
  const Corners truth{Eigen::Vector2d(52.3, 41.7), Eigen::Vector2d(141.1, 50.2), Eigen::Vector2d(133.6, 118.9),
                      Eigen::Vector2d(60.4, 125.5)};
  const cv::Mat img = render_quad(truth);
  Corners c = truth;
  for (auto& p : c) p += Eigen::Vector2d(0.3, -0.3);
  ASSERT_TRUE(refine_tag_corners(img, &c));
  EXPECT_LT(max_err(c, truth), 0.02);
}

TEST(SubpixelRefine, RejectsWhatItCannotRefine) {
  const Corners truth = square({100.0, 80.0}, 60.0, 10.0);
  const cv::Mat img = render_quad(truth);
  Corners far = truth;
  for (auto& p : far) p += Eigen::Vector2d(6.0, 0.0);  // no edge within the window
  const Corners before = far;
  EXPECT_FALSE(refine_tag_corners(img, &far));
  EXPECT_EQ(max_err(far, before), 0.0);
  Corners tiny = square({100.0, 80.0}, 3.0, 0.0);
  EXPECT_FALSE(refine_tag_corners(img, &tiny));
  Corners nan = truth;
  nan[2].x() = std::nan("");
  EXPECT_FALSE(refine_tag_corners(img, &nan));
  Corners ok = truth;
  EXPECT_FALSE(refine_tag_corners(cv::Mat(), &ok));
  EXPECT_FALSE(refine_tag_corners(cv::Mat(10, 10, CV_32F), &ok));
}

// On real tags (reference renderer: the tag's own bit image, supersampled), libapriltag 3.3 with
// refine_edges has a mean corner error ~0.1 px (its -0.125 px edge bias); the refinement removes it.
TEST(SubpixelRefine, RemovesLibapriltagEdgeBiasOnRenderedTags) {
  const CameraModel cam = testing::pinhole_640x480();
  TagDetectorParams plain;  // decimate 2, refine_edges: the default
  TagDetectorParams refined = plain;
  refined.subpixel_refine = true;
  const TagDetector a(plain), b(refined);
  double sum_a = 0.0, sum_b = 0.0, max_b = 0.0;
  int n = 0;
  for (double roll : {0.0, 20.0, 95.0}) {
    for (double tilt : {0.0, 45.0}) {
      const testing::SceneTag tag{7, 0.16, testing::facing_pose(0.05, -0.03, 1.0, roll, tilt)};
      const cv::Mat img = testing::render_tags(cam, {tag}, "tag36h11", 6);
      const auto truth = testing::true_corners(cam, tag);
      DetectionStats st;
      const auto oa = a.detect(img, &cam), ob = b.detect(img, &cam, &st);
      ASSERT_EQ(oa.size(), 1u);
      ASSERT_EQ(ob.size(), 1u);
      EXPECT_EQ(st.refine_failed, 0);
      for (int k = 0; k < 4; ++k) {
        sum_a += (oa[0].corners_px[k] - truth[k]).norm();
        const double e = (ob[0].corners_px[k] - truth[k]).norm();
        sum_b += e;
        max_b = std::max(max_b, e);
        ++n;
      }
    }
  }
  std::printf("rendered tags, mean corner error: libapriltag %.3f px, refined %.3f px (max %.3f)\n", sum_a / n,
              sum_b / n, max_b);
  EXPECT_GT(sum_a / n, 0.08);  // the bias this exists for (fails if libapriltag changes)
  EXPECT_LT(sum_b / n, 0.05);
  EXPECT_LT(max_b, 0.15);
}

TEST(SubpixelRefine, ParsedAndValidated) {
  const auto p = parse_tag_detector_params(
      io::YamlNode::parse_string("subpixel_refine: true\nsubpixel_window_px: 3\n", "d.yaml"));
  EXPECT_TRUE(p.subpixel_refine);
  EXPECT_DOUBLE_EQ(p.subpixel_window_px, 3.0);
  EXPECT_THROW(parse_tag_detector_params(io::YamlNode::parse_string("subpixel_window_px: 0.1\n", "d.yaml")),
               io::ConfigError);
  TagDetectorParams bad;
  bad.subpixel_window_px = std::nan("");
  EXPECT_THROW(TagDetector{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace netpen::vision
