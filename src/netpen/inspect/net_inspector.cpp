#include "netpen/inspect/net_inspector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "netpen/io/yaml_node.hpp"

namespace netpen::inspect {

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("net inspector params: " + what); }

int odd_window(double px, const NetInspectorParams& p) {
  int w = static_cast<int>(std::lround(px));
  w = std::clamp(w, p.min_window_px, p.max_window_px);
  if (w % 2 == 0) ++w;
  return w;
}

// What a connected component of non-twine pixels is.
enum class RegionClass : std::uint8_t {
  kOpen,   // a mesh opening (intact, torn, or a partial one at the border) or a speck: open pixels
  kVoid,   // seen through but not net: a hole, open water beyond the net, a masked region
  kSolid,  // as dark as the twine: solid growth, net but not open
};

double median_of(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) {
    const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
    m = 0.5 * (m + lower);
  }
  return m;
}

double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }

}  // namespace

void validate(const NetInspectorParams& p) {
  const auto finite_pos = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!finite_pos(p.window_pitches)) bad("window_pitches must be > 0");
  if (p.min_window_px < 3) bad("min_window_px must be >= 3");
  if (p.max_window_px < p.min_window_px) bad("max_window_px must be >= min_window_px");
  if (p.default_window_px < p.min_window_px || p.default_window_px > p.max_window_px)
    bad("default_window_px must be within [min_window_px, max_window_px]");
  if (!(std::isfinite(p.presmooth_sigma_px) && p.presmooth_sigma_px >= 0.0)) bad("presmooth_sigma_px must be >= 0");
  if (!(std::isfinite(p.offset_dn) && p.offset_dn >= 0.0)) bad("offset_dn must be >= 0");
  if (!(std::isfinite(p.noise_k) && p.noise_k >= 0.0)) bad("noise_k must be >= 0");
  if (p.line_px < 1 || p.line_px > 31) bad("line_px must be in [1, 31]");
  if (!(std::isfinite(p.min_contrast_k) && p.min_contrast_k >= 0.0)) bad("min_contrast_k must be >= 0");
  if (!(std::isfinite(p.min_opening_area_px) && p.min_opening_area_px >= 1.0)) bad("min_opening_area_px must be >= 1");
  if (p.min_openings < 3) bad("min_openings must be >= 3");
  if (!(std::isfinite(p.min_median_area_px) && p.min_median_area_px >= 1.0)) bad("min_median_area_px must be >= 1");
  if (!(std::isfinite(p.torn_min_ratio) && p.torn_min_ratio > 1.0)) bad("torn_min_ratio must be > 1");
  if (!(std::isfinite(p.hole_min_ratio) && p.hole_min_ratio > p.torn_min_ratio))
    bad("hole_min_ratio must be > torn_min_ratio");
  if (!(std::isfinite(p.max_hole_ratio) && p.max_hole_ratio > p.hole_min_ratio)) bad("max_hole_ratio must be > hole_min_ratio");
  if (!(std::isfinite(p.min_robust_z) && p.min_robust_z >= 0.0)) bad("min_robust_z must be >= 0");
  if (!(std::isfinite(p.solid_max_level) && p.solid_max_level >= 0.0 && p.solid_max_level <= 1.0))
    bad("solid_max_level must be in [0, 1]");
  if (!(std::isfinite(p.confirm_ring_pitches) && p.confirm_ring_pitches >= 0.0)) bad("confirm_ring_pitches must be >= 0");
  if (!(std::isfinite(p.confirm_min_intact_fraction) && p.confirm_min_intact_fraction >= 0.0 &&
        p.confirm_min_intact_fraction <= 1.0))
    bad("confirm_min_intact_fraction must be in [0, 1]");
  if (p.fouling_cell_px < 4) bad("fouling_cell_px must be >= 4");
  if (!(std::isfinite(p.fouling_min_net_fraction) && p.fouling_min_net_fraction > 0.0 && p.fouling_min_net_fraction <= 1.0))
    bad("fouling_min_net_fraction must be in (0, 1]");
  if (!(std::isfinite(p.fouling_min_fraction) && p.fouling_min_fraction > 0.0 && p.fouling_min_fraction <= 1.0))
    bad("fouling_min_fraction must be in (0, 1]");
  if (!(std::isfinite(p.outline_epsilon_px) && p.outline_epsilon_px >= 0.0)) bad("outline_epsilon_px must be >= 0");
  if (p.max_detections < 0) bad("max_detections must be >= 0");
}

