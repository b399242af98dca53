#pragma once
// AprilTag detection: a thin RAII wrapper around libapriltag 3.3 that returns core's TagObservation.
//
// Corners come out in netpen's order (core/tag_geometry.hpp: top-left, top-right, bottom-right,
// bottom-left of the upright tag), which is libapriltag's p[3], p[2], p[1], p[0]. Pixel coordinates
// follow OpenCV and CameraModel (pixel centres at integers). libapriltag instead puts the top-left
// corner of pixel (0, 0) at the origin, so its coordinates are shifted by kApriltagToOpenCvPx
// (established against exactly warped synthetic tags in tests/vision/test_tag_detector.cpp).
// Families: the ones libapriltag 3.3 ships (tag36h11, tag36h10, tag25h9, tag16h5, tagCircle21h7,
// tagCircle49h12, tagCustom48h12, tagStandard41h12, tagStandard52h13). libapriltag 3.3 has no ArUco
// families.
//
// detect() is const and reentrant only in the sense that it does not change the parameters; the
// underlying libapriltag detector keeps scratch state, so one TagDetector must not be used from two
// threads at once. threads > 1 makes libapriltag start its own worker pool; the onboard default is 1.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "netpen/core/msgs.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::vision {

// netpen/OpenCV pixel = libapriltag pixel - kApriltagToOpenCvPx, in x and y.
inline constexpr double kApriltagToOpenCvPx = 0.5;

// Every key is optional in YAML (`detector:` section); the defaults are the values below.
struct TagDetectorParams {
  std::string family = "tag36h11";
  double decimate = 2.0;      // libapriltag quad_decimate (>= 1): quad search on a subsampled image
  double sigma = 0.0;         // quad_sigma: Gaussian blur (> 0) or sharpening (< 0) before the quad search
  bool refine_edges = true;   // snap quad edges to image gradients at full resolution
  double sharpening = 0.25;   // decode_sharpening
  int threads = 1;            // libapriltag worker threads
  double min_area_px = 100.0; // reject quads smaller than this (distorted px^2; 10x10 px)
  int max_hamming = 1;        // bit errors corrected and accepted, in [0, 3]
  double min_margin = 10.0;   // reject decisions with a smaller decision margin
};

// Parses a `detector:` map; every key optional, unknown keys rejected (io::ConfigError).
TagDetectorParams parse_tag_detector_params(const io::YamlNode& node);
// Throws std::invalid_argument for out-of-range values (same rules as the parser).
void validate(const TagDetectorParams& params);
// The families this build of libapriltag provides.
const std::vector<std::string>& supported_tag_families();

// What happened to the candidates of one detect() call.
struct DetectionStats {
  bool frame_rejected = false;  // malformed image (pixel buffer does not match width x height)
  int decoded = 0;              // what libapriltag returned
  int rejected_area = 0;
  int rejected_hamming = 0;
  int rejected_margin = 0;
  int accepted = 0;
};

class TagDetector {
 public:
  explicit TagDetector(const TagDetectorParams& params = {});
  ~TagDetector();
  TagDetector(TagDetector&&) noexcept;
  TagDetector& operator=(TagDetector&&) noexcept;
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  // Detects tags in a grey image. `camera` (optional) fills corners_undistorted_px; without it they
  // repeat corners_px. An empty image gives no detections; a malformed one (pixels.size() !=
  // width * height) gives none and sets stats->frame_rejected. A camera of another resolution is a
  // configuration error: std::invalid_argument. Results are sorted by id, then by first corner.
  std::vector<TagObservation> detect(const ImageU8& image, const CameraModel* camera = nullptr,
                                     DetectionStats* stats = nullptr) const;
  // The same for an OpenCV image: 8-bit grey, BGR or BGRA (converted to grey); other types throw
  // std::invalid_argument.
  std::vector<TagObservation> detect(const cv::Mat& image, const CameraModel* camera = nullptr,
                                     DetectionStats* stats = nullptr) const;

  const TagDetectorParams& params() const { return params_; }

 private:
  struct Impl;
  std::vector<TagObservation> detect_gray(int width, int height, int stride, const std::uint8_t* data,
                                          const CameraModel* camera, DetectionStats* stats) const;
  TagDetectorParams params_;
  std::unique_ptr<Impl> impl_;
};

// Area of the quad spanned by four corners (shoelace), in px^2.
double quad_area_px(const std::array<Eigen::Vector2d, 4>& corners);

}  // namespace netpen::vision
