#include "netpen/vision/tag_detector.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
#include <opencv2/imgproc.hpp>

#include "netpen/io/yaml_node.hpp"

namespace netpen::vision {

namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const std::vector<FamilyEntry>& family_table() {
  static const std::vector<FamilyEntry> table{
      {"tag36h11", tag36h11_create, tag36h11_destroy},
      {"tag36h10", tag36h10_create, tag36h10_destroy},
      {"tag25h9", tag25h9_create, tag25h9_destroy},
      {"tag16h5", tag16h5_create, tag16h5_destroy},
      {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
      {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
      {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
      {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
      {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
  };
  return table;
}

const FamilyEntry& find_family(const std::string& name) {
  for (const auto& f : family_table()) {
    if (name == f.name) return f;
  }
  std::string list;
  for (const auto& f : family_table()) list += (list.empty() ? "" : ", ") + std::string(f.name);
  throw std::invalid_argument("unknown tag family '" + name + "' (libapriltag 3.3 provides: " + list + ")");
}

}  // namespace

const std::vector<std::string>& supported_tag_families() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& f : family_table()) v.emplace_back(f.name);
    return v;
  }();
  return names;
}

void validate(const TagDetectorParams& p) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("detector: " + what); };
  find_family(p.family);
  if (!std::isfinite(p.decimate) || p.decimate < 1.0 || p.decimate > 8.0) bad("decimate must be in [1, 8]");
  if (!std::isfinite(p.sigma) || std::abs(p.sigma) > 10.0) bad("sigma must be in [-10, 10]");
  if (!std::isfinite(p.sharpening) || p.sharpening < 0.0 || p.sharpening > 10.0) bad("sharpening must be in [0, 10]");
  if (p.threads < 1 || p.threads > 64) bad("threads must be in [1, 64]");
  if (!std::isfinite(p.min_area_px) || p.min_area_px < 0.0) bad("min_area_px must be >= 0");
  if (p.max_hamming < 0 || p.max_hamming > 3) bad("max_hamming must be in [0, 3]");
  if (!std::isfinite(p.min_margin) || p.min_margin < 0.0) bad("min_margin must be >= 0");
}

TagDetectorParams parse_tag_detector_params(const io::YamlNode& node) {
  TagDetectorParams p;
  p.family = node.get_enum("family", supported_tag_families(), p.family);
  p.decimate = node.get_double("decimate", p.decimate, io::Range::closed(1.0, 8.0));
  p.sigma = node.get_double("sigma", p.sigma, io::Range::closed(-10.0, 10.0));
  p.refine_edges = node.get_bool("refine_edges", p.refine_edges);
  p.sharpening = node.get_double("sharpening", p.sharpening, io::Range::closed(0.0, 10.0));
  p.threads = node.get_int("threads", p.threads, io::Range::closed(1, 64));
  p.min_area_px = node.get_double("min_area_px", p.min_area_px, io::Range::non_negative());
  p.max_hamming = node.get_int("max_hamming", p.max_hamming, io::Range::closed(0, 3));
  p.min_margin = node.get_double("min_margin", p.min_margin, io::Range::non_negative());
  node.expect_done();
  return p;
}