NetInspectorParams parse_net_inspector_params(const io::YamlNode& node) {
  NetInspectorParams p;
  const std::string pol = node.get_enum("polarity", {"auto", "dark", "bright"}, "auto");
  p.polarity = pol == "dark" ? TwinePolarity::kDark : pol == "bright" ? TwinePolarity::kBright : TwinePolarity::kAuto;
  p.window_pitches = node.get_double("window_pitches", p.window_pitches, io::Range::closed(0.5, 20.0));
  p.default_window_px = node.get_int("default_window_px", p.default_window_px, io::Range::closed(3, 1001));
  p.min_window_px = node.get_int("min_window_px", p.min_window_px, io::Range::closed(3, 1001));
  p.max_window_px = node.get_int("max_window_px", p.max_window_px, io::Range::closed(3, 1001));
  p.presmooth_sigma_px = node.get_double("presmooth_sigma_px", p.presmooth_sigma_px, io::Range::closed(0.0, 10.0));
  p.offset_dn = node.get_double("offset_dn", p.offset_dn, io::Range::closed(0.0, 255.0));
  p.noise_k = node.get_double("noise_k", p.noise_k, io::Range::closed(0.0, 100.0));
  p.line_px = node.get_int("line_px", p.line_px, io::Range::closed(1, 31));
  p.close_gaps = node.get_bool("close_gaps", p.close_gaps);
  p.min_contrast_k = node.get_double("min_contrast_k", p.min_contrast_k, io::Range::closed(0.0, 100.0));
  p.min_opening_area_px = node.get_double("min_opening_area_px", p.min_opening_area_px, io::Range::closed(1.0, 1e6));
  p.min_openings = node.get_int("min_openings", p.min_openings, io::Range::closed(3, 1 << 24));
  p.min_median_area_px = node.get_double("min_median_area_px", p.min_median_area_px, io::Range::closed(1.0, 1e6));
  p.torn_min_ratio = node.get_double("torn_min_ratio", p.torn_min_ratio, {1.0, 100.0, true, false});
  p.hole_min_ratio = node.get_double("hole_min_ratio", p.hole_min_ratio, {1.0, 1000.0, true, false});
  p.min_robust_z = node.get_double("min_robust_z", p.min_robust_z, io::Range::closed(0.0, 1000.0));
  p.max_hole_ratio = node.get_double("max_hole_ratio", p.max_hole_ratio, {1.0, 1e9, true, false});
  p.solid_max_level = node.get_double("solid_max_level", p.solid_max_level, io::Range::closed(0.0, 1.0));
  p.confirm_ring_pitches = node.get_double("confirm_ring_pitches", p.confirm_ring_pitches, io::Range::closed(0.0, 20.0));
  p.confirm_min_intact_fraction =
      node.get_double("confirm_min_intact_fraction", p.confirm_min_intact_fraction, io::Range::closed(0.0, 1.0));
  p.fouling_cell_px = node.get_int("fouling_cell_px", p.fouling_cell_px, io::Range::closed(4, 4096));
  p.fouling_min_net_fraction =
      node.get_double("fouling_min_net_fraction", p.fouling_min_net_fraction, {0.0, 1.0, true, false});
  p.fouling_min_fraction = node.get_double("fouling_min_fraction", p.fouling_min_fraction, {0.0, 1.0, true, false});
  p.outline_epsilon_px = node.get_double("outline_epsilon_px", p.outline_epsilon_px, io::Range::closed(0.0, 100.0));
  p.max_detections = node.get_int("max_detections", p.max_detections, io::Range::closed(0, 1 << 20));
  node.expect_done();
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    node.fail(e.what());
  }
  return p;
}

NetInspectorParams load_net_inspector_params(const std::string& path) {
  const io::YamlNode root = io::YamlNode::load_file(path);
  const NetInspectorParams p = parse_net_inspector_params(root.at("inspector"));
  root.expect_done();
  return p;
}

struct NetInspector::Buffers {
  cv::Mat unresolved, line_f, line_mask, smooth_f, mean_f, resid_f, twine, open, labels, stats, centroids, mask;
  std::vector<float> sample;
};

NetInspector::NetInspector(const NetInspectorParams& params) : params_(params), buf_(std::make_unique<Buffers>()) {
  validate(params_);
}
NetInspector::~NetInspector() = default;
NetInspector::NetInspector(NetInspector&&) noexcept = default;
NetInspector& NetInspector::operator=(NetInspector&&) noexcept = default;

