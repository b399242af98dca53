#include "netpen/vision/tag_detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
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
  if (!std::isfinite(p.subpixel_window_px) || p.subpixel_window_px < 0.5 || p.subpixel_window_px > 10.0)
    bad("subpixel_window_px must be in [0.5, 10]");
  const auto& q = p.quad;
  if (q.min_cluster_pixels < 0) bad("quad.min_cluster_pixels must be >= 0");
  if (q.max_nmaxima < 4 || q.max_nmaxima > 100) bad("quad.max_nmaxima must be in [4, 100]");
  if (!std::isfinite(q.critical_angle_deg) || q.critical_angle_deg < 0.0 || q.critical_angle_deg >= 90.0)
    bad("quad.critical_angle_deg must be in [0, 90)");
  if (!std::isfinite(q.max_line_fit_mse) || q.max_line_fit_mse <= 0.0) bad("quad.max_line_fit_mse must be > 0");
  if (q.min_white_black_diff < 0 || q.min_white_black_diff > 255) bad("quad.min_white_black_diff must be in [0, 255]");
  const auto& r = p.roi;
  if (r.full_frame_every < 1) bad("roi_tracking.full_frame_every must be >= 1");
  if (!std::isfinite(r.margin_px) || r.margin_px < 0.0) bad("roi_tracking.margin_px must be >= 0");
  if (!std::isfinite(r.margin_tag_fraction) || r.margin_tag_fraction < 0.0 || r.margin_tag_fraction > 10.0)
    bad("roi_tracking.margin_tag_fraction must be in [0, 10]");
  if (!std::isfinite(r.max_motion_px) || r.max_motion_px < 0.0) bad("roi_tracking.max_motion_px must be >= 0");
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
  p.subpixel_refine = node.get_bool("subpixel_refine", p.subpixel_refine);
  p.subpixel_window_px = node.get_double("subpixel_window_px", p.subpixel_window_px, io::Range::closed(0.5, 10.0));
  if (const auto q = node.find("quad")) {
    auto& d = p.quad;
    d.min_cluster_pixels = q->get_int("min_cluster_pixels", d.min_cluster_pixels, io::Range::closed(0, 1 << 20));
    d.max_nmaxima = q->get_int("max_nmaxima", d.max_nmaxima, io::Range::closed(4, 100));
    d.critical_angle_deg = q->get_double("critical_angle_deg", d.critical_angle_deg, {0.0, 90.0, false, true});
    d.max_line_fit_mse = q->get_double("max_line_fit_mse", d.max_line_fit_mse, io::Range::positive());
    d.min_white_black_diff = q->get_int("min_white_black_diff", d.min_white_black_diff, io::Range::closed(0, 255));
    d.deglitch = q->get_bool("deglitch", d.deglitch);
    q->expect_done();
  }
  if (const auto r = node.find("roi_tracking")) {
    auto& d = p.roi;
    d.enabled = r->get_bool("enabled", d.enabled);
    d.full_frame_every = r->get_int("full_frame_every", d.full_frame_every, io::Range::closed(1, 1 << 20));
    d.margin_px = r->get_double("margin_px", d.margin_px, io::Range::non_negative());
    d.margin_tag_fraction = r->get_double("margin_tag_fraction", d.margin_tag_fraction, io::Range::closed(0.0, 10.0));
    d.max_motion_px = r->get_double("max_motion_px", d.max_motion_px, io::Range::non_negative());
    r->expect_done();
  }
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

