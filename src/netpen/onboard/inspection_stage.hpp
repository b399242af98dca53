#pragma once
// onboard::InspectionStage: the net inspection in the onboard stack (docs/inspection.md). Per camera
// frame: inspect::NetInspector on the image (the mesh-pitch hint from the range to the believed
// net along the optical axis, the frame's tags masked out), then findings::FindingMapper with the
// camera pose estimate X_WC = X_WB X_BC and its covariance from the EKF's state. It reads nothing
// the navigation uses and feeds nothing back: with it on or off the navigation is the same.
#include <cstdint>
#include <filesystem>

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
};

// The 6x6 covariance of the camera pose error [δθ_C, δp_WC] (findings::CameraPoseEstimate's layout)
// from the EKF's [δp_WB, δθ_B] block: δθ_C = R_CB δθ_B, δp_WC = δp_WB − R_WB [p_BC]x δθ_B.
Matrix6d camera_pose_covariance(const Eigen::Matrix<double, 6, 6>& cov_p_theta_B, const Pose3& X_WB,
                                const Pose3& X_BC);

class InspectionStage {
 public:
  // `camera` is the profile's camera (mounted: X_GC = X_BC), `net` the believed net, the band the
  // mission's depth layers (extended by findings.coverage.band_margin_m).
  InspectionStage(const InspectionSettings& settings, const vision::CameraModel& camera, const NetSpec& net,
                  double band_top_m, double band_bottom_m);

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
};

}  // namespace netpen::onboard
