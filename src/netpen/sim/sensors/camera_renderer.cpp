#include "netpen/sim/sensors/camera_renderer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "netpen/core/angles.hpp"
#include "netpen/core/tag_geometry.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

namespace netpen::sim {
namespace {

constexpr float kFarRange = std::numeric_limits<float>::infinity();
constexpr double kNearPlaneM = 0.01;  // primitives are clipped to z >= this in the camera frame
constexpr int kCoarse = 4;             // background grid step (px)
constexpr double kTextureTexelM = 0.02;
constexpr int kTextureSize = 256;  // tile of kTextureSize^2 texels, wraps
constexpr int kNormalCellsLog2 = 12;  // inverse-CDF table of the sensor's normal noise: 4096 cells
constexpr int kNormalCells = 1 << kNormalCellsLog2;
constexpr double kLutMaxRangeM = 80.0;
constexpr int kMaxAntialiasSamples = 256;  // validate() bounds camera_sim.antialias_samples
constexpr int kLutSize = 1 << 15;

struct Family {
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

Family family_functions(const std::string& name) {
  if (name == "tag36h11") return {tag36h11_create, tag36h11_destroy};
  if (name == "tag25h9") return {tag25h9_create, tag25h9_destroy};
  if (name == "tag16h5") return {tag16h5_create, tag16h5_destroy};
  if (name == "tagStandard41h12") return {tagStandard41h12_create, tagStandard41h12_destroy};
  if (name == "tagStandard52h13") return {tagStandard52h13_create, tagStandard52h13_destroy};
  if (name == "tagCircle21h7") return {tagCircle21h7_create, tagCircle21h7_destroy};
  if (name == "tagCircle49h12") return {tagCircle49h12_create, tagCircle49h12_destroy};
  if (name == "tagCustom48h12") return {tagCustom48h12_create, tagCustom48h12_destroy};
  throw std::invalid_argument("camera_sim.tag_family: unknown family '" + name + "'");
}

// A planar primitive: a net panel (s along the panel, t down) or a tag (s = tag x, t = tag y).
struct Primitive {
  bool is_tag = false;
  int tag = -1;  // index into Impl::tag_cells
  Eigen::Vector3d O_W, es_W, et_W, n_W;
  double s0 = 0, s1 = 0, t0 = 0, t1 = 0;  // extent in (s, t)
  std::array<Eigen::Vector3d, 4> corners_W;
};

// Per-frame view of a primitive: the homography rows taking a normalised ray d = (x, y, 1) to plane
// coordinates, u = hu.d / hn.d, v = hv.d / hn.d, with depth z = k / hn.d.
struct View {
  const Primitive* prim = nullptr;
  float hu[3], hv[3], hn[3];
  float k = 0;
  bool front = true;  // the camera sees the face the plane normal points out of
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // pixel bounding box, inclusive
  std::vector<Eigen::Vector3d> poly_C;    // clipped polygon in C
  double distance = 0;
};

// floor() without a libm call (x86-64's baseline has no SSE4.1 round); |x| < 2^31 here.
inline float fast_floor(float x) {
  const float t = static_cast<float>(static_cast<int>(x));
  return t > x ? t - 1.0f : t;
}

}  // namespace

struct CameraRenderer::Impl {
  int W = 0, H = 0;
  // Normalised rays (x, y) with z = 1: at pixel centres, and at pixel corners ((W+1) x (H+1); corner
  // (i, j) is at pixel coordinate (i - 0.5, j - 0.5)).
  std::vector<float> cx, cy, cnorm, lamp_ang;
  std::vector<float> kx, ky;
  double xn_min = 0, xn_max = 0, yn_min = 0, yn_max = 0;
  cv::Mat gain;  // CV_32F: white level x vignetting
  // Coarse background grid.
  int cw = 0, ch = 0;
  std::vector<float> bx, by, blamp;
  // Range lookup tables.
  float lut_scale = 0;  // bins per metre
  // Four floats per range bin, interleaved so that a pixel's lookup touches one cache line: ambient and
  // lamp gains, veiling light, forward-scatter weight.
  static constexpr int kLutStride = 4;
  std::vector<float> lut;
  float far_backscatter = 0, far_scatter_w = 0;
  bool forward_scatter = false;
  // Tags.
  apriltag_family_t* family = nullptr;
  void (*family_destroy)(apriltag_family_t*) = nullptr;
  int tag_total = 0;                          // cells across the tag image, white border included
  std::vector<std::vector<float>> tag_cells;        // per tag: 1 = white cell, row-major from the top,
                                                     // zero-padded to a power of two (tag_cell_mask + 1)
  int tag_cell_mask = 0;
  std::vector<Primitive> prims;
  // Antialiasing sample offsets in the unit pixel square (rank-1 lattice), as bilinear weights of the
  // four corner rays.
  std::array<std::vector<float>, 4> aa_weights;  // weight of corner 00, 10, 01, 11 for each sample
  // Background.
  std::optional<TankSpec> tank;
  double seabed_depth_m = 0;
  cv::Mat texture;  // CV_32F kTextureSize^2 tile, zero mean, about unit amplitude
  // Net appearance.
  float mesh_m = 0, twine_m = 0, net_albedo = 0;
  // Sensor.
  std::vector<float> normal_knots;  // kNormalCells + 1 knots of the piecewise-linear inverse normal CDF
  std::uint64_t noise_key = 0;      // from the scenario seed, mixed with every frame's seed
  float inv_gain = 0, read_var = 0;
  bool noisy = false;
  // Frame buffers kept between frames so that render() does not fault in fresh pages every frame (this
  // makes render() non-reentrant on one renderer; the SIL renders from one thread).
  SceneBuffers scene_scratch;
  cv::Mat blur_scratch, filter_scratch;

  ~Impl() {
    if (family) family_destroy(family);
  }

  float tex(double u_m, double v_m) const {
    const double fu = u_m / kTextureTexelM, fv = v_m / kTextureTexelM;
    const double iu = std::floor(fu), iv = std::floor(fv);
    const float au = static_cast<float>(fu - iu), av = static_cast<float>(fv - iv);
    const int m = kTextureSize - 1;
    const int u0 = static_cast<int>(static_cast<long long>(iu) & m), v0 = static_cast<int>(static_cast<long long>(iv) & m);
    const int u1 = (u0 + 1) & m, v1 = (v0 + 1) & m;
    const float* r0 = texture.ptr<float>(v0);
    const float* r1 = texture.ptr<float>(v1);
    return (1 - av) * ((1 - au) * r0[u0] + au * r0[u1]) + av * ((1 - au) * r1[u0] + au * r1[u1]);
  }

  // tex() in float, for the background's fast path.
  float tex_f(float u_m, float v_m) const {
    const float fu = u_m * (1.0f / static_cast<float>(kTextureTexelM)), fv = v_m * (1.0f / static_cast<float>(kTextureTexelM));
    const float iu = fast_floor(fu), iv = fast_floor(fv);
    const float au = fu - iu, av = fv - iv;
    const int m = kTextureSize - 1;
    const int u0 = static_cast<int>(iu) & m, v0 = static_cast<int>(iv) & m;
    const int u1 = (u0 + 1) & m, v1 = (v0 + 1) & m;
    const float* r0 = texture.ptr<float>(v0);
    const float* r1 = texture.ptr<float>(v1);
    return (1 - av) * ((1 - au) * r0[u0] + au * r0[u1]) + av * ((1 - au) * r1[u0] + au * r1[u1]);
  }

  int lut_index(float r) const {
    const float f = r * lut_scale;
    return f >= static_cast<float>(kLutSize - 1) ? kLutSize - 1 : static_cast<int>(f);
  }

  // Radiance and scatter weight of a surface of the given albedo at range r (inf = open water).
  void shade(float albedo, float r, float lamp, float* rad, float* w) const {
    if (!(r < kFarRange)) {
      *rad = far_backscatter;
      *w = far_scatter_w;
      return;
    }
    const int i = lut_index(r);
    const float* e = &lut[static_cast<std::size_t>(i) * kLutStride];
    *rad = albedo * (e[0] + e[1] * lamp) + e[2];
    *w = e[3];
  }

  // Nearest background hit along world ray (c, d); returns range (inf if none) and albedo.
  float cast_background(const CameraSimParams& p, const Eigen::Vector3d& c, const Eigen::Vector3d& d,
                        float* albedo) const {
    double best = std::numeric_limits<double>::infinity();
    *albedo = 0;
    const double dn = d.norm();
    if (tank) {
      const double size[3] = {tank->length_m, tank->width_m, tank->depth_m};
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) continue;
        for (int side = 0; side < 2; ++side) {
          const double t = ((side ? size[a] : 0.0) - c[a]) / d[a];
          if (t <= 1e-9 || t >= best) continue;
          const Eigen::Vector3d q = c + t * d;
          const int b = (a + 1) % 3, e = (a + 2) % 3;
          const double tol = 1e-9;
          if (q[b] < -tol || q[b] > size[b] + tol || q[e] < -tol || q[e] > size[e] + tol) continue;
          best = t;
          if (a == 2 && side == 0) {
            *albedo = static_cast<float>(p.surface);
          } else if (a == 2) {
            *albedo = static_cast<float>(p.floor * (1.0 + p.texture_contrast * tex(q.x(), q.y())));
          } else {
            const double along = (a == 0) ? q.y() : q.x() + 7.31;  // decorrelate walls
            *albedo = static_cast<float>(p.wall * (1.0 + p.texture_contrast * tex(along + 3.0 * side, q.z() + 1.7 * a)));
          }
        }
      }
    } else {
      if (seabed_depth_m > 0 && d.z() > 1e-12 && c.z() < seabed_depth_m) {
        const double t = (seabed_depth_m - c.z()) / d.z();
        const Eigen::Vector3d q = c + t * d;
        best = t;
        *albedo = static_cast<float>(p.seabed * (1.0 + p.texture_contrast * tex(q.x(), q.y())));
      } else if (d.z() < -1e-12 && c.z() > 0) {
        best = -c.z() / d.z();
        *albedo = static_cast<float>(p.surface);
      }
    }
    return std::isfinite(best) ? static_cast<float>(best * dn) : kFarRange;
  }
};

