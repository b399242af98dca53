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
//
// track() is the stateful variant for an image stream (RoiTrackingParams): with roi_tracking enabled
// it searches only crops around the tags of the previous frame, and the whole frame every
// full_frame_every frames or as soon as a crop loses a tag. Its only state is the previous frame's
// tags and a frame counter; there is no clock. With roi_tracking disabled track() == detect().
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

// libapriltag's quad-threshold stage (apriltag_quad_thresh_params). The defaults are libapriltag
// 3.3's own. On cluttered frames (a net filling the view) the time goes into segmentation and
// fitting a quad to every blob (docs/vision-frontend.md); these reject blobs before the fit.
struct QuadThresholdParams {
  int min_cluster_pixels = 5;       // drop boundary clusters with fewer points (decimated image)
  int max_nmaxima = 10;             // corner candidates tried per cluster (combinatorial: C(n, 4))
  double critical_angle_deg = 10.0; // reject quads with a corner angle closer than this to 0 / 180
  double max_line_fit_mse = 10.0;   // reject quads whose edges fit their points worse (px^2)
  int min_white_black_diff = 5;     // reject regions whose local max - min intensity is below this
  bool deglitch = false;            // morphological open/close on the threshold image
};

// Region-of-interest tracking for track(). A crop is the bounding box of a tag of the previous frame
// grown on every side by libapriltag's own context (two threshold tiles: 8 * decimate px, fixed) plus
// margin_px + margin_tag_fraction * (box size) + max_motion_px, aligned outward to libapriltag's
// decimation and threshold-tile grid and clipped to the image; overlapping crops are merged. With an
// integer decimate (or 1.5) a crop then gives the same corners as the full frame (test: 1e-6 px).
struct RoiTrackingParams {
  bool enabled = false;
  int full_frame_every = 10;          // full-frame search at least every N frames: new tags within N
  double margin_px = 4.0;             // extra context around the tag (blur, safety)
  double margin_tag_fraction = 0.05;  // context proportional to the tag's size (scale change)
  double max_motion_px = 8.0;         // image motion of a tag allowed between two frames
};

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
  // Optional sub-pixel corner refinement after libapriltag (see refine_tag_corners below). Off by
  // default: libapriltag 3.3's refine_edges is biased by -0.125 px on sharp edges (its gradient
  // search steps 0.25 px through truncated pixel indices; AprilRobotics/apriltag#334, fixed after
  // 3.3 by #346); this removes that bias.
  bool subpixel_refine = false;
  double subpixel_window_px = 2.5;  // half-width of the intensity profile sampled across each edge
  QuadThresholdParams quad;   // `quad:` subsection
  RoiTrackingParams roi;      // `roi_tracking:` subsection (track() only)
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
  int refine_failed = 0;        // subpixel_refine could not refine (libapriltag's corners kept)
  // track() only: how the frame was searched.
  bool full_frame = true;       // the whole image was searched (scheduled, first frame, or a lost tag)
  bool lost_tag_fallback = false;  // crops missed a tracked tag, so the full frame was searched too
  int crops = 0;                // crops searched before any full-frame search
  long searched_pixels = 0;     // pixels handed to libapriltag (crops + full frame)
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
  // width * height) or one smaller than min_image_side_px() gives none and sets
  // stats->frame_rejected. A camera of another resolution is a
  // configuration error: std::invalid_argument. Results are sorted by id, then by first corner.
  std::vector<TagObservation> detect(const ImageU8& image, const CameraModel* camera = nullptr,
                                     DetectionStats* stats = nullptr) const;
  // The same for an OpenCV image: 8-bit grey, BGR or BGRA (converted to grey); other types throw
  // std::invalid_argument.
  std::vector<TagObservation> detect(const cv::Mat& image, const CameraModel* camera = nullptr,
                                     DetectionStats* stats = nullptr) const;

  // Stateful detection over an image stream (see RoiTrackingParams). Same results, filters and
  // errors as detect(); stats additionally say whether the full frame was searched.
  std::vector<TagObservation> track(const ImageU8& image, const CameraModel* camera = nullptr,
                                    DetectionStats* stats = nullptr);
  std::vector<TagObservation> track(const cv::Mat& image, const CameraModel* camera = nullptr,
                                    DetectionStats* stats = nullptr);
  // Forgets the tracked tags: the next track() searches the full frame.
  void reset_tracking();

  const TagDetectorParams& params() const { return params_; }

  // The smallest image width and height this detector searches: four pixels of the decimated
  // image (libapriltag's threshold reads past the end of images under three decimated rows or
  // columns). A smaller non-empty image, or crop, is never handed to libapriltag: detect() and
  // track() return no tags and set stats->frame_rejected (a crop is skipped).
  int min_image_side_px() const;

 private:
  struct Impl;
  struct Track {
    int id;
    std::array<Eigen::Vector2d, 4> corners_px;
  };
  std::vector<TagObservation> detect_gray(int width, int height, int stride, const std::uint8_t* data,
                                          const CameraModel* camera, DetectionStats* stats) const;
  // libapriltag on one (sub-)image; corners shifted by (x0, y0) into the full image; no filtering.
  std::vector<TagObservation> run_apriltag(int width, int height, int stride, const std::uint8_t* data, int x0,
                                           int y0) const;
  // Filters, undistorts and sorts raw detections (the common tail of detect() and track()).
  std::vector<TagObservation> finish(std::vector<TagObservation> raw, const CameraModel* camera,
                                     DetectionStats* stats) const;
  std::vector<TagObservation> track_gray(int width, int height, int stride, const std::uint8_t* data,
                                         const CameraModel* camera, DetectionStats* stats);
  TagDetectorParams params_;
  std::unique_ptr<Impl> impl_;
  std::vector<Track> tracks_;      // accepted tags of the previous track() frame
  int frames_since_full_ = 0;      // track() frames since the last full-frame search
};

// Sub-pixel corner refinement: for each edge of the quad, intensity profiles across the edge are
// sampled with bilinear interpolation (pixel centres at integers) every ~1 px along its
// middle 70 %, at 1/4 px steps over +-window_px; the edge point of each profile is the centroid of
// its intensity differences of the edge's polarity (for a symmetric edge profile, the edge itself);
// cv::fitLine fits the edge line; the corners are the intersections of adjacent lines. Done twice,
// the second time with profiles centred on the first lines. Corner-based methods such as
// cv::cornerSubPix need an X-shaped saddle, which a tag's outer corner (an L, dark square on bright
// ground) is not. Returns false (corners unchanged) when an edge has too few usable profiles or the
// result moves a corner by more than window_px.
bool refine_tag_corners(const cv::Mat& gray, std::array<Eigen::Vector2d, 4>* corners, double window_px = 2.5);

// Area of the quad spanned by four corners (shoelace), in px^2.
double quad_area_px(const std::array<Eigen::Vector2d, 4>& corners);

}  // namespace netpen::vision