namespace {

// Edge points of one edge (a -> b), sampled across lines through the current estimate.
bool edge_line(const cv::Mat& roi_f, const Eigen::Vector2d& origin, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
               double window_px, double polarity_hint, cv::Vec4f* line, double* polarity) {
  const Eigen::Vector2d d = b - a;
  const double len = d.norm();
  if (!(len > 4.0)) return false;
  const Eigen::Vector2d u = d / len, n(-u.y(), u.x());
  const int rows = std::max(6, static_cast<int>(0.7 * len));
  const int cols = static_cast<int>(std::round(2.0 * window_px / 0.25)) + 1;
  // Bilinear samples in double precision. cv::remap would do this but rounds sample positions to
  // 1/32 px (its fixed-point interpolation tables): on an axis-aligned edge every profile has the same
  // phase, so that rounding does not average out and leaves ~0.02 px. Out-of-image samples are -1.
  // The hot loop of the refinement (~8,000 samples per tag): plain doubles, the per-column offsets
  // hoisted, and the bounds test done once per profile when both of its ends lie inside (a straight
  // profile between two inside points stays inside). Same arithmetic, so the same samples.
  cv::Mat prof(rows, cols, CV_32F);
  std::vector<double> off_x(static_cast<std::size_t>(cols)), off_y(static_cast<std::size_t>(cols));
  for (int c = 0; c < cols; ++c) {
    const double t = -window_px + 0.25 * c;
    off_x[static_cast<std::size_t>(c)] = t * n.x();
    off_y[static_cast<std::size_t>(c)] = t * n.y();
  }
  const auto inside = [&](double x, double y) {
    return x >= 0.0 && y >= 0.0 && x < roi_f.cols - 1 && y < roi_f.rows - 1;
  };
  for (int r = 0; r < rows; ++r) {
    const double alpha = 0.15 + 0.7 * (r + 0.5) / rows;
    const Eigen::Vector2d p0 = a + alpha * d - origin;
    float* out = prof.ptr<float>(r);
    const bool all_inside = inside(p0.x() + off_x.front(), p0.y() + off_y.front()) &&
                            inside(p0.x() + off_x.back(), p0.y() + off_y.back());
    for (int c = 0; c < cols; ++c) {
      const double px = p0.x() + off_x[static_cast<std::size_t>(c)];
      const double py = p0.y() + off_y[static_cast<std::size_t>(c)];
      const int ix = static_cast<int>(std::floor(px)), iy = static_cast<int>(std::floor(py));
      float v = -1.0f;
      if (all_inside || (ix >= 0 && iy >= 0 && ix + 1 < roi_f.cols && iy + 1 < roi_f.rows)) {
        const double fx = px - ix, fy = py - iy;
        const float* r0 = roi_f.ptr<float>(iy) + ix;
        const float* r1 = r0 + roi_f.step1();
        v = static_cast<float>((1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]));
      }
      out[c] = v;
    }
  }
  // Polarity: the sign of the mean rise along +n over the whole edge (or the caller's hint).
  double total = 0.0;
  for (int r = 0; r < rows; ++r) total += prof.at<float>(r, cols - 1) - prof.at<float>(r, 0);
  const double s = polarity_hint != 0.0 ? polarity_hint : (total >= 0.0 ? 1.0 : -1.0);
  *polarity = s;
  std::vector<cv::Point2f> pts;
  pts.reserve(static_cast<std::size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    double sw = 0.0, swt = 0.0;
    bool outside = false;
    for (int c = 0; c < cols; ++c) outside |= prof.at<float>(r, c) < 0.0f;
    if (outside) continue;  // profile leaves the image
    for (int c = 0; c + 1 < cols; ++c) {
      const double w = s * (prof.at<float>(r, c + 1) - prof.at<float>(r, c));
      if (w <= 0.0) continue;
      sw += w;
      swt += w * (-window_px + 0.25 * (c + 0.5));
    }
    if (sw <= 0.0) continue;
    const double alpha = 0.15 + 0.7 * (r + 0.5) / rows;
    const Eigen::Vector2d e = a + alpha * d + (swt / sw) * n;
    pts.emplace_back(static_cast<float>(e.x()), static_cast<float>(e.y()));
  }
  if (pts.size() < 4) return false;
  cv::fitLine(pts, *line, cv::DIST_L2, 0, 1e-4, 1e-4);
  return true;
}

bool intersect(const cv::Vec4f& l1, const cv::Vec4f& l2, Eigen::Vector2d* x) {
  const Eigen::Vector2d d1(l1[0], l1[1]), p1(l1[2], l1[3]), d2(l2[0], l2[1]), p2(l2[2], l2[3]);
  const double det = d1.x() * (-d2.y()) - d1.y() * (-d2.x());
  if (std::abs(det) < 1e-6) return false;
  const Eigen::Vector2d r = p2 - p1;
  const double t = (r.x() * (-d2.y()) - r.y() * (-d2.x())) / det;
  *x = p1 + t * d1;
  return true;
}

}  // namespace