namespace {

// Sutherland-Hodgman clip of a polygon (camera frame) to z >= kNearPlaneM.
std::vector<Eigen::Vector3d> clip_near(const std::vector<Eigen::Vector3d>& poly) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d& a = poly[i];
    const Eigen::Vector3d& b = poly[(i + 1) % poly.size()];
    const bool ina = a.z() >= kNearPlaneM, inb = b.z() >= kNearPlaneM;
    if (ina) out.push_back(a);
    if (ina != inb) {
      const double t = (kNearPlaneM - a.z()) / (b.z() - a.z());
      out.push_back(a + t * (b - a));
    }
  }
  return out;
}

}  // namespace

CameraRenderer::CameraRenderer(const WorldSpec& world, vision::CameraModel camera, CameraSimParams params)
    : camera_(std::move(camera)), params_(std::move(params)), impl_(std::make_unique<Impl>()) {
  validate(params_);
  Impl& m = *impl_;
  const auto& K = camera_.intrinsics();
  m.W = K.width_px;
  m.H = K.height_px;
  const int W = m.W, H = m.H;

  // Rays at pixel centres and corners, from one batch undistortion each.
  {
    std::vector<Eigen::Vector2d> px;
    px.reserve(static_cast<std::size_t>(W + 1) * (H + 1));
    for (int j = 0; j <= H; ++j)
      for (int i = 0; i <= W; ++i) px.emplace_back(i - 0.5, j - 0.5);
    const auto ideal = camera_.undistort_px(px);
    m.kx.resize(ideal.size());
    m.ky.resize(ideal.size());
    m.xn_min = m.yn_min = std::numeric_limits<double>::infinity();
    m.xn_max = m.yn_max = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < ideal.size(); ++i) {
      const double x = (ideal[i].x() - K.cx) / K.fx, y = (ideal[i].y() - K.cy) / K.fy;
      if (!std::isfinite(x) || !std::isfinite(y)) throw std::invalid_argument("camera model: undistortion failed");
      m.kx[i] = static_cast<float>(x);
      m.ky[i] = static_cast<float>(y);
      m.xn_min = std::min(m.xn_min, x);
      m.xn_max = std::max(m.xn_max, x);
      m.yn_min = std::min(m.yn_min, y);
      m.yn_max = std::max(m.yn_max, y);
    }
    px.clear();
    for (int j = 0; j < H; ++j)
      for (int i = 0; i < W; ++i) px.emplace_back(i, j);
    const auto centre = camera_.undistort_px(px);
    const std::size_t n = centre.size();
    m.cx.resize(n);
    m.cy.resize(n);
    m.cnorm.resize(n);
    m.lamp_ang.resize(n);
    m.gain.create(H, W, CV_32F);
    const double sig = deg_to_rad(params_.lamp_beam_sigma_deg);
    for (std::size_t i = 0; i < n; ++i) {
      const double x = (centre[i].x() - K.cx) / K.fx, y = (centre[i].y() - K.cy) / K.fy;
      m.cx[i] = static_cast<float>(x);
      m.cy[i] = static_cast<float>(y);
      const double norm = std::sqrt(1 + x * x + y * y);
      m.cnorm[i] = static_cast<float>(norm);
      const double theta = std::acos(1.0 / norm);
      m.lamp_ang[i] = static_cast<float>(std::exp(-0.5 * theta * theta / (sig * sig)));
      m.gain.ptr<float>()[i] =
          static_cast<float>(params_.white_level_dn * std::pow(1.0 / norm, params_.vignetting_exponent));
    }
    // Coarse grid at the positions cv::resize(INTER_LINEAR) maps its source samples to.
    m.cw = (W + kCoarse - 1) / kCoarse;
    m.ch = (H + kCoarse - 1) / kCoarse;
    px.clear();
    for (int j = 0; j < m.ch; ++j)
      for (int i = 0; i < m.cw; ++i)
        px.emplace_back((i + 0.5) * W / m.cw - 0.5, (j + 0.5) * H / m.ch - 0.5);
    const auto coarse = camera_.undistort_px(px);
    m.bx.resize(coarse.size());
    m.by.resize(coarse.size());
    m.blamp.resize(coarse.size());
    for (std::size_t i = 0; i < coarse.size(); ++i) {
      const double x = (coarse[i].x() - K.cx) / K.fx, y = (coarse[i].y() - K.cy) / K.fy;
      m.bx[i] = static_cast<float>(x);
      m.by[i] = static_cast<float>(y);
      const double theta = std::atan(std::sqrt(x * x + y * y));
      m.blamp[i] = static_cast<float>(std::exp(-0.5 * theta * theta / (sig * sig)));
    }
  }

  // Optics lookup tables over range.
  {
    const double c = params_.attenuation_per_m;
    m.lut_scale = static_cast<float>(kLutSize / kLutMaxRangeM);
    m.lut.resize(static_cast<std::size_t>(kLutSize) * Impl::kLutStride);
    for (int i = 0; i < kLutSize; ++i) {
      const double r = (i + 0.5) / m.lut_scale;
      const double T = std::exp(-c * r);
      const double rr = std::max(r, params_.lamp_min_range_m);
      float* e = &m.lut[static_cast<std::size_t>(i) * Impl::kLutStride];
      e[0] = static_cast<float>(params_.ambient * T);
      e[1] = static_cast<float>(params_.lamp_power * T * T / (rr * rr));
      e[2] = static_cast<float>(params_.backscatter * (1.0 - T));
      e[3] = static_cast<float>(1.0 - std::exp(-params_.forward_scatter_per_m * r));
    }
    m.far_backscatter = c > 0 ? static_cast<float>(params_.backscatter) : 0.0f;
    m.far_scatter_w = params_.forward_scatter_per_m > 0 ? 1.0f : 0.0f;
    m.forward_scatter = params_.forward_scatter_sigma_px > 0 && params_.forward_scatter_per_m > 0;
  }

  // Anti-aliasing samples: a rank-1 lattice (x = (k + 0.5) / n, y = frac((k g + 0.5) / n)); every
  // sample has its own column and row, so even axis-aligned edges resolve to 1/n of a pixel.
  {
    const int n = params_.antialias_samples;
    int g = std::max(1, static_cast<int>(std::lround(n / 1.6180339887)));
    while (std::gcd(g, n) != 1) ++g;
    for (int k = 0; k < n; ++k) {
      const float ox = (k + 0.5f) / n;
      const float oy = n == 1 ? 0.5f : ((k * g) % n + 0.5f) / n;
      m.aa_weights[0].push_back((1 - ox) * (1 - oy));
      m.aa_weights[1].push_back(ox * (1 - oy));
      m.aa_weights[2].push_back((1 - ox) * oy);
      m.aa_weights[3].push_back(ox * oy);
    }
  }

  // Tags: the family's images, cell by cell.
  {
    const Family f = family_functions(params_.tag_family);
    m.family = f.create();
    m.family_destroy = f.destroy;
    m.tag_total = m.family->total_width;
    const double cells_per_size = static_cast<double>(m.family->total_width) / m.family->width_at_border;
    for (const auto& t : world.tags) {
      if (t.id < 0 || static_cast<std::uint32_t>(t.id) >= m.family->ncodes) {
        throw std::invalid_argument("world tag id " + std::to_string(t.id) + " is not in " + params_.tag_family);
      }
      if (!(t.size_m > 0) || !std::isfinite(t.size_m)) throw std::invalid_argument("world tag size must be positive");
      image_u8_t* img = apriltag_to_image(m.family, t.id);
      m.tag_cell_mask = static_cast<int>(std::bit_ceil(static_cast<unsigned>(m.tag_total * m.tag_total))) - 1;
      std::vector<float> cells(static_cast<std::size_t>(m.tag_cell_mask) + 1, 0.0f);
      for (int r = 0; r < m.tag_total; ++r)
        for (int c = 0; c < m.tag_total; ++c) cells[r * m.tag_total + c] = img->buf[r * img->stride + c] > 127 ? 1.0f : 0.0f;
      image_u8_destroy(img);
      m.tag_cells.push_back(std::move(cells));
      Primitive p;
      p.is_tag = true;
      p.tag = static_cast<int>(m.tag_cells.size()) - 1;
      p.O_W = t.X_WT.translation();
      p.es_W = t.X_WT.linear().col(0);
      p.et_W = t.X_WT.linear().col(1);
      p.n_W = t.X_WT.linear().col(2);
      const double h = 0.5 * t.size_m * cells_per_size;
      p.s0 = -h;
      p.s1 = h;
      p.t0 = -h;
      p.t1 = h;
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d c = tag_corner_in_tag(i, 2 * h);
        p.corners_W[i] = t.X_WT * c;
      }
      m.prims.push_back(p);
    }
  }

  // Net panels: one per polygon edge, s along the edge, t down from the top depth.
  const auto& net = world.net;
  if (net.polygon_W_m.size() >= 2 && net.bottom_depth_m > net.top_depth_m) {
    const std::size_t n = net.polygon_W_m.size();
    const std::size_t edges = n == 2 ? 1 : n;
    for (std::size_t i = 0; i < edges; ++i) {
      const Eigen::Vector2d a = net.polygon_W_m[i], b = net.polygon_W_m[(i + 1) % n];
      const double len = (b - a).norm();
      if (len < 1e-9) continue;
      Primitive p;
      p.O_W = Eigen::Vector3d(a.x(), a.y(), net.top_depth_m);
      p.es_W = Eigen::Vector3d((b - a).x() / len, (b - a).y() / len, 0);
      p.et_W = Eigen::Vector3d::UnitZ();
      p.n_W = p.es_W.cross(p.et_W);
      p.s1 = len;
      p.t1 = net.bottom_depth_m - net.top_depth_m;
      p.corners_W = {p.O_W, p.O_W + len * p.es_W, p.O_W + len * p.es_W + p.t1 * p.et_W, p.O_W + p.t1 * p.et_W};
      m.prims.push_back(p);
    }
  }
  m.mesh_m = static_cast<float>(world.net_appearance.mesh_size_m);
  m.twine_m = static_cast<float>(std::min(world.net_appearance.twine_diameter_m, world.net_appearance.mesh_size_m));
  m.net_albedo = static_cast<float>(world.net_appearance.reflectance);
  if (!(m.mesh_m > 0) || !(m.twine_m >= 0) || !(m.net_albedo >= 0)) {
    throw std::invalid_argument("world net appearance: mesh size must be positive, twine and reflectance >= 0");
  }

  m.tank = world.tank;
  m.seabed_depth_m = world.seabed_depth_m;

  // Wall/floor texture: two octaves of blurred noise on a wrapping tile, fixed by the scenario seed.
  {
    cv::RNG rng(static_cast<std::uint64_t>(params_.seed) * 7919u + 17u);
    cv::Mat acc = cv::Mat::zeros(kTextureSize, kTextureSize, CV_32F);
    for (const double sigma : {1.5, 6.0}) {
      cv::Mat white(kTextureSize, kTextureSize, CV_32F);
      rng.fill(white, cv::RNG::NORMAL, 0.0, 1.0);
      const int pad = static_cast<int>(std::ceil(4 * sigma));
      cv::Mat padded, blurred;
      cv::copyMakeBorder(white, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
      cv::GaussianBlur(padded, blurred, cv::Size(), sigma);
      cv::Mat core = blurred(cv::Rect(pad, pad, kTextureSize, kTextureSize));
      cv::Scalar mean, sd;
      cv::meanStdDev(core, mean, sd);
      acc += (core - mean[0]) / std::max(sd[0], 1e-12);
    }
    // Scale to about unit amplitude and keep reflectances in range.
    acc *= 0.35;
    cv::min(acc, 1.0, acc);
    cv::max(acc, -1.0, acc);
    m.texture = acc;
  }

  // Sensor noise: every pixel draws its own normal from a counter-based hash of (frame key, pixel
  // index) through a piecewise-linear inverse CDF (see sensor_row). Inside the table's range the knots
  // are exact quantiles (found from std::erfc by bisection); the two end cells hold the tails beyond
  // +-3.49 sigma (probability 1/4096 each) with their exact conditional mean, so the draws are bounded
  // at +-3.9 sigma. The knots are scaled so that the variance is exactly 1.
  m.noisy = params_.gain_e_per_dn > 0 || params_.read_noise_dn > 0;
  if (m.noisy) {
    const auto quantile = [](double u) {
      double lo = -10, hi = 10;
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (0.5 * std::erfc(-mid / std::sqrt(2.0)) < u) {
          lo = mid;
        } else {
          hi = mid;
        }
      }
      return 0.5 * (lo + hi);
    };
    std::vector<double> knot(kNormalCells + 1);
    for (int i = 1; i < kNormalCells / 2; ++i) {
      knot[i] = quantile(static_cast<double>(i) / kNormalCells);
      knot[kNormalCells - i] = -knot[i];
    }
    knot[kNormalCells / 2] = 0;
    // Tail cell [knot0, knot1] holds the mass below knot1; its mean, (knot0 + knot1) / 2, is set to the
    // normal's conditional mean there, -N phi(knot1).
    const double phi1 = std::exp(-0.5 * knot[1] * knot[1]) / std::sqrt(2 * kPi);
    knot[0] = -2.0 * kNormalCells * phi1 - knot[1];
    knot[kNormalCells] = -knot[0];
    double var = 0;  // of the piecewise-uniform density: each cell has mass 1/N, uniform on [a, b]
    for (int i = 0; i < kNormalCells; ++i) {
      const double a = knot[i], b = knot[i + 1];
      var += (a * a + a * b + b * b) / 3.0;
    }
    var /= kNormalCells;
    m.normal_knots.resize(knot.size());
    for (std::size_t i = 0; i < knot.size(); ++i) m.normal_knots[i] = static_cast<float>(knot[i] / std::sqrt(var));
    m.noise_key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(params_.seed)) * 0xD1B54A32D192ED03ULL) ^
                  0xA5A5A5A5ULL;
    m.inv_gain = params_.gain_e_per_dn > 0 ? static_cast<float>(1.0 / params_.gain_e_per_dn) : 0.0f;
    m.read_var = static_cast<float>(params_.read_noise_dn * params_.read_noise_dn);
  }
}

