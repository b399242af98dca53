#include "netpen/findings/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>

#include "netpen/core/polygon.hpp"


namespace netpen::findings {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();


}  // namespace

std::vector<Eigen::Vector3d> footprint_rays_C(const vision::CameraModel& camera, const CoverageParams& params) {
  const int cols = params.footprint_cols;
  const int rows = params.footprint_rows;
  std::vector<Eigen::Vector2d> px;
  px.reserve(static_cast<std::size_t>(cols * rows));
  const double w = camera.width_px() - 1.0;
  const double h = camera.height_px() - 1.0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) px.emplace_back(w * c / (cols - 1), h * r / (rows - 1));
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(px.size());
  for (const Eigen::Vector2d& q : px) rays.push_back(camera.ray_C(q));
  return rays;
}

std::vector<std::optional<FootprintSample>> footprint_samples(const std::vector<Eigen::Vector3d>& rays_C, double f_px,
                                                              const NetFrame& net, const Pose3& X_WC,
                                                              const CoverageParams& params) {
  std::vector<std::optional<FootprintSample>> out(rays_C.size());
  for (std::size_t i = 0; i < rays_C.size(); ++i) {
    const Eigen::Vector3d d = (X_WC.linear() * rays_C[i]).normalized();
    if (!d.allFinite()) continue;
    const auto hit = net.intersect_ray(X_WC.translation(), d, 1e-6);
    if (!hit || hit->t > params.max_range_m || !(hit->cos_incidence > 0.0)) continue;
    FootprintSample s;
    s.arc_m = hit->at.arc_m;
    s.depth_m = hit->at.depth_m;
    s.range_m = hit->t;
    s.resolvable_m = params.pixels_per_mesh * hit->t / f_px / hit->cos_incidence;
    out[i] = s;
  }
  return out;
}

std::vector<std::optional<FootprintSample>> footprint_samples(const vision::CameraModel& camera, const NetFrame& net,
                                                              const Pose3& X_WC, const CoverageParams& params) {
  return footprint_samples(footprint_rays_C(camera, params), 0.5 * (camera.intrinsics().fx + camera.intrinsics().fy),
                           net, X_WC, params);
}

CoverageMap::CoverageMap(const NetFrame& net, const CoverageParams& params, double band_top_m, double band_bottom_m)
    : net_(net), params_(params) {
  band_top_m_ = std::max(band_top_m, net.top_depth_m());
  band_bottom_m_ = std::min(band_bottom_m, net.bottom_depth_m());
  if (!(band_top_m_ < band_bottom_m_))
    throw std::invalid_argument("coverage: the planned band lies outside the net's depths");
  arc_cells_ = std::max(1, static_cast<int>(std::lround(net.perimeter_m() / params.cell_size_m)));
  cell_arc_m_ = net.perimeter_m() / arc_cells_;
  const double height = net.bottom_depth_m() - net.top_depth_m();
  depth_cells_ = std::max(1, static_cast<int>(std::ceil(height / params.cell_size_m - 1e-9)));
  cell_depth_m_ = height / depth_cells_;
  finest_.assign(static_cast<std::size_t>(arc_cells_) * static_cast<std::size_t>(depth_cells_), kInf);
}

bool CoverageMap::in_band(int depth_row) const {
  const double z = cell_depth_centre_m(depth_row);
  return z >= band_top_m_ && z <= band_bottom_m_;
}

int CoverageMap::update_quad(const FootprintSample* const corners[4]) {
  // Unwrap the arcs around corner 0 (a quad may straddle the seam at vertex 0).
  Eigen::Vector2d poly[4];
  double worst = 0.0;
  for (int k = 0; k < 4; ++k) {
    poly[k] = {corners[0]->arc_m + net_.arc_difference_m(corners[k]->arc_m, corners[0]->arc_m), corners[k]->depth_m};
    worst = std::max(worst, corners[k]->resolvable_m);
  }
  double amin = kInf, amax = -kInf, dmin = kInf, dmax = -kInf;
  for (const auto& p : poly) {
    amin = std::min(amin, p.x());
    amax = std::max(amax, p.x());
    dmin = std::min(dmin, p.y());
    dmax = std::max(dmax, p.y());
  }
  const double top = net_.top_depth_m();
  const int c0 = static_cast<int>(std::ceil(amin / cell_arc_m_ - 0.5));
  const int c1 = static_cast<int>(std::floor(amax / cell_arc_m_ - 0.5));
  const int r0 = std::max(0, static_cast<int>(std::ceil((dmin - top) / cell_depth_m_ - 0.5)));
  const int r1 = std::min(depth_cells_ - 1, static_cast<int>(std::floor((dmax - top) / cell_depth_m_ - 0.5)));
  int changed = 0;
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      const Eigen::Vector2d centre((c + 0.5) * cell_arc_m_, top + (r + 0.5) * cell_depth_m_);
      if (!point_in_polygon(std::span<const Eigen::Vector2d>(poly, 4), centre)) continue;
      const int cw = ((c % arc_cells_) + arc_cells_) % arc_cells_;
      double& v = finest_[index(r, cw)];
      if (worst < v) {
        v = worst;
        ++changed;
      }
    }
  }
  return changed;
}