bool refine_tag_corners(const cv::Mat& gray, std::array<Eigen::Vector2d, 4>* corners, double window_px) {
  if (gray.empty() || gray.type() != CV_8UC1 || !corners) return false;
  Eigen::Vector2d lo = (*corners)[0], hi = (*corners)[0];
  for (const auto& c : *corners) {
    if (!c.allFinite()) return false;
    lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  }
  // Work on a float copy of the tag's neighbourhood only (bilinear samples must not be quantized).
  const double pad = 2.0 * window_px + 3.0;
  const int x0 = std::clamp(static_cast<int>(std::floor(lo.x() - pad)), 0, gray.cols - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(lo.y() - pad)), 0, gray.rows - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(hi.x() + pad)) + 1, x0 + 1, gray.cols);
  const int y1 = std::clamp(static_cast<int>(std::ceil(hi.y() + pad)) + 1, y0 + 1, gray.rows);
  cv::Mat roi_f;
  gray(cv::Rect(x0, y0, x1 - x0, y1 - y0)).convertTo(roi_f, CV_32F);
  const Eigen::Vector2d origin(x0, y0);
  std::array<Eigen::Vector2d, 4> c = *corners;
  for (int pass = 0; pass < 2; ++pass) {
    std::array<cv::Vec4f, 4> lines;
    double polarity = 0.0;
    for (int e = 0; e < 4; ++e) {
      // All four edges of a tag have the same polarity (dark inside or, reversed, bright inside) when
      // walked in the same winding, so the first edge's decides for the others.
      double pol = 0.0;
      if (!edge_line(roi_f, origin, c[e], c[(e + 1) % 4], window_px, polarity, &lines[e], &pol)) return false;
      if (e == 0) polarity = pol;
    }
    std::array<Eigen::Vector2d, 4> next;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector2d x;
      if (!intersect(lines[(k + 3) % 4], lines[k], &x)) return false;
      next[k] = x;
    }
    for (int k = 0; k < 4; ++k) {
      if (!((next[k] - (*corners)[k]).norm() <= window_px)) return false;
    }
    c = next;
  }
  *corners = c;
  return true;
}

struct TagDetector::Impl {
  apriltag_detector_t* td = nullptr;
  apriltag_family_t* tf = nullptr;
  void (*destroy_family)(apriltag_family_t*) = nullptr;
  std::vector<std::uint8_t> masked;  // track(): the frame with everything outside the crops blanked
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
  auto& qtp = impl_->td->qtp;
  qtp.min_cluster_pixels = params_.quad.min_cluster_pixels;
  qtp.max_nmaxima = params_.quad.max_nmaxima;
  // libapriltag 3.3 reads cos_critical_rad in the fit; both are kept consistent as its create() does.
  qtp.critical_rad = static_cast<float>(params_.quad.critical_angle_deg * std::numbers::pi / 180.0);
  qtp.cos_critical_rad = std::cos(qtp.critical_rad);
  qtp.max_line_fit_mse = static_cast<float>(params_.quad.max_line_fit_mse);
  qtp.min_white_black_diff = params_.quad.min_white_black_diff;
  qtp.deglitch = params_.quad.deglitch ? 1 : 0;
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

int TagDetector::min_image_side_px() const {
  // libapriltag 3.3's decimated size: 1 + (n - 1) / f for an integer factor f, n / 3 * 2 for 1.5.
  constexpr int kMinDecimatedPx = 4;
  if (params_.decimate == 1.5) return 3 * kMinDecimatedPx / 2;
  const int f = std::max(1, static_cast<int>(params_.decimate));
  return (kMinDecimatedPx - 1) * f + 1;
}

std::vector<TagObservation> TagDetector::run_apriltag(int width, int height, int stride, const std::uint8_t* data,
                                                      int x0, int y0) const {
  // Guard for libapriltag's quad threshold, which crashes on images of under three decimated rows.
  const int min_px = min_image_side_px();
  if (width < min_px || height < min_px) return {};
  // libapriltag takes a non-const buffer but only reads the input image (it copies before blurring or
  // decimating), so wrapping the caller's pixels (or a crop of them, through the stride) avoids a copy.
  image_u8_t im{width, height, stride, const_cast<std::uint8_t*>(data)};
  zarray_t* dets = apriltag_detector_detect(impl_->td, &im);
  std::vector<TagObservation> out;
  const int n = zarray_size(dets);
  out.reserve(static_cast<std::size_t>(n));
  const Eigen::Vector2d shift(x0 - kApriltagToOpenCvPx, y0 - kApriltagToOpenCvPx);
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
    for (int k = 0; k < 4; ++k) obs.corners_px[k] = Eigen::Vector2d(det->p[3 - k][0], det->p[3 - k][1]) + shift;
    obs.corners_undistorted_px = obs.corners_px;  // replaced in finish() when a camera is given
    out.push_back(obs);
  }
  apriltag_detections_destroy(dets);
  return out;
}

namespace {

void refine_all(std::vector<TagObservation>* raw, const TagDetectorParams& p, int width, int height, int stride,
                const std::uint8_t* data, DetectionStats* stats) {
  if (!p.subpixel_refine || raw->empty()) return;
  const cv::Mat gray(height, width, CV_8UC1, const_cast<std::uint8_t*>(data), static_cast<std::size_t>(stride));
  for (auto& o : *raw) {
    if (!refine_tag_corners(gray, &o.corners_px, p.subpixel_window_px)) ++stats->refine_failed;
    o.corners_undistorted_px = o.corners_px;
  }
}

}  // namespace