CameraRenderer::~CameraRenderer() = default;
CameraRenderer::CameraRenderer(CameraRenderer&&) noexcept = default;
CameraRenderer& CameraRenderer::operator=(CameraRenderer&&) noexcept = default;

namespace {

// The kernels below are written branch-free over plain float arrays so that the compiler vectorises
// them (SSE2 is enough): the net covers the whole frame in the closed loop, so they run for every
// pixel. On x86-64 GCC also builds an AVX2 clone of each, picked at load time; AVX2 without FMA does
// the same IEEE operations on wider registers, so both give the same bytes.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define NETPEN_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define NETPEN_VECTOR_CLONES
#endif

// Plane coordinates at one row of n pixel-corner rays (x, y, 1): u = hu.d / hn.d, t = hv.d / hn.d,
// and ok = 1 where the ray meets the plane in front of the camera (den * k > 0), else 0. Where it
// does not, u = t = 0; elsewhere they are clamped to +-limit so later float-to-int conversions stay
// defined (limit is far outside every primitive, so no drawn pixel changes). Returns how many of the
// corners are not strictly inside the extent (0, s1) x (0, t1) in front of the camera (for the net's
// interior rows; the tags ignore it).
NETPEN_VECTOR_CLONES int plane_coords_row(const View& v, const float* __restrict kx, const float* __restrict ky, int n,
                                          float limit, float s1, float t1, float* __restrict u, float* __restrict t,
                                          float* __restrict ok) {
  const float a0 = v.hu[0], a1 = v.hu[1], a2 = v.hu[2];
  const float b0 = v.hv[0], b1 = v.hv[1], b2 = v.hv[2];
  const float n0 = v.hn[0], n1 = v.hn[1], n2 = v.hn[2], k = v.k;
  int outside = 0;  // an integer sum so that the test vectorises
  for (int i = 0; i < n; ++i) {
    const float x = kx[i], y = ky[i];
    const float den = n0 * x + n1 * y + n2;
    const float inv = 1.0f / den;
    const float uu = std::min(std::max((a0 * x + a1 * y + a2) * inv, -limit), limit);
    const float tt = std::min(std::max((b0 * x + b1 * y + b2) * inv, -limit), limit);
    const bool good = den * k > 0;
    const float us = good ? uu : 0.0f, ts = good ? tt : 0.0f;
    u[i] = us;
    t[i] = ts;
    ok[i] = good ? 1.0f : 0.0f;
    const bool in = good & (us > 0) & (us < s1) & (ts > 0) & (ts < t1);
    outside += in ? 0 : 1;
  }
  return outside;
}

// Fraction of [a, b] inside [lo, hi]; inv_d = 1 / (b - a). A point when b - a is below 1e-9; exactly 1
// when [a, b] lies inside.
inline float clamp_extent(float lo, float hi, float a, float b, float inv_d) {
  const float c = std::min(b, hi) - std::max(a, lo);
  const float r = c > 0 ? c * inv_d : 0.0f;
  const bool in_lo = a >= lo, in_hi = b <= hi;
  const float point = (in_lo & (a <= hi)) ? 1.0f : 0.0f;  // & not &&: no branch
  return b - a < 1e-9f ? point : ((in_lo & in_hi) ? 1.0f : r);
}

// Fraction of [a, b] covered by twine bands [0, w) repeating every p (inv_p = 1 / p; inv_d =
// 1 / (b - a)): the box filter of the mesh over a pixel footprint, in closed form (the integral of the
// band indicator, differenced). Shifting a into [0, p) first keeps it exact in float far from the
// panel origin. A point sample when b - a is below 1e-6 p.
inline float twine_coverage(float a, float b, float p, float inv_p, float w, float inv_d) {
  const float d = b - a;
  const float n = fast_floor(a * inv_p);
  a -= n * p;
  b -= n * p;
  const float fa = std::min(a, w);
  const float m = fast_floor(b * inv_p);
  const float fb = m * w + std::min(b - m * p, w);
  const float point = (a < w) ? 1.0f : 0.0f;
  return d < 1e-6f * p ? point : (fb - fa) * inv_d;
}

// Range along each of n pixel-centre rays (x, y, 1) (norm = |(x, y, 1)|) to the view's plane and its
// lookup-table bin (bins per metre `scale`, clamped to the last of `bins`), or bin -1 where the plane is
// not in front of the camera.
NETPEN_VECTOR_CLONES void range_row(const View& v, const float* __restrict x, const float* __restrict y, const float* __restrict norm,
               int n, float scale, int bins, float* __restrict r, int* __restrict bin) {
  const float n0 = v.hn[0], n1 = v.hn[1], n2 = v.hn[2], k = v.k, last = static_cast<float>(bins - 1);
  for (int i = 0; i < n; ++i) {
    const float den = n0 * x[i] + n1 * y[i] + n2;
    const float z = k / den;
    const float rr = z * norm[i];
    const bool front = z > 0;
    const float f = front ? std::min(rr * scale, last) : 0.0f;
    r[i] = rr;
    bin[i] = front ? static_cast<int>(f) : -1;
  }
}

struct NetShape {
  float s1, t1;       // panel extent (m)
  float p, inv_p, w;  // mesh period and twine width (m)
};

// net_alpha_row for a row whose every corner lies strictly inside the panel and in front of the
// camera (so s, t > 0 and the outline's coverage is exactly 1): the same values with less work.
NETPEN_VECTOR_CLONES void net_alpha_row_interior(const float* __restrict u0, const float* __restrict t0, const float* __restrict u1,
                            const float* __restrict t1, int n, const NetShape& q, float* __restrict alpha) {
  const float p = q.p, inv_p = q.inv_p, w = q.w, eps = 1e-6f * q.p;
  // twine_coverage with truncation for floor (valid for a, b >= 0).
  const auto cover = [=](float a, float b) {
    const float d = b - a;
    const float inv_d = 1.0f / std::max(d, 1e-30f);
    const float nn = static_cast<float>(static_cast<int>(a * inv_p));
    a -= nn * p;
    b -= nn * p;
    const float fa = std::min(a, w);
    const float m = static_cast<float>(static_cast<int>(b * inv_p));
    const float fb = m * w + std::min(b - m * p, w);
    const float point = (a < w) ? 1.0f : 0.0f;
    return d < eps ? point : (fb - fa) * inv_d;
  };
  for (int i = 0; i < n; ++i) {
    const float smin = std::min(std::min(u0[i], u0[i + 1]), std::min(u1[i], u1[i + 1]));
    const float smax = std::max(std::max(u0[i], u0[i + 1]), std::max(u1[i], u1[i + 1]));
    const float tmin = std::min(std::min(t0[i], t0[i + 1]), std::min(t1[i], t1[i + 1]));
    const float tmax = std::max(std::max(t0[i], t0[i + 1]), std::max(t1[i], t1[i + 1]));
    const float cs = cover(smin, smax);
    const float ct = cover(tmin, tmax);
    alpha[i] = 1 - (1 - cs) * (1 - ct);
  }
}

// The net's coverage of the n pixels of one row, from the plane coordinates at the pixel corners of
// the rows above (u0, t0, ok0) and below (u1, t1, ok1), n + 1 each: the mesh box-filtered over the
// footprint's extent in s and t, times the outline's coverage; 0 where any corner misses the plane.
NETPEN_VECTOR_CLONES void net_alpha_row(const float* __restrict u0, const float* __restrict t0, const float* __restrict ok0,
                   const float* __restrict u1, const float* __restrict t1, const float* __restrict ok1, int n,
                   const NetShape& q, float* __restrict alpha) {
  for (int i = 0; i < n; ++i) {
    const float smin = std::min(std::min(u0[i], u0[i + 1]), std::min(u1[i], u1[i + 1]));
    const float smax = std::max(std::max(u0[i], u0[i + 1]), std::max(u1[i], u1[i + 1]));
    const float tmin = std::min(std::min(t0[i], t0[i + 1]), std::min(t1[i], t1[i + 1]));
    const float tmax = std::max(std::max(t0[i], t0[i + 1]), std::max(t1[i], t1[i + 1]));
    const float ok = ok0[i] * ok0[i + 1] * ok1[i] * ok1[i + 1];
    // One division per axis, shared by the outline and the mesh.
    const float inv_ds = 1.0f / std::max(smax - smin, 1e-30f), inv_dt = 1.0f / std::max(tmax - tmin, 1e-30f);
    const float ext = clamp_extent(0, q.s1, smin, smax, inv_ds) * clamp_extent(0, q.t1, tmin, tmax, inv_dt);
    const float cs = twine_coverage(smin, smax, q.p, q.inv_p, q.w, inv_ds);
    const float ct = twine_coverage(tmin, tmax, q.p, q.inv_p, q.w, inv_dt);
    const float a = ext * (1 - (1 - cs) * (1 - ct));
    const bool inside = (ok > 0.5f) & (smax > 0) & (smin < q.s1) & (tmax > 0) & (tmin < q.t1) & (ext > 0);
    alpha[i] = inside ? a : 0.0f;
  }
}

// One row of a tag's pixels: premultiplied albedo and coverage of each of the n pixels, from the plane
// coordinates (in cells) at the corner rows above (u0, t0, ok0) and below (u1, t1, ok1) and the corner
// rays themselves (x0, y0 above, x1, y1 below; n + 1 each). A pixel whose four corners fall in one
// cell, or in cells of one value, takes that value; a pixel an edge crosses is supersampled at the
// lattice points (branch-free over the samples so that the loop vectorises).
struct TagRow {
  const View* v;
  const float* cells;  // 1 = white, 0 = black; padded to cell_mask + 1 entries
  int nt;                     // cells across
  int cell_mask;
  float white, black, back;
  const float* w[4];  // sample weights of the corners 00, 10, 01, 11
  int samples;
};

NETPEN_VECTOR_CLONES void tag_row(const TagRow& q, const float* __restrict u0, const float* __restrict t0,
                                  const float* __restrict ok0, const float* __restrict u1,
                                  const float* __restrict t1, const float* __restrict ok1,
                                  const float* __restrict x0, const float* __restrict y0,
                                  const float* __restrict x1, const float* __restrict y1, int n,
                                  float* __restrict a_prem, float* __restrict alpha) {
  const View& v = *q.v;
  const float total = static_cast<float>(q.nt);
  const int nt = q.nt;
  const float* __restrict cells = q.cells;
  const float* __restrict w00 = q.w[0];
  const float* __restrict w10 = q.w[1];
  const float* __restrict w01 = q.w[2];
  const float* __restrict w11 = q.w[3];
  const int ns = q.samples, cell_mask = q.cell_mask;
  // Loop invariants in locals, so that GCC sees they do not alias the outputs.
  const float hn0 = v.hn[0], hn1 = v.hn[1], hn2 = v.hn[2], hu0 = v.hu[0], hu1 = v.hu[1], hu2 = v.hu[2];
  const float hv0 = v.hv[0], hv1 = v.hv[1], hv2 = v.hv[2], k = v.k;
  const float inv_n = 1.0f / static_cast<float>(q.samples);
  for (int i = 0; i < n; ++i) {
    a_prem[i] = 0;
    alpha[i] = 0;
    const bool all_ok = ok0[i] > 0 && ok0[i + 1] > 0 && ok1[i] > 0 && ok1[i + 1] > 0;
    if (all_ok) {
      const float umin = std::min(std::min(u0[i], u0[i + 1]), std::min(u1[i], u1[i + 1]));
      const float umax = std::max(std::max(u0[i], u0[i + 1]), std::max(u1[i], u1[i + 1]));
      const float vmin = std::min(std::min(t0[i], t0[i + 1]), std::min(t1[i], t1[i + 1]));
      const float vmax = std::max(std::max(t0[i], t0[i + 1]), std::max(t1[i], t1[i + 1]));
      if (umax < 0 || vmax < 0 || umin >= total || vmin >= total) continue;  // outside the tag
      const bool inside = umin >= 0 && vmin >= 0 && umax < total && vmax < total;
      if (inside && v.front) {
        // Inside the tag: a footprint over cells that all have one value needs no sampling (the cell
        // edges it crosses separate equal bits).
        const int cu0 = static_cast<int>(umin), cu1 = static_cast<int>(umax);
        const int cv0 = static_cast<int>(vmin), cv1 = static_cast<int>(vmax);
        const float a = cells[cv0 * nt + cu0];
        bool uniform;
        if (cu1 - cu0 <= 1 && cv1 - cv0 <= 1) {  // the usual case (cells larger than pixels): no loop
          uniform = (cells[cv0 * nt + cu1] == a) & (cells[cv1 * nt + cu0] == a) & (cells[cv1 * nt + cu1] == a);
        } else {
          uniform = true;
          for (int cv = cv0; cv <= cv1 && uniform; ++cv)
            for (int cu = cu0; cu <= cu1; ++cu) uniform = uniform && cells[cv * nt + cu] == a;
        }
        if (uniform) {
          a_prem[i] = a > 0 ? q.white : q.black;
          alpha[i] = 1;
          continue;
        }
      } else if (inside && fast_floor(umin) == fast_floor(umax) && fast_floor(vmin) == fast_floor(vmax)) {
        a_prem[i] = q.back;  // the back plate
        alpha[i] = 1;
        continue;
      }
    } else if (!(ok0[i] > 0 || ok0[i + 1] > 0 || ok1[i] > 0 || ok1[i + 1] > 0)) {
      continue;
    }
    // An edge crosses this pixel: supersample its rays (bilinear in the four corner rays). Coverage and
    // cell index of each sample go to small arrays in a branch-free loop, then are counted in integers:
    // both loops vectorise (a float sum would not without reassociation, and GCC 12 vectorises neither
    // a lookup indexed straight from float conversions nor float-compare masks that select ints).
    const float x00 = x0[i], x10 = x0[i + 1], x01 = x1[i], x11 = x1[i + 1];
    const float y00 = y0[i], y10 = y0[i + 1], y01 = y1[i], y11 = y1[i + 1];
    float cov_s[kMaxAntialiasSamples];
    int cell_s[kMaxAntialiasSamples];
    for (int s = 0; s < ns; ++s) {
      const float x = w00[s] * x00 + w10[s] * x10 + w01[s] * x01 + w11[s] * x11;
      const float y = w00[s] * y00 + w10[s] * y10 + w01[s] * y01 + w11[s] * y11;
      const float den = hn0 * x + hn1 * y + hn2;
      const float u = (hu0 * x + hu1 * y + hu2) / den;
      const float w = (hv0 * x + hv1 * y + hv2) / den;
      const bool cov = (den * k > 0) & (u >= 0) & (u < total) & (w >= 0) & (w < total);
      // Clamped before the conversion so that rays off the tag stay defined.
      cell_s[s] = static_cast<int>(cov ? w : 0.0f) * nt + static_cast<int>(cov ? u : 0.0f);
      cov_s[s] = cov ? 1.0f : 0.0f;
    }
    // The mask is a no-op (the table is padded to a power of two); it bounds the index, which GCC
    // needs to vectorise the lookup.
    int hits_i = 0, whites_i = 0;
    for (int s = 0; s < ns; ++s) {
      hits_i += static_cast<int>(cov_s[s]);
      whites_i += static_cast<int>(cov_s[s] * cells[cell_s[s] & cell_mask]);
    }
    const float hits = static_cast<float>(hits_i), whites = static_cast<float>(whites_i);
    const float albedo_sum = v.front ? whites * q.white + (hits - whites) * q.black : hits * q.back;
    a_prem[i] = albedo_sum * inv_n;
    alpha[i] = hits * inv_n;
  }
}

// Background rays from a camera strictly inside the tank: every ray leaves through exactly one face,
// the nearest of the three it heads for (a slab exit), so the per-face bounds tests of
// Impl::cast_background are not needed. Rays d = R (x, y, 1) in world NED from c; the tank spans
// [0, size] on each axis. Out: range along the ray, the face (axis 0..2, x2, +1 for the far side), and
// the hit point.
struct SlabIn {
  float R[9], c[3], size[3];
};

NETPEN_VECTOR_CLONES void tank_exit_row(const SlabIn& q, const float* __restrict x, const float* __restrict y, int n,
                                        float* __restrict range, float* __restrict face, float* __restrict hx,
                                        float* __restrict hy, float* __restrict hz) {
  const float inf = std::numeric_limits<float>::infinity();
  // Loop invariants in locals, so that GCC sees they do not alias the outputs.
  const float R0 = q.R[0], R1 = q.R[1], R2 = q.R[2], R3 = q.R[3], R4 = q.R[4], R5 = q.R[5], R6 = q.R[6],
              R7 = q.R[7], R8 = q.R[8];
  const float c0 = q.c[0], c1 = q.c[1], c2 = q.c[2], L0 = q.size[0], L1 = q.size[1], L2 = q.size[2];
  for (int i = 0; i < n; ++i) {
    const float d0 = R0 * x[i] + R1 * y[i] + R2;
    const float d1 = R3 * x[i] + R4 * y[i] + R5;
    const float d2 = R6 * x[i] + R7 * y[i] + R8;
    const float t0 = std::abs(d0) < 1e-12f ? inf : ((d0 > 0 ? L0 : 0.0f) - c0) / d0;
    const float t1 = std::abs(d1) < 1e-12f ? inf : ((d1 > 0 ? L1 : 0.0f) - c1) / d1;
    const float t2 = std::abs(d2) < 1e-12f ? inf : ((d2 > 0 ? L2 : 0.0f) - c2) / d2;
    // The first of equal minima wins, as in cast_background's face order.
    const bool a0 = (t0 <= t1) & (t0 <= t2), a1 = !a0 & (t1 <= t2);
    const float t = a0 ? t0 : (a1 ? t1 : t2);
    const float dd = a0 ? d0 : (a1 ? d1 : d2);
    face[i] = (a0 ? 0.0f : (a1 ? 2.0f : 4.0f)) + (dd > 0 ? 1.0f : 0.0f);  // float: see composite_row
    range[i] = t * std::sqrt(d0 * d0 + d1 * d1 + d2 * d2);
    hx[i] = c0 + t * d0;
    hy[i] = c1 + t * d1;
    hz[i] = c2 + t * d2;
  }
}

// Composites one row of a primitive over the frame: rad = prem G + alpha B + (1 - alpha) rad, with the
// lamp/ambient gain G and the veiling light B of each pixel's range bin (likewise the scatter weight
// when `wgt` is set, in the same pass). Branch-free: an uncovered pixel (alpha = 0, or bin -1: plane behind the camera)
// is left exactly as it was. Returns whether any pixel was covered.
template <bool kWeights>
inline bool composite_row_impl(const float* __restrict prem, const float* __restrict alpha,
                               const float* __restrict range, const int* __restrict bin,
                               const float* __restrict lamp_ang, const float* __restrict lut, int n,
                               float* __restrict rad, float* __restrict wgt) {
  // `range > 0` is range_row's `bin >= 0` (the plane is in front), tested in float: GCC 12 does not
  // vectorise a mask combined from float and int comparisons. The index mask is a no-op on valid bins;
  // it bounds the index, which GCC needs to vectorise the lookup.
  float covered = 0;
  for (int i = 0; i < n; ++i) {
    const float al = alpha[i], pr = prem[i];
    const bool ok = (al > 0) & (range[i] > 0);
    const float a = ok ? al : 0.0f, pa = ok ? pr : 0.0f;
    const int e = 4 * (bin[i] & (kLutSize - 1));
    const float G = lut[e] + lut[e + 1] * lamp_ang[i];
    rad[i] = pa * G + a * lut[e + 2] + (1 - a) * rad[i];
    if constexpr (kWeights) wgt[i] = a * lut[e + 3] + (1 - a) * wgt[i];
    covered += a;
  }
  return covered > 0;
}

NETPEN_VECTOR_CLONES bool composite_row_rad(const float* __restrict prem, const float* __restrict alpha,
                                            const float* __restrict range, const int* __restrict bin,
                                            const float* __restrict lamp_ang, const float* __restrict lut, int n,
                                            float* __restrict rad) {
  return composite_row_impl<false>(prem, alpha, range, bin, lamp_ang, lut, n, rad, nullptr);
}

NETPEN_VECTOR_CLONES bool composite_row_rad_wgt(const float* __restrict prem, const float* __restrict alpha,
                                                const float* __restrict range, const int* __restrict bin,
                                                const float* __restrict lamp_ang, const float* __restrict lut,
                                                int n, float* __restrict rad, float* __restrict wgt) {
  return composite_row_impl<true>(prem, alpha, range, bin, lamp_ang, lut, n, rad, wgt);
}

inline bool composite_row(const float* prem, const float* alpha, const float* range, const int* bin,
                          const float* lamp_ang, const float* lut, int n, float* rad, float* wgt) {
  return wgt ? composite_row_rad_wgt(prem, alpha, range, bin, lamp_ang, lut, n, rad, wgt)
             : composite_row_rad(prem, alpha, range, bin, lamp_ang, lut, n, rad);
}

// Sensor output without noise: DN = radiance x gain, rounded and clamped to 8 bits.
NETPEN_VECTOR_CLONES void sensor_row_clean(const float* __restrict r, const float* __restrict g, int n,
                                           std::uint8_t* __restrict out) {
  for (int i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(std::min(std::max(r[i] * g[i] + 0.5f, 0.0f), 255.0f));
}

struct NoiseKey {
  std::uint32_t k1, k2;
};

// Chris Wellons' lowbias32: a bijective 32-bit integer hash with low bias (32-bit multiplies only, so
// it vectorises with SSE2/AVX2).
inline std::uint32_t mix32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

// Sensor output of n pixels: DN = radiance x gain, plus shot + read noise, rounded and clamped to 8
// bits. Pixel `first + i`'s standard normal comes from hashing its index with the frame key (two
// keyed rounds, so frames are independent draws, not shifted copies of one another) and mapping the
// top 12 bits to a cell of the inverse CDF, the low 20 bits to a position in it.
NETPEN_VECTOR_CLONES void sensor_row_noisy(const float* __restrict r, const float* __restrict g, int n,
                                           std::uint32_t first, NoiseKey key, const float* __restrict knots,
                                           float inv_gain, float read_var, std::uint8_t* __restrict out) {
  for (int i = 0; i < n; ++i) {
    float v = r[i] * g[i];
    // The DN the shot noise is computed from, clamped before the conversion (branch-free).
    const float q = static_cast<float>(static_cast<int>(std::min(std::max(v, 0.0f), 255.0f)));
    const float sigma = std::sqrt(q * inv_gain + read_var);
    const std::uint32_t h = mix32(mix32((first + static_cast<std::uint32_t>(i)) ^ key.k1) + key.k2);
    const int cell = static_cast<int>(h >> (32 - kNormalCellsLog2));
    const float f = static_cast<float>(static_cast<int>(h & ((1u << (32 - kNormalCellsLog2)) - 1))) *
                    (1.0f / static_cast<float>(1u << (32 - kNormalCellsLog2)));
    const float a = knots[cell], b = knots[cell + 1];
    v += sigma * (a + f * (b - a)) + 0.5f;
    out[i] = static_cast<std::uint8_t>(std::min(std::max(v, 0.0f), 255.0f));
  }
}

}  // namespace

void CameraRenderer::render_scene(const Pose3& X_WC, SceneBuffers* out) const {
  if (!X_WC.matrix().allFinite()) throw std::invalid_argument("CameraRenderer: non-finite camera pose");
  const Impl& m = *impl_;
  const int W = m.W, H = m.H;
  const auto& p = params_;
  const Pose3 X_CW = X_WC.inverse();
  const Eigen::Matrix3d R_WC = X_WC.linear();
  const Eigen::Vector3d c_W = X_WC.translation();

  out->primitives_drawn = 0;
  // --- background on the coarse grid, upsampled ---
  {
    cv::Mat crad(m.ch, m.cw, CV_32F), cwgt(m.ch, m.cw, CV_32F);
    float* cr = crad.ptr<float>();
    float* cg = cwgt.ptr<float>();
    constexpr double kInsideM = 1e-4;
    const bool inside = m.tank && c_W.x() > kInsideM && c_W.x() < m.tank->length_m - kInsideM &&
                        c_W.y() > kInsideM && c_W.y() < m.tank->width_m - kInsideM && c_W.z() > kInsideM &&
                        c_W.z() < m.tank->depth_m - kInsideM;
    if (inside) {
      // In float, a grid row at a time: the slab exit vectorised, then the face's albedo and shading.
      SlabIn q;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) q.R[3 * r + c] = static_cast<float>(R_WC(r, c));
        q.c[r] = static_cast<float>(c_W[r]);
      }
      q.size[0] = static_cast<float>(m.tank->length_m);
      q.size[1] = static_cast<float>(m.tank->width_m);
      q.size[2] = static_cast<float>(m.tank->depth_m);
      const float wall = static_cast<float>(p.wall), floor = static_cast<float>(p.floor);
      const float surface = static_cast<float>(p.surface), contrast = static_cast<float>(p.texture_contrast);
      std::vector<float> range(m.cw), hx(m.cw), hy(m.cw), hz(m.cw);
      std::vector<float> face(m.cw);
      for (int j = 0; j < m.ch; ++j) {
        const std::size_t at = static_cast<std::size_t>(j) * m.cw;
        tank_exit_row(q, &m.bx[at], &m.by[at], m.cw, range.data(), face.data(), hx.data(), hy.data(), hz.data());
        for (int i = 0; i < m.cw; ++i) {
          float albedo;
          const int f = static_cast<int>(face[i]);
          switch (f) {
            case 4:  // the surface, from below
              albedo = surface;
              break;
            case 5:
              albedo = floor * (1.0f + contrast * m.tex_f(hx[i], hy[i]));
              break;
            default: {  // walls; the offsets decorrelate their textures
              const int a = f >> 1, side = f & 1;
              const float along = a == 0 ? hy[i] : hx[i] + 7.31f;
              albedo = wall * (1.0f + contrast * m.tex_f(along + 3.0f * side, hz[i] + 1.7f * a));
            }
          }
          m.shade(albedo, range[i], m.blamp[at + i], &cr[at + i], &cg[at + i]);
        }
      }
    } else {
      for (std::size_t i = 0; i < m.bx.size(); ++i) {
        const Eigen::Vector3d d = R_WC * Eigen::Vector3d(m.bx[i], m.by[i], 1.0);
        float albedo = 0;
        const float r = m.cast_background(p, c_W, d, &albedo);
        m.shade(albedo, r, m.blamp[i], &cr[i], &cg[i]);
      }
    }
    cv::resize(crad, out->radiance, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
    if (m.forward_scatter) {
      cv::resize(cwgt, out->scatter_weight, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
    } else {
      out->scatter_weight.release();
    }
    const std::size_t ci = static_cast<std::size_t>(H / 2) * W + W / 2;
    float albedo = 0;
    out->centre_range_m = m.cast_background(p, c_W, R_WC * Eigen::Vector3d(m.cx[ci], m.cy[ci], 1.0), &albedo);
  }
  float* rad = out->radiance.ptr<float>();
  float* wgt = m.forward_scatter ? out->scatter_weight.ptr<float>() : nullptr;

  // --- per-frame views of the primitives ---
  std::vector<View> views;
  std::vector<Eigen::Vector3d> bound_pts;
  std::vector<std::pair<std::size_t, std::size_t>> bound_ranges;  // into bound_pts, per view
  const bool distorted = camera_.intrinsics().model != vision::DistortionModel::kNone &&
                         std::any_of(camera_.intrinsics().distortion.begin(), camera_.intrinsics().distortion.end(),
                                     [](double v) { return v != 0.0; });
  const auto& K = camera_.intrinsics();
  for (const auto& prim : m.prims) {
    View v;
    v.prim = &prim;
    const Eigen::Vector3d O = X_CW * prim.O_W;
    const Eigen::Vector3d a = X_CW.linear() * prim.es_W;
    const Eigen::Vector3d b = X_CW.linear() * prim.et_W;
    const Eigen::Vector3d n = X_CW.linear() * prim.n_W;
    const double k = n.dot(O);
    if (std::abs(k) < 1e-9) continue;  // edge-on
    v.front = k < 0;
    std::vector<Eigen::Vector3d> poly;
    for (const auto& c : prim.corners_W) poly.push_back(X_CW * c);
    v.poly_C = clip_near(poly);
    if (v.poly_C.size() < 3) continue;
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& q : v.poly_C) {
      xmin = std::min(xmin, q.x() / q.z());
      xmax = std::max(xmax, q.x() / q.z());
      ymin = std::min(ymin, q.y() / q.z());
      ymax = std::max(ymax, q.y() / q.z());
      centroid += q;
    }
    v.distance = (centroid / static_cast<double>(v.poly_C.size())).norm();
    const double mx = 0.02 * (m.xn_max - m.xn_min), my = 0.02 * (m.yn_max - m.yn_min);
    xmin = std::max(xmin, m.xn_min - mx);
    xmax = std::min(xmax, m.xn_max + mx);
    ymin = std::max(ymin, m.yn_min - my);
    ymax = std::min(ymax, m.yn_max + my);
    if (xmin > xmax || ymin > ymax) continue;
    // Homography rows: s = (k a - (a.O) n).d / n.d, likewise t; tags are expressed in cells from the
    // top-left of the tag image, nets in metres.
    Eigen::Vector3d hs = k * a - a.dot(O) * n;
    Eigen::Vector3d ht = k * b - b.dot(O) * n;
    Eigen::Vector3d hu = hs, hv = ht;
    if (prim.is_tag) {
      const double cell = (prim.s1 - prim.s0) / m.tag_total;
      hu = (hs - prim.s0 * n) / cell;  // (s - s0) / cell
      hv = (prim.t1 * n - ht) / cell;  // (t1 - t) / cell
    }
    for (int i = 0; i < 3; ++i) {
      v.hu[i] = static_cast<float>(hu[i]);
      v.hv[i] = static_cast<float>(hv[i]);
      v.hn[i] = static_cast<float>(n[i]);
    }
    v.k = static_cast<float>(k);
    if (!distorted) {
      v.x0 = static_cast<int>(std::floor(K.fx * xmin + K.cx)) - 1;
      v.x1 = static_cast<int>(std::ceil(K.fx * xmax + K.cx)) + 1;
      v.y0 = static_cast<int>(std::floor(K.fy * ymin + K.cy)) - 1;
      v.y1 = static_cast<int>(std::ceil(K.fy * ymax + K.cy)) + 1;
    } else {
      const std::size_t start = bound_pts.size();
      constexpr int kPerSide = 12;
      for (int i = 0; i <= kPerSide; ++i) {
        const double f = static_cast<double>(i) / kPerSide;
        const double x = xmin + f * (xmax - xmin), y = ymin + f * (ymax - ymin);
        bound_pts.emplace_back(x, ymin, 1.0);
        bound_pts.emplace_back(x, ymax, 1.0);
        bound_pts.emplace_back(xmin, y, 1.0);
        bound_pts.emplace_back(xmax, y, 1.0);
      }
      bound_ranges.emplace_back(start, bound_pts.size());
    }
    views.push_back(std::move(v));
  }
  if (distorted && !views.empty()) {
    std::vector<Eigen::Vector2d> px;
    camera_.project(bound_pts, &px);
    for (std::size_t vi = 0; vi < views.size(); ++vi) {
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      bool any_bad = false;
      for (std::size_t i = bound_ranges[vi].first; i < bound_ranges[vi].second; ++i) {
        if (!px[i].allFinite()) {
          any_bad = true;
          continue;
        }
        x0 = std::min(x0, px[i].x());
        x1 = std::max(x1, px[i].x());
        y0 = std::min(y0, px[i].y());
        y1 = std::max(y1, px[i].y());
      }
      View& v = views[vi];
      if (any_bad) {
        v.x0 = 0, v.y0 = 0, v.x1 = W - 1, v.y1 = H - 1;
      } else {
        v.x0 = static_cast<int>(std::floor(x0)) - 2;
        v.x1 = static_cast<int>(std::ceil(x1)) + 2;
        v.y0 = static_cast<int>(std::floor(y0)) - 2;
        v.y1 = static_cast<int>(std::ceil(y1)) + 2;
      }
    }
  }
  for (auto& v : views) {
    v.x0 = std::max(v.x0, 0);
    v.y0 = std::max(v.y0, 0);
    v.x1 = std::min(v.x1, W - 1);
    v.y1 = std::min(v.y1, H - 1);
  }
  std::erase_if(views, [](const View& v) { return v.x0 > v.x1 || v.y0 > v.y1; });

