#pragma once
// onboard::InspectionStage: the net inspection in the onboard stack (docs/inspection.md). Per camera
// frame: inspect::NetInspector on the image (the mesh-pitch hint from the range to the believed
// net along the optical axis, the frame's tags masked out), then findings::FindingMapper with the
// camera pose estimate X_WC = X_WB X_BC and its covariance from the EKF's state. It reads nothing
// the navigation uses and feeds nothing back: with it on or off the navigation is the same.
#include <array>
#include <cstdint>
#include <optional>
#include <filesystem>
#include <utility>
#include <vector>

#include "netpen/core/msgs.hpp"
#include "netpen/findings/finding_mapper.hpp"
#include "netpen/findings/params.hpp"
#include "netpen/inspect/net_inspector.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::onboard {

// The profile's `inspection:` section.
struct InspectionSettings {
  bool enabled = false;
  std::filesystem::path inspector_path;  // a file with an `inspector:` section (config/inspect/default.yaml)
  std::filesystem::path findings_path;   // config/inspect/findings.yaml
  inspect::NetInspectorParams inspector;
  findings::FindingsParams findings;
  double mesh_pitch_m = 0.0275;          // believed twine pitch, centre to centre (the hint); 0 = no hint
  double tag_mask_scale = 1.4;          // each detected tag's quad, grown by this about its centre, is masked out
  // The net mask: image cells (net_mask_cell_px square) whose centre ray misses the believed net
  // curtain shrunk by net_mask_margin_m at its top and bottom (water surface, sky, the cage floor,
  // open water beyond a panel's edge) are left out of the inspection. 0 = no net mask.
  // Map tags are masked where the pose estimate puts them: their quad grown by tag_mask_scale and
  // then by this margin on each side, for the pose estimate's error (a few cm at sea).
  double map_tag_margin_m = 0.05;
  int net_mask_cell_px = 16;
  double net_mask_margin_m = 0.05;
  int camera_index = 0;
};

// Throws io::ConfigError "file:line: key: what". Paths are relative to the profile's folder.
InspectionSettings parse_inspection_settings(const io::YamlNode& node);

struct InspectionCounters {
  std::int64_t frames = 0;             // frames offered
  std::int64_t frames_other_camera = 0;
  std::int64_t frames_without_state = 0;  // no valid EKF state: not inspected
  std::int64_t frames_inspected = 0;
  std::int64_t hints_from_range = 0;   // frames whose optical axis hit the believed net (a pitch hint)
  std::int64_t frames_off_net = 0;     // frames the net mask left wholly out (no cell on the believed net)
  std::int64_t cells_masked_off_net = 0;  // net-mask cells masked, summed over frames
  std::int64_t cells_tested = 0;          // net-mask cells tested, summed over frames
  std::int64_t map_tags_masked = 0;       // map tags masked by their believed pose, summed over frames
};

// The image polygon of a map tag (its corners in W, grown by `scale` about its centre and then by
// margin_m on each side in the tag's plane) seen from
// X_WC; nullopt when a grown corner is not in front of the camera (z <= 0.05 m) or beyond range_m, or
// when the polygon's bounding box misses the width x height image.
std::optional<std::vector<Eigen::Vector2d>> map_tag_polygon_px(const vision::CameraModel& camera, const Pose3& X_WC,
                                                               const std::array<Eigen::Vector3d, 4>& corners_W,
                                                               double scale, double margin_m, double range_m);

// The image regions that do not look at the believed net: for each cell_px x cell_px cell of a
// width x height image (the last row and column may be smaller), the ray through its centre from
// the camera pose X_WC is intersected with `net`; a cell is off the net when that ray misses the
// curtain or crosses it within margin_m of its top or bottom depth. Off-net cells are returned as
// axis-aligned rectangles (closed polygons, px, corners at pixel edges: x0-0.5 .. x1+0.5), one per
// horizontal run of off-net cells in a cell row. `rays_C` are the unit rays in C through the cell
// centres, row-major (net_mask_rays_C), so that the lens model is inverted once per image size.
std::vector<Eigen::Vector3d> net_mask_rays_C(const vision::CameraModel& camera, int width, int height, int cell_px);
std::vector<std::vector<Eigen::Vector2d>> off_net_cells_px(const std::vector<Eigen::Vector3d>& rays_C, int width,
                                                           int height, int cell_px, const Pose3& X_WC,
                                                           const NetFrame& net, double margin_m,
                                                           std::int64_t* cells_off = nullptr);

// The 6x6 covariance of the camera pose error [δθ_C, δp_WC] (findings::CameraPoseEstimate's layout)
// from the EKF's [δp_WB, δθ_B] block: δθ_C = R_CB δθ_B, δp_WC = δp_WB − R_WB [p_BC]x δθ_B.
Matrix6d camera_pose_covariance(const Eigen::Matrix<double, 6, 6>& cov_p_theta_B, const Pose3& X_WB,
                                const Pose3& X_BC);

class InspectionStage {
 public:
  // `camera` is the profile's camera (mounted: X_GC = X_BC), `net` the believed net, the band the
  // mission's depth layers (extended by findings.coverage.band_margin_m).
  // `map_tag_corners_W`: the tag map's tags, their four corners in W (tag_corner_in_tag order): each
  // is masked out wherever the camera pose estimate puts it in the image, detected in this frame
  // or not (a tag at the image's edge, blurred or too far to decode is still no net).
  InspectionStage(const InspectionSettings& settings, const vision::CameraModel& camera, const NetSpec& net,
                  double band_top_m, double band_bottom_m,
                  std::vector<std::array<Eigen::Vector3d, 4>> map_tag_corners_W = {});

  // One camera frame with the tags detected in it and the EKF's state at (about) its capture.
  void add_frame(const ImageFrame& image, const DetectionFrame& tags, const NavState& state);

  const findings::FindingMapper& mapper() const { return mapper_; }
  const inspect::NetInspector& inspector() const { return inspector_; }
  const InspectionCounters& counters() const { return counters_; }
  const InspectionSettings& settings() const { return settings_; }

 private:
  InspectionSettings settings_;
  vision::CameraModel camera_;
  NetFrame net_;
  inspect::NetInspector inspector_;
  findings::FindingMapper mapper_;
  InspectionCounters counters_;
  std::vector<std::array<Eigen::Vector3d, 4>> map_tags_W_;
  std::vector<Eigen::Vector3d> mask_rays_C_;  // net_mask_rays_C for mask_size_
  std::pair<int, int> mask_size_{0, 0};
};

}  // namespace netpen::onboard