std::vector<TagObservation> TagDetector::finish(std::vector<TagObservation> raw, const CameraModel* camera,
                                                DetectionStats* stats) const {
  std::vector<TagObservation> out;
  stats->decoded = static_cast<int>(raw.size());
  out.reserve(raw.size());
  for (const auto& obs : raw) {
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

std::vector<TagObservation> TagDetector::detect_gray(int width, int height, int stride, const std::uint8_t* data,
                                                     const CameraModel* camera, DetectionStats* stats) const {
  if (width == 0 || height == 0) return {};
  if (camera) camera->check_image_size(width, height);
  if (width < min_image_side_px() || height < min_image_side_px()) {
    stats->frame_rejected = true;
    return {};
  }
  stats->searched_pixels = static_cast<long>(width) * height;
  auto raw = run_apriltag(width, height, stride, data, 0, 0);
  refine_all(&raw, params_, width, height, stride, data, stats);
  return finish(std::move(raw), camera, stats);
}

namespace {

struct Box {
  int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool contains(const Eigen::Vector2d& p) const { return p.x() >= x0 && p.x() < x1 && p.y() >= y0 && p.y() < y1; }
  long area() const { return static_cast<long>(x1 - x0) * (y1 - y0); }
};

// libapriltag's threshold works on 4x4 tiles of the decimated image; crops aligned to them leave every
// tile wholly inside or outside a crop. libapriltag 3.3 decimates by int(decimate), except for its
// special 1.5 case (3x3 -> 2x2 blocks).
int crop_grid_px(double decimate) {
  if (decimate == 1.5) return 6;
  return 4 * std::max(1, static_cast<int>(decimate));
}

}  // namespace

void TagDetector::reset_tracking() {
  tracks_.clear();
  frames_since_full_ = 0;
}

std::vector<TagObservation> TagDetector::track(const ImageU8& image, const CameraModel* camera,
                                               DetectionStats* stats) {
  DetectionStats local;
  DetectionStats& st = stats ? *stats : local;
  st = DetectionStats{};
  if (image.width < 0 || image.height < 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    st.frame_rejected = true;
    return {};
  }
  return track_gray(image.width, image.height, image.width, image.pixels.data(), camera, &st);
}

std::vector<TagObservation> TagDetector::track(const cv::Mat& image, const CameraModel* camera,
                                               DetectionStats* stats) {
  DetectionStats local;
  DetectionStats& st = stats ? *stats : local;
  st = DetectionStats{};
  if (image.empty()) return {};
  if (image.depth() != CV_8U || image.dims != 2 || image.channels() != 1) {
    cv::Mat gray = image;
    if (image.depth() == CV_8U && image.dims == 2 && image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    else if (image.depth() == CV_8U && image.dims == 2 && image.channels() == 4) cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
    else throw std::invalid_argument("detect: expected an 8-bit grey, BGR or BGRA image");
    return track_gray(gray.cols, gray.rows, static_cast<int>(gray.step[0]), gray.data, camera, &st);
  }
  return track_gray(image.cols, image.rows, static_cast<int>(image.step[0]), image.data, camera, &st);
}

std::vector<TagObservation> TagDetector::track_gray(int width, int height, int stride, const std::uint8_t* data,
                                                    const CameraModel* camera, DetectionStats* stats) {
  if (!params_.roi.enabled) return detect_gray(width, height, stride, data, camera, stats);
  if (width == 0 || height == 0) {
    reset_tracking();
    return {};
  }
  if (width < min_image_side_px() || height < min_image_side_px()) {
    if (camera) camera->check_image_size(width, height);
    reset_tracking();
    stats->frame_rejected = true;
    return {};
  }
  if (camera) camera->check_image_size(width, height);
  const auto& rp = params_.roi;
  ++frames_since_full_;
  std::vector<TagObservation> out;
  bool full = tracks_.empty() || frames_since_full_ >= rp.full_frame_every;
  if (!full) {
    // One box per tracked tag; overlapping boxes are merged, so that a tag between two close ones is
    // judged against one box by the edge test below.
    const int grid = crop_grid_px(params_.decimate);
    const double context = 8.0 * params_.decimate;  // two threshold tiles of the decimated image
    std::vector<Box> boxes;
    for (const auto& t : tracks_) {
      Eigen::Vector2d lo = t.corners_px[0], hi = t.corners_px[0];
      for (const auto& c : t.corners_px) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
      const double size = (hi - lo).maxCoeff();
      const double grow = context + rp.margin_px + rp.margin_tag_fraction * size + rp.max_motion_px;
      Box b{static_cast<int>(std::floor(lo.x() - grow)), static_cast<int>(std::floor(lo.y() - grow)),
            static_cast<int>(std::ceil(hi.x() + grow)) + 1, static_cast<int>(std::ceil(hi.y() + grow)) + 1};
      // Align outward to the tile grid, so that every threshold tile is wholly inside or outside.
      b.x0 = std::max(0, b.x0 - ((b.x0 % grid) + grid) % grid);
      b.y0 = std::max(0, b.y0 - ((b.y0 % grid) + grid) % grid);
      b.x1 = std::min(width, b.x1 + ((grid - b.x1 % grid) % grid));
      b.y1 = std::min(height, b.y1 + ((grid - b.y1 % grid) % grid));
      if (b.x1 > b.x0 && b.y1 > b.y0) boxes.push_back(b);
    }
    for (bool merged = true; merged;) {
      merged = false;
      for (std::size_t i = 0; i < boxes.size() && !merged; ++i) {
        for (std::size_t j = i + 1; j < boxes.size() && !merged; ++j) {
          if (boxes[i].overlaps(boxes[j])) {
            boxes[i] = {std::min(boxes[i].x0, boxes[j].x0), std::min(boxes[i].y0, boxes[j].y0),
                        std::max(boxes[i].x1, boxes[j].x1), std::max(boxes[i].y1, boxes[j].y1)};
            boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(j));
            merged = true;
          }
        }
      }
    }
    // libapriltag's quad fit is not translation-invariant in floating point (its corner search
    // compares near-equal errors, so a shifted origin can pick a neighbouring boundary point): the
    // crops are therefore searched in place, as one full-size image that is constant outside them. A
    // constant region has no contrast, so libapriltag's threshold marks it "unknown" and its
    // segmentation and quad fit skip it; only the cheap per-pixel stages still see the whole frame.
    auto& buf = impl_->masked;
    buf.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
    for (const auto& b : boxes) {
      for (int y = b.y0; y < b.y1; ++y) {
        std::copy_n(data + static_cast<std::ptrdiff_t>(y) * stride + b.x0, b.x1 - b.x0,
                    buf.data() + static_cast<std::ptrdiff_t>(y) * width + b.x0);
      }
      stats->searched_pixels += b.area();
    }
    // A tag whose own context reaches a crop edge may see a different threshold than in the full
    // frame; it is not trusted (and counts as lost, below). At the image border there is nothing to
    // differ.
    std::vector<TagObservation> raw;
    for (auto& o : run_apriltag(width, height, width, buf.data(), 0, 0)) {
      Eigen::Vector2d lo = o.corners_px[0], hi = o.corners_px[0];
      for (const auto& c : o.corners_px) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
      const bool inside = std::any_of(boxes.begin(), boxes.end(), [&](const Box& b) {
        return (b.x0 == 0 || lo.x() - context >= b.x0) && (b.y0 == 0 || lo.y() - context >= b.y0) &&
               (b.x1 == width || hi.x() + context < b.x1) && (b.y1 == height || hi.y() + context < b.y1);
      });
      if (inside) raw.push_back(o);
    }
    stats->crops = static_cast<int>(boxes.size());
    refine_all(&raw, params_, width, height, stride, data, stats);
    out = finish(std::move(raw), camera, stats);
    // A tracked tag that its crop no longer shows: it moved faster than allowed, left the crop or was
    // occluded. Search the whole frame now rather than lose it for up to full_frame_every frames.
    for (const auto& t : tracks_) {
      const bool seen = std::any_of(out.begin(), out.end(), [&](const TagObservation& o) { return o.id == t.id; });
      if (!seen) {
        full = true;
        stats->lost_tag_fallback = true;
        break;
      }
    }
  }
  stats->full_frame = full;
  if (full) {
    const long crop_pixels = stats->searched_pixels;
    const int crops = stats->crops;
    const bool fallback = stats->lost_tag_fallback;
    *stats = DetectionStats{};
    stats->crops = crops;
    stats->lost_tag_fallback = fallback;
    stats->full_frame = true;
    stats->searched_pixels = crop_pixels + static_cast<long>(width) * height;
    auto raw = run_apriltag(width, height, stride, data, 0, 0);
    refine_all(&raw, params_, width, height, stride, data, stats);
    out = finish(std::move(raw), camera, stats);
    frames_since_full_ = 0;
  }
  tracks_.clear();
  for (const auto& o : out) tracks_.push_back({o.id, o.corners_px});
  return out;
}

}  // namespace netpen::vision