  // --- painter's order: A before B when A lies entirely behind B's plane as the camera sees it ---
  const std::size_t nv = views.size();
  auto behind = [&](const View& a, const View& b) {
    // b's plane in C: n.x = k; the camera (origin) is on the side sign(-k).
    const Eigen::Vector3d n(b.hn[0], b.hn[1], b.hn[2]);
    const double cam_side = -b.k;
    for (const auto& q : a.poly_C) {
      const double s = (n.dot(q) - b.k) * (cam_side > 0 ? 1.0 : -1.0);
      if (s > 1e-6) return false;  // a vertex on the camera's side of b
    }
    return true;
  };
  std::vector<std::vector<std::size_t>> before(nv);  // before[j]: views that must be drawn before j
  std::vector<int> indeg(nv, 0);
  std::vector<std::vector<std::size_t>> after(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    for (std::size_t j = i + 1; j < nv; ++j) {
      const View &a = views[i], &b = views[j];
      // Only overlapping boxes can conflict.
      if (a.x1 < b.x0 || b.x1 < a.x0 || a.y1 < b.y0 || b.y1 < a.y0) continue;
      const bool ab = behind(a, b), ba = behind(b, a);
      std::size_t first = nv, second = nv;
      if (ab && !ba) {
        first = i, second = j;
      } else if (ba && !ab) {
        first = j, second = i;
      } else if (ab && ba) {  // coplanar: tags over the net they are mounted on
        if (a.prim->is_tag != b.prim->is_tag) {
          first = a.prim->is_tag ? j : i;
          second = a.prim->is_tag ? i : j;
        }
      }
      if (first != nv) {
        after[first].push_back(second);
        ++indeg[second];
      }
    }
  }
  std::vector<std::size_t> order;
  std::vector<bool> done(nv, false);
  while (order.size() < nv) {
    // Among the views free to draw, the farthest first; on a cycle, the farthest left.
    std::size_t pick = nv;
    for (std::size_t i = 0; i < nv; ++i) {
      if (done[i] || indeg[i] > 0) continue;
      if (pick == nv || views[i].distance > views[pick].distance) pick = i;
    }
    if (pick == nv) {
      for (std::size_t i = 0; i < nv; ++i)
        if (!done[i] && (pick == nv || views[i].distance > views[pick].distance)) pick = i;
    }
    done[pick] = true;
    order.push_back(pick);
    for (std::size_t j : after[pick]) --indeg[j];
  }

