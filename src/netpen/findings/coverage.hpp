#pragma once
// Coverage of the believed net (docs/inspection.md, "Coverage"): a grid over (arc length x depth)
// holding, per cell, the finest mesh opening the camera could resolve there so far,
//   pixels_per_mesh x range / f / cos(incidence),
// from each frame's footprint (rays through a grid of pixels, cast from the camera pose estimate).
// A cell is seen when that size is at most resolve_threshold_m. Gaps are the connected unseen
// regions inside the planned depth band, along the whole (closed) net.
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/net_frame.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/findings/params.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::findings {

// One ray of a frame's footprint that reached the net.
struct FootprintSample {
  double arc_m = 0.0;       // wrapped
  double depth_m = 0.0;
  double range_m = 0.0;
  double resolvable_m = 0.0;  // pixels_per_mesh x range / f / cos(incidence)
};

// The footprint rays of one frame: cols x rows, row-major; nullopt entries missed the net or were
// beyond max_range_m.
std::vector<std::optional<FootprintSample>> footprint_samples(const vision::CameraModel& camera, const NetFrame& net,
                                                              const Pose3& X_WC, const CoverageParams& params);
// The unit rays in C of the footprint's pixel grid (row-major), which depend on the camera only.
std::vector<Eigen::Vector3d> footprint_rays_C(const vision::CameraModel& camera, const CoverageParams& params);
// The same samples from precomputed rays (focal length f_px for the resolvable size).
std::vector<std::optional<FootprintSample>> footprint_samples(const std::vector<Eigen::Vector3d>& rays_C, double f_px,
                                                              const NetFrame& net, const Pose3& X_WC,
                                                              const CoverageParams& params);

struct CoverageGap {
  int cells = 0;
  double arc_start_m = 0.0;   // wrapped start of the gap's arc extent (the gap runs in +arc from here)
  double arc_length_m = 0.0;  // its extent along the net
  double depth_min_m = 0.0;   // extent in depth (cell edges)
  double depth_max_m = 0.0;
  double area_m2 = 0.0;       // unseen area (cells x cell area)
  std::vector<int> panels;    // panels its cells touch
};

// Where the planner would fly a second pass over a gap: the gap's centre, revisit_standoff_m off the
// net on its interior side, facing the net (body x toward the net).
struct RevisitWaypoint {
  int gap = 0;  // index into gaps()
  double arc_m = 0.0;
  double depth_m = 0.0;
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

class CoverageMap {
 public:
  // band_top_m < band_bottom_m: the planned band, clipped to the net's depths.
  // Throws std::invalid_argument for a band outside the net.
  CoverageMap(const NetFrame& net, const CoverageParams& params, double band_top_m, double band_bottom_m);

  // Adds one frame's footprint; returns how many cells got a finer value. The footprint's rays in C
  // are computed for the first camera and kept (recomputed for a camera of another size).
  int add_frame(const vision::CameraModel& camera, const Pose3& X_WC);

  int arc_cells() const { return arc_cells_; }
  int depth_cells() const { return depth_cells_; }
  double cell_arc_m() const { return cell_arc_m_; }
  double cell_depth_m() const { return cell_depth_m_; }
  double band_top_m() const { return band_top_m_; }
  double band_bottom_m() const { return band_bottom_m_; }
  const NetFrame& net() const { return net_; }
  const CoverageParams& params() const { return params_; }
  // Finest resolvable mesh of a cell (m); +inf never covered. Row = depth index, col = arc index.
  double finest_m(int depth_row, int arc_col) const { return finest_[index(depth_row, arc_col)]; }
  bool seen(int depth_row, int arc_col) const { return finest_m(depth_row, arc_col) <= params_.resolve_threshold_m; }
  bool in_band(int depth_row) const;
  double cell_arc_centre_m(int arc_col) const { return (arc_col + 0.5) * cell_arc_m_; }
  double cell_depth_centre_m(int depth_row) const { return net_.top_depth_m() + (depth_row + 0.5) * cell_depth_m_; }
  int band_cells() const;
  int band_cells_seen() const;
  double band_seen_fraction() const;  // 0 when the band holds no cell
  int frames() const { return frames_; }

  std::vector<CoverageGap> gaps() const;
  std::vector<RevisitWaypoint> revisit_waypoints(const std::vector<CoverageGap>& gaps) const;

 private:
  std::size_t index(int r, int c) const { return static_cast<std::size_t>(r) * static_cast<std::size_t>(arc_cells_) + static_cast<std::size_t>(c); }
  int update_quad(const FootprintSample* const corners[4]);

  NetFrame net_;
  CoverageParams params_;
  std::vector<Eigen::Vector3d> rays_C_;  // the footprint grid's rays, for the camera below
  int rays_width_px_ = 0, rays_height_px_ = 0;
  double band_top_m_ = 0.0;
  double band_bottom_m_ = 0.0;
  int arc_cells_ = 0;
  int depth_cells_ = 0;
  double cell_arc_m_ = 0.0;
  double cell_depth_m_ = 0.0;
  std::vector<double> finest_;
  int frames_ = 0;
};

}  // namespace netpen::findings