namespace {

struct Segmentation {
  bool dark = true;
  double noise_dn = 0.0;   // sensor noise of the (pre-smoothed) image
  double offset_dn = 0.0;
};

// Robust sensor-noise sigma of the raw image: the MAD of horizontal and of vertical neighbour
// differences (over sqrt 2), the smaller of the two (twine running along one axis inflates only the
// other's), on a sparse lattice.
double raw_noise_dn(const cv::Mat& img, std::vector<float>& v) {
  double best = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 2; ++axis) {
    v.clear();
    for (int y = 1; y + 1 < img.rows; y += 3) {
      const std::uint8_t* g = img.ptr<std::uint8_t>(y);
      const std::uint8_t* g1 = img.ptr<std::uint8_t>(y + 1);
      for (int x = 1 + (y / 3) % 4; x + 1 < img.cols; x += 4)
        v.push_back(static_cast<float>(axis == 0 ? int(g[x + 1]) - int(g[x]) : int(g1[x]) - int(g[x])));
    }
    if (v.empty()) return 0.0;
    const std::size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
    const float med = v[mid];
    for (float& x : v) x = std::abs(x - med);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
    best = std::min(best, 1.4826 * v[mid] / std::sqrt(2.0));
  }
  return best;
}

// The parts of the image connected to its border where the local contrast (the mean |residual| over
// about two windows) is below min_contrast_k x the noise: the dim periphery (vignetting, the lamps'
// falloff, fog) where the twine is not resolved. Computed on a 4x coarser grid. Enclosed
// low-contrast regions (a hole) are kept.
void unresolved_border(const cv::Mat& resid_f, int window, double threshold, cv::Mat& out) {
  const int f = 4;
  const cv::Size small(std::max(1, resid_f.cols / f), std::max(1, resid_f.rows / f));
  cv::Mat a, c;
  cv::resize(cv::abs(resid_f), a, small, 0, 0, cv::INTER_AREA);
  const int k = std::max(3, (2 * window / f) | 1);
  cv::boxFilter(a, c, -1, cv::Size(k, k), cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  cv::Mat low;
  cv::compare(c, threshold, low, cv::CMP_LT);
  cv::Mat lab, st, cen;
  const int n = cv::connectedComponentsWithStats(low, lab, st, cen, 8, CV_32S);
  std::vector<std::uint8_t> border(static_cast<std::size_t>(n), 0);
  for (int i = 1; i < n; ++i) {
    const int* q = st.ptr<int>(i);
    border[static_cast<std::size_t>(i)] = (q[cv::CC_STAT_LEFT] == 0 || q[cv::CC_STAT_TOP] == 0 ||
                                           q[cv::CC_STAT_LEFT] + q[cv::CC_STAT_WIDTH] == small.width ||
                                           q[cv::CC_STAT_TOP] + q[cv::CC_STAT_HEIGHT] == small.height)
                                              ? 255
                                              : 0;
  }
  cv::Mat m(small, CV_8U);
  for (int y = 0; y < small.height; ++y)
    for (int x = 0; x < small.width; ++x) m.at<std::uint8_t>(y, x) = border[static_cast<std::size_t>(lab.at<int>(y, x))];
  cv::resize(m, out, resid_f.size(), 0, 0, cv::INTER_NEAREST);
}

// Local-contrast residual, the twine's polarity and the twine mask (255 = twine).
Segmentation segment(const cv::Mat& img, int window, TwinePolarity polarity, const NetInspectorParams& p,
                     cv::Mat& smooth_f, cv::Mat& mean_f, cv::Mat& resid_f, cv::Mat& line_f, cv::Mat& line_mask,
                     cv::Mat& twine, std::vector<float>& sample) {
  img.convertTo(smooth_f, CV_32F);
  if (p.presmooth_sigma_px > 0.0) cv::GaussianBlur(smooth_f, smooth_f, cv::Size(0, 0), p.presmooth_sigma_px);
  cv::boxFilter(smooth_f, mean_f, CV_32F, cv::Size(window, window), cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  cv::subtract(smooth_f, mean_f, resid_f);
  Segmentation s;
  if (polarity == TwinePolarity::kAuto) {
    // The sign of the residual's third central moment on a sparse lattice (every 5th pixel of every
    // 3rd row): the twine, thin and in the minority, is the heavy tail.
    sample.clear();
    double mean = 0.0;
    for (int y = 0; y < resid_f.rows; y += 3) {
      const float* r = resid_f.ptr<float>(y);
      for (int x = (y / 3) % 5; x < resid_f.cols; x += 5) {
        sample.push_back(r[x]);
        mean += r[x];
      }
    }
    mean /= std::max<std::size_t>(1, sample.size());
    double m3 = 0.0;
    for (float x : sample) {
      const double d = x - mean;
      m3 += d * d * d;
    }
    s.dark = m3 <= 0.0;
  } else {
    s.dark = polarity == TwinePolarity::kDark;
  }
  // The noise after the pre-smoothing: a Gaussian of sigma s passes 1 / (2 sqrt(pi) s) of white noise's sigma.
  const double pass = p.presmooth_sigma_px > 0.0 ? std::min(1.0, 1.0 / (2.0 * std::sqrt(3.14159265358979) * p.presmooth_sigma_px)) : 1.0;
  s.noise_dn = raw_noise_dn(img, sample) * pass;
  // Twine is a line: the residual averaged along rows (horizontal twine) and along columns (vertical
  // twine) over line_px pixels keeps a line's contrast and cuts the noise by sqrt(line_px); a pixel is
  // twine when either average is beyond the offset and the pixel itself is on the twine's side.
  const int L = p.line_px;
  const double line_noise = s.noise_dn / std::sqrt(static_cast<double>(L));
  s.offset_dn = std::max(p.offset_dn, p.noise_k * line_noise);
  const double thr = s.dark ? -s.offset_dn : s.offset_dn;
  const int cmp = s.dark ? cv::CMP_LT : cv::CMP_GT;
  if (L > 1) {
    cv::blur(resid_f, line_f, cv::Size(L, 1), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    cv::compare(line_f, thr, twine, cmp);
    cv::blur(resid_f, line_f, cv::Size(1, L), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    cv::compare(line_f, thr, line_mask, cmp);
    cv::bitwise_or(twine, line_mask, twine);
    // Either average also spreads the other axis's twine sideways: keep only pixels that are on the
    // twine's side of their own local mean, so that the twine keeps its width.
    cv::compare(resid_f, 0.0, line_mask, cmp);
    cv::bitwise_and(twine, line_mask, twine);
  } else {
    cv::compare(resid_f, thr, twine, cmp);
  }
  // Bridge one-pixel breaks (a thin twine straddling two pixel columns loses half its contrast in each).
  if (p.close_gaps) cv::morphologyEx(twine, twine, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  return s;
}

struct Region {
  int label = 0;
  double area = 0.0;
  double ratio = 0.0;
  double z = 0.0;
  double mean = 0.0;
  bool edge = false;     // touches the image border or a masked region
  RegionClass cls = RegionClass::kOpen;
};

struct Measurement {
  bool resolved = false;
  double median_area = 0.0;
  double mad_area = 0.0;
  double pitch_px = 0.0;
  int intact = 0;
  double twine_level = 0.0;
  double open_level = 0.0;
  std::vector<Region> regions;   // index = label
};

// Median nearest-neighbour distance between the intact openings' centroids (bucketed).
double median_nn_distance(const std::vector<Eigen::Vector2d>& pts, double cell) {
  if (pts.size() < 2 || !(cell > 0.0)) return 0.0;
  double minx = pts[0].x(), miny = pts[0].y(), maxx = minx, maxy = miny;
  for (const auto& q : pts) {
    minx = std::min(minx, q.x());
    miny = std::min(miny, q.y());
    maxx = std::max(maxx, q.x());
    maxy = std::max(maxy, q.y());
  }
  const int nx = static_cast<int>((maxx - minx) / cell) + 1, ny = static_cast<int>((maxy - miny) / cell) + 1;
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  const auto key = [&](const Eigen::Vector2d& q, int* ix, int* iy) {
    *ix = static_cast<int>((q.x() - minx) / cell);
    *iy = static_cast<int>((q.y() - miny) / cell);
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    int ix = 0, iy = 0;
    key(pts[i], &ix, &iy);
    grid[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ix)].push_back(static_cast<int>(i));
  }
  std::vector<double> nn;
  nn.reserve(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    int ix = 0, iy = 0;
    key(pts[i], &ix, &iy);
    double best = std::numeric_limits<double>::infinity();
    for (int gy = std::max(0, iy - 1); gy <= std::min(ny - 1, iy + 1); ++gy)
      for (int gx = std::max(0, ix - 1); gx <= std::min(nx - 1, ix + 1); ++gx)
        for (int j : grid[static_cast<std::size_t>(gy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(gx)]) {
          if (j == static_cast<int>(i)) continue;
          best = std::min(best, (pts[static_cast<std::size_t>(j)] - pts[i]).squaredNorm());
        }
    if (std::isfinite(best)) nn.push_back(std::sqrt(best));
  }
  return median_of(nn);
}

Measurement measure(const cv::Mat& img, const cv::Mat& twine, const cv::Mat& mask, const NetInspectorParams& p,
                    cv::Mat& open, cv::Mat& labels, cv::Mat& stats, cv::Mat& centroids) {
  Measurement m;
  cv::bitwise_not(twine, open);
  const int n = cv::connectedComponentsWithStats(open, labels, stats, centroids, 4, CV_32S);
  m.regions.resize(static_cast<std::size_t>(n));
  // Per-label intensity sums and twine statistics in one pass.
  std::vector<double> sum(static_cast<std::size_t>(n), 0.0);
  double twine_sum = 0.0;
  std::int64_t twine_n = 0;
  for (int y = 0; y < img.rows; ++y) {
    const std::uint8_t* g = img.ptr<std::uint8_t>(y);
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (l[x] == 0) {
        twine_sum += g[x];
        ++twine_n;
      } else {
        sum[static_cast<std::size_t>(l[x])] += g[x];
      }
    }
  }
  if (!mask.empty()) {
    for (int y = 0; y < mask.rows; ++y) {
      const std::uint8_t* k = mask.ptr<std::uint8_t>(y);
      const int* l = labels.ptr<int>(y);
      for (int x = 0; x < mask.cols; ++x)
        if (k[x] != 0 && l[x] != 0) m.regions[static_cast<std::size_t>(l[x])].edge = true;
    }
  }
  std::vector<double> areas;
  areas.reserve(static_cast<std::size_t>(n));
  for (int i = 1; i < n; ++i) {
    Region& r = m.regions[static_cast<std::size_t>(i)];
    r.label = i;
    const int* s = stats.ptr<int>(i);
    r.area = s[cv::CC_STAT_AREA];
    r.mean = sum[static_cast<std::size_t>(i)] / std::max(1.0, r.area);
    const int x0 = s[cv::CC_STAT_LEFT], y0 = s[cv::CC_STAT_TOP];
    const int x1 = x0 + s[cv::CC_STAT_WIDTH], y1 = y0 + s[cv::CC_STAT_HEIGHT];
    if (x0 == 0 || y0 == 0 || x1 == img.cols || y1 == img.rows) r.edge = true;
    if (!r.edge && r.area >= p.min_opening_area_px) areas.push_back(r.area);
  }
  if (static_cast<int>(areas.size()) < p.min_openings) return m;
  m.median_area = median_of(areas);
  for (double& a : areas) a = std::abs(a - m.median_area);
  m.mad_area = median_of(areas);
  if (m.median_area < p.min_median_area_px) return m;
  // Intact openings: their centroids (pitch), their intensity (what is seen through the mesh).
  std::vector<Eigen::Vector2d> pts;
  double open_sum = 0.0, open_n = 0.0;
  const double sigma = 1.4826 * m.mad_area;
  for (int i = 1; i < n; ++i) {
    Region& r = m.regions[static_cast<std::size_t>(i)];
    r.ratio = r.area / m.median_area;
    r.z = sigma > 0.0 ? (r.area - m.median_area) / sigma : (r.area > m.median_area ? 1e9 : 0.0);
    if (r.edge || r.area < p.min_opening_area_px || r.ratio >= p.torn_min_ratio) continue;
    ++m.intact;
    pts.emplace_back(centroids.at<double>(i, 0), centroids.at<double>(i, 1));
    open_sum += r.mean * r.area;
    open_n += r.area;
  }
  if (m.intact < p.min_openings) return m;
  m.twine_level = twine_n > 0 ? twine_sum / static_cast<double>(twine_n) : 0.0;
  m.open_level = open_sum / std::max(1.0, open_n);
  m.pitch_px = median_nn_distance(pts, 2.0 * std::sqrt(m.median_area) + 2.0);
  m.resolved = m.pitch_px > 0.0;
  return m;
}

// Confirmation of a candidate (torn twine or hole): a broken twine or a hole in a resolved net is
// surrounded by intact openings; where the twine is only too faint for the threshold (a dim zone, the
// lamps' falloff, noise), the neighbours are merged or split too. Returns the fraction of the
// non-twine pixels around the region (its box grown by `ring_px`, the region itself excluded) that
// belong to intact openings (0.4 .. torn_min_ratio median openings, not at an edge).
double intact_fraction_around(const cv::Mat& labels, const cv::Mat& stats, const std::vector<Region>& regions, int label,
                              int ring_px, double torn_min_ratio) {
  const int* s = stats.ptr<int>(label);
  const int x0 = std::max(0, s[cv::CC_STAT_LEFT] - ring_px), y0 = std::max(0, s[cv::CC_STAT_TOP] - ring_px);
  const int x1 = std::min(labels.cols, s[cv::CC_STAT_LEFT] + s[cv::CC_STAT_WIDTH] + ring_px);
  const int y1 = std::min(labels.rows, s[cv::CC_STAT_TOP] + s[cv::CC_STAT_HEIGHT] + ring_px);
  double intact = 0.0, all = 0.0;
  for (int y = y0; y < y1; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = x0; x < x1; ++x) {
      if (l[x] == 0 || l[x] == label) continue;
      const Region& r = regions[static_cast<std::size_t>(l[x])];
      all += 1.0;
      if (!r.edge && r.ratio >= 0.4 && r.ratio < torn_min_ratio) intact += 1.0;
    }
  }
  return all > 0.0 ? intact / all : 0.0;
}

std::vector<Eigen::Vector2d> outline_of(const cv::Mat& labels, const cv::Mat& stats, int label, double epsilon) {
  const int* s = stats.ptr<int>(label);
  const cv::Rect box(s[cv::CC_STAT_LEFT], s[cv::CC_STAT_TOP], s[cv::CC_STAT_WIDTH], s[cv::CC_STAT_HEIGHT]);
  cv::Mat crop = cv::Mat::zeros(box.height + 2, box.width + 2, CV_8U);
  for (int y = 0; y < box.height; ++y) {
    const int* l = labels.ptr<int>(box.y + y) + box.x;
    std::uint8_t* c = crop.ptr<std::uint8_t>(y + 1) + 1;
    for (int x = 0; x < box.width; ++x) c[x] = l[x] == label ? 255 : 0;
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(crop, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  std::vector<Eigen::Vector2d> out;
  if (contours.empty()) return out;
  const auto& c = *std::max_element(contours.begin(), contours.end(),
                                    [](const auto& a, const auto& b) { return a.size() < b.size(); });
  std::vector<cv::Point> simple;
  if (epsilon > 0.0 && c.size() > 4)
    cv::approxPolyDP(c, simple, epsilon, true);
  else
    simple = c;
  out.reserve(simple.size());
  for (const auto& q : simple) out.emplace_back(q.x - 1 + box.x, q.y - 1 + box.y);
  return out;
}

}  // namespace

FrameInspection NetInspector::inspect(const ImageU8& image, Time stamp, const InspectHint& hint) {
  FrameInspection out;
  out.stamp = stamp;
  ++stats_.frames;
  const auto w = static_cast<std::size_t>(std::max(0, image.width));
  const auto h = static_cast<std::size_t>(std::max(0, image.height));
  if (image.width <= 0 || image.height <= 0 || image.pixels.size() != w * h) {
    ++stats_.frames_rejected;
    return out;
  }
  const auto [lo, hi] = std::minmax_element(image.pixels.begin(), image.pixels.end());
  if (*lo == *hi) {
    ++stats_.frames_rejected;
    return out;
  }
  const NetInspectorParams& p = params_;
  Buffers& b = *buf_;
  const cv::Mat img(image.height, image.width, CV_8U, const_cast<std::uint8_t*>(image.pixels.data()));
  b.mask.release();
  if (!hint.masked_px.empty()) {
    b.mask = cv::Mat::zeros(img.size(), CV_8U);
    std::vector<std::vector<cv::Point>> polys;
    for (const auto& poly : hint.masked_px) {
      std::vector<cv::Point> q;
      for (const auto& v : poly)
        if (v.allFinite()) q.emplace_back(static_cast<int>(std::lround(v.x())), static_cast<int>(std::lround(v.y())));
      if (q.size() >= 3) polys.push_back(std::move(q));
    }
    if (!polys.empty()) cv::fillPoly(b.mask, polys, cv::Scalar(255));
  }
  const bool have_hint = std::isfinite(hint.mesh_pitch_px) && hint.mesh_pitch_px > 0.0;
  int window = have_hint ? odd_window(p.window_pitches * hint.mesh_pitch_px, p) : p.default_window_px;
  cv::Mat hint_mask = b.mask;
  const auto segment_all = [&]() {
    const Segmentation sg = segment(img, window, p.polarity, p, b.smooth_f, b.mean_f, b.resid_f, b.line_f, b.line_mask, b.twine, b.sample);
    b.mask = hint_mask.empty() ? cv::Mat() : hint_mask.clone();
    if (p.min_contrast_k > 0.0) {
      unresolved_border(b.resid_f, window, p.min_contrast_k * sg.noise_dn, b.unresolved);
      if (cv::countNonZero(b.unresolved) > 0) {
        if (b.mask.empty()) b.mask = b.unresolved.clone();
        else cv::bitwise_or(b.mask, b.unresolved, b.mask);
      }
    }
    if (!b.mask.empty()) b.twine.setTo(0, b.mask);
    return sg;
  };
  Segmentation seg = segment_all();
  Measurement m = measure(img, b.twine, b.mask, p, b.open, b.labels, b.stats, b.centroids);
  if (!have_hint && m.resolved) {
    const int ideal = odd_window(p.window_pitches * m.pitch_px, p);
    if (ideal > 1.5 * window || 1.5 * ideal < window) {
      window = ideal;
      seg = segment_all();
      m = measure(img, b.twine, b.mask, p, b.open, b.labels, b.stats, b.centroids);
    }
  }
  if (!m.resolved) return out;
  ++stats_.frames_resolved;
  out.net_resolved = true;
  out.mesh_pitch_px = m.pitch_px;
  out.openings_measured = m.intact;

  // Classify the regions; holes and torn twines become detections.
  const double contrast = m.open_level - m.twine_level;  // signed: < 0 for bright twine
  std::vector<ImageDetection> found;
  for (std::size_t i = 1; i < m.regions.size(); ++i) {
    Region& r = m.regions[i];
    if (r.area < p.min_opening_area_px || r.ratio < p.torn_min_ratio) continue;  // intact, partial or speck
    const double level = contrast != 0.0 ? (r.mean - m.twine_level) / contrast : 1.0;
    if (std::abs(level) < p.solid_max_level) {  // about as bright as the twine: growth on it
      r.cls = RegionClass::kSolid;
      continue;
    }
    if (r.edge) {
      r.cls = RegionClass::kVoid;
      continue;
    }
    if (r.z >= p.min_robust_z && r.ratio <= p.max_hole_ratio &&
        intact_fraction_around(b.labels, b.stats, m.regions, r.label,
                               static_cast<int>(std::ceil(p.confirm_ring_pitches * m.pitch_px)), p.torn_min_ratio) <
            p.confirm_min_intact_fraction) {
      ++stats_.candidates_unconfirmed;
      continue;  // in a zone where the mesh is not resolved: not a detection
    }
    if (r.ratio < p.hole_min_ratio) {
      if (r.z < p.min_robust_z) continue;  // a wide opening, within the spread
      ImageDetection d;
      d.kind = NetDamageKind::kTornTwine;
      d.opening_ratio = r.ratio;
      d.score = clamp01((r.ratio - p.torn_min_ratio) / (p.hole_min_ratio - p.torn_min_ratio));
      d.area_px2 = r.area;
      d.centroid_px = {b.centroids.at<double>(r.label, 0), b.centroids.at<double>(r.label, 1)};
      d.outline_px = outline_of(b.labels, b.stats, r.label, p.outline_epsilon_px);
      found.push_back(std::move(d));
      continue;
    }
    r.cls = RegionClass::kVoid;
    if (r.ratio > p.max_hole_ratio || r.z < p.min_robust_z) continue;
    ImageDetection d;
    d.kind = NetDamageKind::kHole;
    d.opening_ratio = r.ratio;
    d.score = clamp01((r.ratio - p.hole_min_ratio) / p.hole_min_ratio);
    d.area_px2 = r.area;
    d.centroid_px = {b.centroids.at<double>(r.label, 0), b.centroids.at<double>(r.label, 1)};
    d.outline_px = outline_of(b.labels, b.stats, r.label, p.outline_epsilon_px);
    found.push_back(std::move(d));
  }

  // Fouling grid: open, void and total pixels per cell.
  const int rows = std::max(1, static_cast<int>(std::lround(static_cast<double>(img.rows) / p.fouling_cell_px)));
  const int cols = std::max(1, static_cast<int>(std::lround(static_cast<double>(img.cols) / p.fouling_cell_px)));
  std::vector<std::uint8_t> cls(m.regions.size(), 0);  // 0 twine, 1 open, 2 void, 3 solid
  for (std::size_t i = 1; i < m.regions.size(); ++i)
    cls[i] = m.regions[i].cls == RegionClass::kOpen ? 1 : m.regions[i].cls == RegionClass::kVoid ? 2 : 3;
  std::vector<double> open_px(static_cast<std::size_t>(rows * cols), 0.0), void_px(open_px.size(), 0.0),
      all_px(open_px.size(), 0.0);
  std::vector<int> col_of(static_cast<std::size_t>(img.cols));
  for (int x = 0; x < img.cols; ++x) col_of[static_cast<std::size_t>(x)] = std::min(cols - 1, x * cols / img.cols);
  for (int y = 0; y < img.rows; ++y) {
    const int cy = std::min(rows - 1, y * rows / img.rows);
    const int* l = b.labels.ptr<int>(y);
    const std::uint8_t* k = b.mask.empty() ? nullptr : b.mask.ptr<std::uint8_t>(y);
    double* op = &open_px[static_cast<std::size_t>(cy * cols)];
    double* vp = &void_px[static_cast<std::size_t>(cy * cols)];
    double* ap = &all_px[static_cast<std::size_t>(cy * cols)];
    for (int x = 0; x < img.cols; ++x) {
      const int c = col_of[static_cast<std::size_t>(x)];
      ap[c] += 1.0;
      const std::uint8_t t = (k != nullptr && k[x] != 0) ? 2 : cls[static_cast<std::size_t>(l[x])];
      if (t == 1) op[c] += 1.0;
      else if (t == 2) vp[c] += 1.0;
    }
  }
  const double clean_open = std::min(1.0, m.median_area / (m.pitch_px * m.pitch_px));
  out.fouling_rows = rows;
  out.fouling_cols = cols;
  out.fouling_fraction.assign(static_cast<std::size_t>(rows * cols), std::numeric_limits<float>::quiet_NaN());
  cv::Mat fouled = cv::Mat::zeros(rows, cols, CV_8U);
  for (std::size_t c = 0; c < open_px.size(); ++c) {
    const double net = all_px[c] - void_px[c];
    if (net < p.fouling_min_net_fraction * all_px[c] || net <= 0.0) continue;
    const double f = clamp01(1.0 - (open_px[c] / net) / clean_open);
    out.fouling_fraction[c] = static_cast<float>(f);
    if (f >= p.fouling_min_fraction) fouled.data[c] = 255;
  }
  if (cv::countNonZero(fouled) > 0) {
    cv::Mat flab, fstats, fcent;
    const int nf = cv::connectedComponentsWithStats(fouled, flab, fstats, fcent, 8, CV_32S);
    const double cw = static_cast<double>(img.cols) / cols, ch = static_cast<double>(img.rows) / rows;
    for (int i = 1; i < nf; ++i) {
      double sum_f = 0.0, sum_area = 0.0, cx = 0.0, cy = 0.0;
      cv::Mat one = cv::Mat::zeros(rows + 2, cols + 2, CV_8U);
      for (int y = 0; y < rows; ++y)
        for (int x = 0; x < cols; ++x) {
          if (flab.at<int>(y, x) != i) continue;
          one.at<std::uint8_t>(y + 1, x + 1) = 255;
          const double a = cw * ch;
          sum_f += out.fouling_fraction[static_cast<std::size_t>(y * cols + x)] * a;
          sum_area += a;
          cx += (x + 0.5) * cw * a;
          cy += (y + 0.5) * ch * a;
        }
      // Outline: the cells' union traced on the grid (corners of cells, via a 2x upsampled mask so
      // that the traced pixel centres fall on cell corners).
      cv::Mat up;
      cv::resize(one, up, cv::Size(), 2.0, 2.0, cv::INTER_NEAREST);
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(up, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
      ImageDetection d;
      d.kind = NetDamageKind::kFouling;
      d.area_px2 = sum_area;
      d.opening_ratio = sum_f / sum_area;
      d.score = clamp01((d.opening_ratio - p.fouling_min_fraction) / std::max(1e-9, 1.0 - p.fouling_min_fraction));
      d.centroid_px = {cx / sum_area - 0.5, cy / sum_area - 0.5};
      if (!contours.empty()) {
        const auto& c = *std::max_element(contours.begin(), contours.end(),
                                          [](const auto& a, const auto& b2) { return a.size() < b2.size(); });
        for (const auto& q : c) {
          // up-pixel q covers grid cell floor(q/2) - 1; its outer side lies on the cell's corner.
          const double gx = std::floor((q.x + 1) / 2.0) - 1.0, gy = std::floor((q.y + 1) / 2.0) - 1.0;
          d.outline_px.emplace_back(gx * cw - 0.5, gy * ch - 0.5);
        }
      }
      found.push_back(std::move(d));
    }
  }

  std::stable_sort(found.begin(), found.end(), [](const ImageDetection& a, const ImageDetection& c) {
    return a.area_px2 > c.area_px2;
  });
  if (static_cast<int>(found.size()) > p.max_detections) {
    stats_.detections_dropped += static_cast<std::int64_t>(found.size()) - p.max_detections;
    found.resize(static_cast<std::size_t>(p.max_detections));
  }
  for (const auto& d : found) ++stats_.detections_by_kind[static_cast<std::size_t>(d.kind)];
  out.detections = std::move(found);
  return out;
}

}  // namespace netpen::inspect