  // --- draw ---
  // Row by row: plane coordinates at the corner rows above and below the pixel row (rows of the
  // (W+1) x (H+1) corner-ray grid), the top one carried over from the previous row.
  const int centre_x = W / 2, centre_y = H / 2;
  std::vector<float> corner_buf(static_cast<std::size_t>(6) * (W + 1));
  std::vector<float> alpha_row(static_cast<std::size_t>(W)), prem_row(static_cast<std::size_t>(W)),
      range_buf(static_cast<std::size_t>(W));
  std::vector<int> bin_buf(static_cast<std::size_t>(W));
  static_assert(Impl::kLutStride == 4);  // composite_row's layout
  const float* lut = m.lut.data();
  for (std::size_t oi : order) {
    const View& v = views[oi];
    const int bw = v.x1 - v.x0 + 1, bh = v.y1 - v.y0 + 1;
    const int gw = bw + 1;
    float* ua = corner_buf.data();
    float* ta = ua + (W + 1);
    float* oka = ta + (W + 1);
    float* ub = oka + (W + 1);
    float* tb = ub + (W + 1);
    float* okb = tb + (W + 1);
    const float limit = v.prim->is_tag ? 1e6f : 1e8f * m.mesh_m;
    const float s1 = static_cast<float>(v.prim->s1), t1 = static_cast<float>(v.prim->t1);
    const auto corner_row = [&](int row, float* u, float* t, float* ok) {
      const std::size_t at = static_cast<std::size_t>(row) * (W + 1) + v.x0;
      return plane_coords_row(v, &m.kx[at], &m.ky[at], gw, limit, s1, t1, u, t, ok);
    };
    bool touched = false;
    // The range along the central ray, for motion blur: the nearest surface that mostly covers it.
    const auto centre_range = [&](int y, const float* alpha) {
      if (y == centre_y && centre_x >= v.x0 && centre_x <= v.x1 && alpha[centre_x - v.x0] > 0.5f &&
          bin_buf[centre_x - v.x0] >= 0) {
        out->centre_range_m = range_buf[centre_x - v.x0];
      }
    };
    int outside_a = corner_row(v.y0, ua, ta, oka);
    if (v.prim->is_tag) {
      const TagRow q{&v, m.tag_cells[v.prim->tag].data(), m.tag_total, m.tag_cell_mask, static_cast<float>(p.tag_white),
                     static_cast<float>(p.tag_black), static_cast<float>(p.tag_back),
                     {m.aa_weights[0].data(), m.aa_weights[1].data(), m.aa_weights[2].data(), m.aa_weights[3].data()},
                     static_cast<int>(m.aa_weights[0].size())};
      float* alpha = alpha_row.data();
      float* a_prem = prem_row.data();
      for (int j = 0; j < bh; ++j) {
        corner_row(v.y0 + j + 1, ub, tb, okb);
        const std::size_t k0 = static_cast<std::size_t>(v.y0 + j) * (W + 1) + v.x0, k1 = k0 + W + 1;
        tag_row(q, ua, ta, oka, ub, tb, okb, &m.kx[k0], &m.ky[k0], &m.kx[k1], &m.ky[k1], bw, a_prem, alpha);
        const int y = v.y0 + j;
        const std::size_t row0 = static_cast<std::size_t>(y) * W + v.x0;
        range_row(v, &m.cx[row0], &m.cy[row0], &m.cnorm[row0], bw, m.lut_scale, kLutSize, range_buf.data(),
                  bin_buf.data());
        touched |= composite_row(a_prem, alpha, range_buf.data(), bin_buf.data(), &m.lamp_ang[row0], lut, bw, rad + row0,
                                 wgt ? wgt + row0 : nullptr);
        centre_range(y, alpha);
        std::swap(ua, ub);
        std::swap(ta, tb);
        std::swap(oka, okb);
      }
    } else {
      const NetShape shape{static_cast<float>(v.prim->s1), static_cast<float>(v.prim->t1), m.mesh_m,
                           1.0f / m.mesh_m, m.twine_m};
      const float alb = m.net_albedo;
      float* alpha = alpha_row.data();
      float* prem = prem_row.data();
      for (int j = 0; j < bh; ++j) {
        const int outside_b = corner_row(v.y0 + j + 1, ub, tb, okb);
        // Rows that the panel's outline and the horizon do not cross take the short kernel.
        const bool interior = outside_a + outside_b == 0;
        outside_a = outside_b;
        if (interior) {
          net_alpha_row_interior(ua, ta, ub, tb, bw, shape, alpha);
        } else {
          net_alpha_row(ua, ta, oka, ub, tb, okb, bw, shape, alpha);
        }
        // Most of a net is open water between the twines (alpha = 0): only covered pixels composite
        // (the same arithmetic as `composite`, with the ranges computed for the row at once).
        const int y = v.y0 + j;
        const std::size_t row0 = static_cast<std::size_t>(y) * W + v.x0;
        range_row(v, &m.cx[row0], &m.cy[row0], &m.cnorm[row0], bw, m.lut_scale, kLutSize, range_buf.data(),
                  bin_buf.data());
        for (int i = 0; i < bw; ++i) prem[i] = alpha[i] * alb;
        touched |= composite_row(prem, alpha, range_buf.data(), bin_buf.data(), &m.lamp_ang[row0], lut, bw, rad + row0,
                                 wgt ? wgt + row0 : nullptr);
        centre_range(y, alpha);
        std::swap(ua, ub);
        std::swap(ta, tb);
        std::swap(oka, okb);
      }
    }
    if (touched) ++out->primitives_drawn;
  }
}