double quad_area_px(const std::array<Eigen::Vector2d, 4>& c) {
  double twice = 0.0;
  for (int i = 0; i < 4; ++i) {
    const auto& a = c[i];
    const auto& b = c[(i + 1) % 4];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * std::abs(twice);
}

struct TagDetector::Impl {
  apriltag_detector_t* td = nullptr;
  apriltag_family_t* tf = nullptr;
  void (*destroy_family)(apriltag_family_t*) = nullptr;
  ~Impl() {
    // The detector references the family's quick-decode table; it goes first.
    if (td) apriltag_detector_destroy(td);
    if (tf) destroy_family(tf);
  }
};

TagDetector::TagDetector(const TagDetectorParams& params) : params_(params), impl_(std::make_unique<Impl>()) {
  validate(params_);
  const FamilyEntry& fam = find_family(params_.family);
  impl_->tf = fam.create();
  impl_->destroy_family = fam.destroy;
  impl_->td = apriltag_detector_create();
  if (!impl_->tf || !impl_->td) throw std::runtime_error("libapriltag: cannot create the detector");
  apriltag_detector_add_family_bits(impl_->td, impl_->tf, params_.max_hamming);
  impl_->td->quad_decimate = static_cast<float>(params_.decimate);
  impl_->td->quad_sigma = static_cast<float>(params_.sigma);
  impl_->td->refine_edges = params_.refine_edges;
  impl_->td->decode_sharpening = params_.sharpening;
  impl_->td->nthreads = params_.threads;
}

TagDetector::~TagDetector() = default;
TagDetector::TagDetector(TagDetector&&) noexcept = default;
TagDetector& TagDetector::operator=(TagDetector&&) noexcept = default;

std::vector<TagObservation> TagDetector::detect(const ImageU8& image, const CameraModel* camera,
                                                DetectionStats* stats) const {
  DetectionStats local;
  DetectionStats& st = stats ? *stats : local;
  st = DetectionStats{};
  if (image.width < 0 || image.height < 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    st.frame_rejected = true;
    return {};
  }
  return detect_gray(image.width, image.height, image.width, image.pixels.data(), camera, &st);
}

std::vector<TagObservation> TagDetector::detect(const cv::Mat& image, const CameraModel* camera,
                                                DetectionStats* stats) const {
  DetectionStats local;
  DetectionStats& st = stats ? *stats : local;
  st = DetectionStats{};
  if (image.empty()) return {};
  if (image.depth() != CV_8U || image.dims != 2) {
    throw std::invalid_argument("detect: expected an 8-bit grey, BGR or BGRA image");
  }
  cv::Mat gray;
  switch (image.channels()) {
    case 1:
      gray = image;
      break;
    case 3:
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw std::invalid_argument("detect: expected an 8-bit grey, BGR or BGRA image");
  }
  return detect_gray(gray.cols, gray.rows, static_cast<int>(gray.step[0]), gray.data, camera, &st);
}

std::vector<TagObservation> TagDetector::detect_gray(int width, int height, int stride, const std::uint8_t* data,
                                                     const CameraModel* camera, DetectionStats* stats) const {
  if (width == 0 || height == 0) return {};
  if (camera) camera->check_image_size(width, height);
  // libapriltag takes a non-const buffer but only reads the input image (it copies before blurring or
  // decimating), so wrapping the caller's pixels avoids a copy per frame.
  image_u8_t im{width, height, stride, const_cast<std::uint8_t*>(data)};
  zarray_t* dets = apriltag_detector_detect(impl_->td, &im);
  std::vector<TagObservation> out;
  const int n = zarray_size(dets);
  stats->decoded = n;
  out.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(dets, i, &det);
    TagObservation obs;
    obs.id = det->id;
    obs.hamming = det->hamming;
    obs.decision_margin = det->decision_margin;
    // libapriltag's p[] runs bottom-left, bottom-right, top-right, top-left of the upright tag
    // (counter-clockwise on screen); netpen's order is the reverse. libapriltag puts pixel corners at
    // integers (pixel centres at +0.5); netpen and OpenCV put centres at integers.
    for (int k = 0; k < 4; ++k) {
      obs.corners_px[k] = Eigen::Vector2d(det->p[3 - k][0], det->p[3 - k][1]) - Eigen::Vector2d::Constant(kApriltagToOpenCvPx);
    }
    obs.corners_undistorted_px = obs.corners_px;  // replaced below when a camera is given
    if (obs.hamming > params_.max_hamming) {
      ++stats->rejected_hamming;
    } else if (obs.decision_margin < params_.min_margin) {
      ++stats->rejected_margin;
    } else if (quad_area_px(obs.corners_px) < params_.min_area_px) {
      ++stats->rejected_area;
    } else {
      out.push_back(obs);
    }
  }
  apriltag_detections_destroy(dets);
  if (camera && !out.empty()) {
    std::vector<Eigen::Vector2d> all;
    all.reserve(out.size() * 4);
    for (const auto& o : out) all.insert(all.end(), o.corners_px.begin(), o.corners_px.end());
    const auto und = camera->undistort_px(all);
    for (std::size_t i = 0; i < out.size(); ++i) {
      for (int k = 0; k < 4; ++k) out[i].corners_undistorted_px[k] = und[i * 4 + static_cast<std::size_t>(k)];
    }
  }
  std::sort(out.begin(), out.end(), [](const TagObservation& a, const TagObservation& b) {
    if (a.id != b.id) return a.id < b.id;
    if (a.corners_px[0].x() != b.corners_px[0].x()) return a.corners_px[0].x() < b.corners_px[0].x();
    return a.corners_px[0].y() < b.corners_px[0].y();
  });
  stats->accepted = static_cast<int>(out.size());
  return out;
}

}  // namespace netpen::vision
