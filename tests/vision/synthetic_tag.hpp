#pragma once
// Test-only reference renderer: draws AprilTags (libapriltag's own bit images) seen through a
// CameraModel, by brute-force supersampling. Slow and simple on purpose, so that it can serve as
// the independent ground truth for the detector: every sub-sample is mapped back through the lens
// model (undistort) and the plane's homography to the tag's cell grid, whose cell edges are exact.
#include <memory>
#include <string>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
#include <opencv2/core.hpp>

#include "netpen/core/pose.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::vision::testing {

struct SceneTag {
  int id = 0;
  double size_m = 0.16;
  Pose3 X_CT = Pose3::Identity();
};

// A tag facing the camera at distance `z_m`, offset (x, y) in the camera frame, rolled about its own
// normal and tilted about its own y axis (degrees).
inline Pose3 facing_pose(double x_m, double y_m, double z_m, double roll_deg, double tilt_deg) {
  Eigen::Matrix3d R0;
  R0 << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // tag x = camera x, tag y = camera up, tag z toward the camera
  const double d2r = 3.14159265358979323846 / 180.0;
  return make_pose(Eigen::Matrix3d(R0 * Eigen::AngleAxisd(roll_deg * d2r, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(tilt_deg * d2r, Eigen::Vector3d::UnitY())),
                   Eigen::Vector3d(x_m, y_m, z_m));
}

class FamilyImages {
 public:
  explicit FamilyImages(const std::string& family) {
    if (family == "tagStandard41h12") {
      tf_ = tagStandard41h12_create();
      destroy_ = tagStandard41h12_destroy;
    } else {
      tf_ = tag36h11_create();
      destroy_ = tag36h11_destroy;
    }
  }
  ~FamilyImages() { destroy_(tf_); }
  FamilyImages(const FamilyImages&) = delete;
  FamilyImages& operator=(const FamilyImages&) = delete;
  // The tag's full image (white margin included), one byte per cell, row 0 at the top.
  cv::Mat image(int id) const {
    image_u8_t* im = apriltag_to_image(tf_, id);
    cv::Mat m = cv::Mat(im->height, im->width, CV_8UC1, im->buf, im->stride).clone();
    image_u8_destroy(im);
    return m;
  }
  int total_width() const { return tf_->total_width; }
  int width_at_border() const { return tf_->width_at_border; }

 private:
  apriltag_family_t* tf_;
  void (*destroy_)(apriltag_family_t*);
};

// Renders `tags` over a uniform background. Pixel centres at integers (OpenCV). `ss` x `ss`
// sub-samples per pixel; only pixels near each tag are supersampled.
// `base`, when given, is the background (CV_8UC1 at the camera's size) instead of a uniform grey.
inline cv::Mat render_tags(const CameraModel& cam, const std::vector<SceneTag>& tags, const std::string& family = "tag36h11",
                           int ss = 6, std::uint8_t background = 200, const cv::Mat& base = cv::Mat()) {
  const FamilyImages fam(family);
  cv::Mat img = base.empty() ? cv::Mat(cam.height_px(), cam.width_px(), CV_8UC1, cv::Scalar(background)) : base.clone();
  const int tw = fam.total_width();
  const double cells = fam.width_at_border();
  const double c0 = 0.5 * (tw - 1);  // tag-image coordinate of the tag centre (cell centres at integers)
  const auto& in = cam.intrinsics();
  for (const auto& tag : tags) {
    const cv::Mat bits = fam.image(tag.id);
    // Bounding box of the tag's white margin in the image.
    const double half_total = 0.5 * tag.size_m * tw / cells;
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        Eigen::Vector2d px;
        if (!cam.project(tag.X_CT * Eigen::Vector3d(sx * half_total, sy * half_total, 0.0), &px)) continue;
        x0 = std::min(x0, px.x()), y0 = std::min(y0, px.y()), x1 = std::max(x1, px.x()), y1 = std::max(y1, px.y());
      }
    }
    const int u0 = std::max(0, static_cast<int>(std::floor(x0)) - 3), v0 = std::max(0, static_cast<int>(std::floor(y0)) - 3);
    const int u1 = std::min(cam.width_px() - 1, static_cast<int>(std::ceil(x1)) + 3);
    const int v1 = std::min(cam.height_px() - 1, static_cast<int>(std::ceil(y1)) + 3);
    if (u1 < u0 || v1 < v0) continue;
    std::vector<Eigen::Vector2d> samples;
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        for (int j = 0; j < ss; ++j) {
          for (int i = 0; i < ss; ++i) samples.emplace_back(u - 0.5 + (i + 0.5) / ss, v - 0.5 + (j + 0.5) / ss);
        }
      }
    }
    const std::vector<Eigen::Vector2d> ideal = cam.undistort_px(samples);
    // Ray through each ideal pixel, intersected with the tag plane z_tag = 0.
    const Eigen::Matrix3d R = tag.X_CT.linear();
    const Eigen::Vector3d t = tag.X_CT.translation();
    const Eigen::Vector3d n = R.col(2);
    std::size_t k = 0;
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        int sum = 0, count = 0;
        bool touched = false;
        for (int s = 0; s < ss * ss; ++s, ++k) {
          const Eigen::Vector3d ray((ideal[k].x() - in.cx) / in.fx, (ideal[k].y() - in.cy) / in.fy, 1.0);
          const double denom = n.dot(ray);
          int value = img.at<std::uint8_t>(v, u);
          if (std::abs(denom) > 1e-12) {
            const double lambda = n.dot(t) / denom;
            if (lambda > 0) {
              const Eigen::Vector3d p_tag = R.transpose() * (lambda * ray - t);
              // Tag frame: x right, y up; tag image: column right, row down. One cell = size / cells.
              const double cu = c0 + p_tag.x() * cells / tag.size_m;
              const double cv = c0 - p_tag.y() * cells / tag.size_m;
              const int ci = static_cast<int>(std::floor(cu + 0.5)), cj = static_cast<int>(std::floor(cv + 0.5));
              if (ci >= 0 && cj >= 0 && ci < tw && cj < tw) {
                value = bits.at<std::uint8_t>(cj, ci);
                touched = true;
              }
            }
          }
          sum += value;
          ++count;
        }
        if (touched) img.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>((sum + count / 2) / count);
      }
    }
  }
  return img;
}

// The true corners (distorted px, netpen order) of a scene tag.
inline std::array<Eigen::Vector2d, 4> true_corners(const CameraModel& cam, const SceneTag& tag) {
  std::array<Eigen::Vector2d, 4> c{};
  for (int i = 0; i < 4; ++i) cam.project(tag.X_CT * tag_corner_in_tag(i, tag.size_m), &c[i]);
  return c;
}

inline CameraModel pinhole_640x480(double f = 500.0) {
  CameraIntrinsics in;
  in.width_px = 640;
  in.height_px = 480;
  in.fx = in.fy = f;
  in.cx = 319.5;
  in.cy = 239.5;
  return CameraModel(in);
}

}  // namespace netpen::vision::testing