double CameraRenderer::motion_blur_px(const Eigen::Vector3d& v_C, const Eigen::Vector3d& w_C, double range_m) const {
  if (!(params_.exposure_s > 0)) return 0.0;
  const auto& K = camera_.intrinsics();
  const Impl& m = *impl_;
  const std::size_t ci = static_cast<std::size_t>(m.H / 2) * m.W + m.W / 2;
  const double r = std::isfinite(range_m) ? range_m : 1e6;
  const Eigen::Vector3d P = Eigen::Vector3d(m.cx[ci], m.cy[ci], 1.0).normalized() * r;
  // A static point seen from a moving camera: dP/dt = -v - w x P.
  const Eigen::Vector3d Pd = -v_C - w_C.cross(P);
  const double ud = K.fx * (Pd.x() * P.z() - P.x() * Pd.z()) / (P.z() * P.z());
  const double vd = K.fy * (Pd.y() * P.z() - P.y() * Pd.z()) / (P.z() * P.z());
  return std::hypot(ud, vd) * params_.exposure_s;
}

ImageU8 CameraRenderer::apply_sensor(SceneBuffers& scene, const Pose3& /*X_WC*/, const Eigen::Vector3d& v_C,
                                     const Eigen::Vector3d& w_C, std::uint64_t frame_seed) const {
  Impl& m = *impl_;
  const int W = m.W, H = m.H;
  cv::Mat& rad = scene.radiance;
  if (m.forward_scatter && !scene.scatter_weight.empty()) {
    cv::Mat& blurred = m.blur_scratch;
    cv::GaussianBlur(rad, blurred, cv::Size(), params_.forward_scatter_sigma_px, 0, cv::BORDER_REPLICATE);
    float* r = rad.ptr<float>();
    const float* b = blurred.ptr<float>();
    const float* w = scene.scatter_weight.ptr<float>();
    const std::size_t n = static_cast<std::size_t>(W) * H;
    for (std::size_t i = 0; i < n; ++i) r[i] += w[i] * (b[i] - r[i]);
  }
  // Motion blur kernel (the exposure's path, splatted bilinearly), cut to its non-zero box.
  cv::Mat motion;
  cv::Point motion_anchor;
  const double blur_len = motion_blur_px(v_C, w_C, scene.centre_range_m);
  if (blur_len >= 0.5) {
    const auto& K = camera_.intrinsics();
    const std::size_t ci = static_cast<std::size_t>(H / 2) * W + W / 2;
    const double r = std::isfinite(scene.centre_range_m) ? scene.centre_range_m : 1e6;
    const Eigen::Vector3d P = Eigen::Vector3d(m.cx[ci], m.cy[ci], 1.0).normalized() * r;
    const Eigen::Vector3d Pd = -v_C - w_C.cross(P);
    Eigen::Vector2d dir(K.fx * (Pd.x() * P.z() - P.x() * Pd.z()), K.fy * (Pd.y() * P.z() - P.y() * Pd.z()));
    dir.normalize();
    const int half = static_cast<int>(std::ceil(blur_len / 2)) + 1;
    cv::Mat kernel = cv::Mat::zeros(2 * half + 1, 2 * half + 1, CV_32F);
    const int steps = static_cast<int>(std::ceil(4 * blur_len)) + 1;
    for (int s = 0; s < steps; ++s) {
      const double f = (s + 0.5) / steps - 0.5;
      const double x = half + f * blur_len * dir.x(), y = half + f * blur_len * dir.y();
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
      kernel.at<float>(y0, x0) += (1 - ax) * (1 - ay);
      kernel.at<float>(y0, x0 + 1) += ax * (1 - ay);
      kernel.at<float>(y0 + 1, x0) += (1 - ax) * ay;
      kernel.at<float>(y0 + 1, x0 + 1) += ax * ay;
    }
    kernel /= cv::sum(kernel)[0];
    // Short paths leave most of the square kernel zero: filter with its non-zero box only (same sums).
    cv::Mat nz;
    cv::findNonZero(kernel != 0, nz);
    const cv::Rect box = cv::boundingRect(nz);
    motion = kernel(box).clone();
    motion_anchor = cv::Point(half - box.x, half - box.y);
  }
  // Filters write to a kept buffer that is then swapped with the radiance (OpenCV copies the source
  // of an in-place filter first).
  cv::Mat& out = m.filter_scratch;
  const bool defocus = params_.defocus_sigma_px > 0;
  if (defocus && !motion.empty() && (motion.rows == 1 || motion.cols == 1)) {
    // A path along a pixel row or column (sway, heave, pan) is separable like the defocus Gaussian:
    // one separable pass with the Gaussian convolved with the path (the same sums as the two filters
    // in turn, up to float rounding, except within the kernel's reach of the image border, where
    // the border is replicated once instead of twice).
    const double sigma = params_.defocus_sigma_px;
    const int ks = cvRound(sigma * 4 * 2 + 1) | 1;  // cv::GaussianBlur's size for float images
    const cv::Mat g = cv::getGaussianKernel(ks, sigma, CV_64F);
    const cv::Mat path = motion.reshape(1, 1);  // as a row either way
    cv::Mat both(1, ks + path.cols - 1, CV_32F);
    for (int n = 0; n < both.cols; ++n) {
      double c = 0;
      for (int i = std::max(0, n - path.cols + 1); i <= std::min(n, ks - 1); ++i) {
        c += g.at<double>(i) * path.at<float>(n - i);
      }
      both.at<float>(n) = static_cast<float>(c);
    }
    cv::Mat gauss;
    g.convertTo(gauss, CV_32F);
    if (motion.rows == 1) {
      cv::sepFilter2D(rad, out, CV_32F, both, gauss, cv::Point(ks / 2 + motion_anchor.x, ks / 2), 0,
                      cv::BORDER_REPLICATE);
    } else {
      cv::sepFilter2D(rad, out, CV_32F, gauss, both, cv::Point(ks / 2, ks / 2 + motion_anchor.y), 0,
                      cv::BORDER_REPLICATE);
    }
    cv::swap(rad, out);
  } else {
    if (defocus) {
      cv::GaussianBlur(rad, out, cv::Size(), params_.defocus_sigma_px, 0, cv::BORDER_REPLICATE);
      cv::swap(rad, out);
    }
    if (!motion.empty()) {
      cv::filter2D(rad, out, -1, motion, motion_anchor, 0, cv::BORDER_REPLICATE);
      cv::swap(rad, out);
    }
  }
  ImageU8 img;
  img.width = W;
  img.height = H;
  img.pixels.resize(static_cast<std::size_t>(W) * H);
  const float* r = rad.ptr<float>();
  const float* g = m.gain.ptr<float>();
  std::uint8_t* o = img.pixels.data();
  const std::size_t n = img.pixels.size();
  if (!m.noisy) {
    sensor_row_clean(r, g, static_cast<int>(n), o);
  } else {
    // The frame's key: the frame seed mixed with the scenario's (splitmix64's finaliser).
    std::uint64_t z = frame_seed ^ m.noise_key;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    const NoiseKey key{static_cast<std::uint32_t>(z), static_cast<std::uint32_t>(z >> 32)};
    for (int y = 0; y < H; ++y) {
      const std::size_t at = static_cast<std::size_t>(y) * W;
      sensor_row_noisy(r + at, g + at, W, static_cast<std::uint32_t>(at), key, m.normal_knots.data(), m.inv_gain,
                       m.read_var, o + at);
    }
  }
  return img;
}