int CoverageMap::add_frame(const vision::CameraModel& camera, const Pose3& X_WC) {
  ++frames_;
  if (rays_C_.empty() || rays_width_px_ != camera.width_px() || rays_height_px_ != camera.height_px()) {
    rays_C_ = footprint_rays_C(camera, params_);
    rays_width_px_ = camera.width_px();
    rays_height_px_ = camera.height_px();
  }
  const auto s = footprint_samples(rays_C_, 0.5 * (camera.intrinsics().fx + camera.intrinsics().fy), net_, X_WC, params_);
  const int cols = params_.footprint_cols;
  int changed = 0;
  for (int r = 0; r + 1 < params_.footprint_rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const auto& a = s[static_cast<std::size_t>(r * cols + c)];
      const auto& b = s[static_cast<std::size_t>(r * cols + c + 1)];
      const auto& d = s[static_cast<std::size_t>((r + 1) * cols + c + 1)];
      const auto& e = s[static_cast<std::size_t>((r + 1) * cols + c)];
      if (!a || !b || !d || !e) continue;
      const FootprintSample* corners[4] = {&*a, &*b, &*d, &*e};
      changed += update_quad(corners);
    }
  }
  return changed;
}

int CoverageMap::band_cells() const {
  int n = 0;
  for (int r = 0; r < depth_cells_; ++r) n += in_band(r) ? arc_cells_ : 0;
  return n;
}

int CoverageMap::band_cells_seen() const {
  int n = 0;
  for (int r = 0; r < depth_cells_; ++r)
    if (in_band(r))
      for (int c = 0; c < arc_cells_; ++c) n += seen(r, c) ? 1 : 0;
  return n;
}

double CoverageMap::band_seen_fraction() const {
  const int total = band_cells();
  return total > 0 ? static_cast<double>(band_cells_seen()) / total : 0.0;
}

std::vector<CoverageGap> CoverageMap::gaps() const {
  std::vector<CoverageGap> out;
  std::vector<int> label(finest_.size(), -1);
  std::vector<std::pair<int, int>> stack;
  for (int r0 = 0; r0 < depth_cells_; ++r0) {
    if (!in_band(r0)) continue;
    for (int c0 = 0; c0 < arc_cells_; ++c0) {
      if (seen(r0, c0) || label[index(r0, c0)] >= 0) continue;
      const int id = static_cast<int>(out.size());
      std::vector<bool> column(static_cast<std::size_t>(arc_cells_), false);
      int rmin = r0, rmax = r0, cells = 0;
      stack.assign(1, {r0, c0});
      label[index(r0, c0)] = id;
      while (!stack.empty()) {
        const auto [r, c] = stack.back();
        stack.pop_back();
        ++cells;
        column[static_cast<std::size_t>(c)] = true;
        rmin = std::min(rmin, r);
        rmax = std::max(rmax, r);
        const std::pair<int, int> nb[4] = {{r - 1, c}, {r + 1, c}, {r, (c + 1) % arc_cells_},
                                           {r, (c + arc_cells_ - 1) % arc_cells_}};
        for (const auto& [rr, cc] : nb) {
          if (rr < 0 || rr >= depth_cells_ || !in_band(rr) || seen(rr, cc) || label[index(rr, cc)] >= 0) continue;
          label[index(rr, cc)] = id;
          stack.push_back({rr, cc});
        }
      }
      // The arc extent on the closed net: the complement of the longest circular run of empty columns.
      int best_run = 0, best_end = -1;
      bool all = true;
      for (int k = 0; k < arc_cells_; ++k) all = all && column[static_cast<std::size_t>(k)];
      int start_col = 0, len_cols = arc_cells_;
      if (!all) {
        int run = 0;
        for (int k = 0; k < 2 * arc_cells_; ++k) {
          if (!column[static_cast<std::size_t>(k % arc_cells_)]) {
            if (++run > best_run && run <= arc_cells_) {
              best_run = run;
              best_end = k;
            }
          } else {
            run = 0;
          }
        }
        start_col = (best_end + 1) % arc_cells_;
        len_cols = arc_cells_ - best_run;
      }
      CoverageGap g;
      g.cells = cells;
      g.arc_start_m = start_col * cell_arc_m_;
      g.arc_length_m = len_cols * cell_arc_m_;
      g.depth_min_m = net_.top_depth_m() + rmin * cell_depth_m_;
      g.depth_max_m = net_.top_depth_m() + (rmax + 1) * cell_depth_m_;
      g.area_m2 = cells * cell_arc_m_ * cell_depth_m_;
      for (int k = 0; k < len_cols; ++k) {
        const int c = (start_col + k) % arc_cells_;
        if (!column[static_cast<std::size_t>(c)]) continue;
        const int panel = net_.at_arc(cell_arc_centre_m(c), 0.0).panel;
        if (g.panels.empty() || g.panels.back() != panel) g.panels.push_back(panel);
      }
      std::sort(g.panels.begin(), g.panels.end());
      g.panels.erase(std::unique(g.panels.begin(), g.panels.end()), g.panels.end());
      out.push_back(g);
    }
  }
  return out;
}

std::vector<RevisitWaypoint> CoverageMap::revisit_waypoints(const std::vector<CoverageGap>& gaps) const {
  std::vector<RevisitWaypoint> out;
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    const CoverageGap& g = gaps[i];
    RevisitWaypoint w;
    w.gap = static_cast<int>(i);
    w.arc_m = net_.wrap_arc_m(g.arc_start_m + 0.5 * g.arc_length_m);
    w.depth_m = 0.5 * (g.depth_min_m + g.depth_max_m);
    const NetPoint at = net_.at_arc(w.arc_m, w.depth_m);
    const Eigen::Vector2d n = net_.inward_normal(static_cast<std::size_t>(at.panel));
    w.p_W_m = net_.point_W_m(w.arc_m, w.depth_m);
    w.p_W_m.head<2>() += params_.revisit_standoff_m * n;
    w.yaw_rad = std::atan2(-n.y(), -n.x());
    out.push_back(w);
  }
  return out;
}

}  // namespace netpen::findings