ImageU8 CameraRenderer::render(const Pose3& X_WC, const Eigen::Vector3d& v_C_m_s, const Eigen::Vector3d& w_C_rad_s,
                               std::uint64_t frame_seed) const {
  if (!v_C_m_s.allFinite() || !w_C_rad_s.allFinite()) {
    throw std::invalid_argument("CameraRenderer: non-finite camera velocity");
  }
  SceneBuffers& scene = impl_->scene_scratch;
  render_scene(X_WC, &scene);
  return apply_sensor(scene, X_WC, v_C_m_s, w_C_rad_s, frame_seed);
}

cv::Mat to_mat(const ImageU8& image) {
  cv::Mat m(image.height, image.width, CV_8U);
  if (!image.pixels.empty()) std::memcpy(m.data, image.pixels.data(), image.pixels.size());
  return m;
}

ImageU8 to_image(const cv::Mat& gray_u8) {
  if (gray_u8.type() != CV_8U) throw std::invalid_argument("to_image: expected an 8-bit single-channel image");
  ImageU8 img;
  img.width = gray_u8.cols;
  img.height = gray_u8.rows;
  img.pixels.resize(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y) std::memcpy(&img.pixels[static_cast<std::size_t>(y) * img.width], gray_u8.ptr(y), img.width);
  return img;
}

}  // namespace netpen::sim
