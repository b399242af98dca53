#include "netpen/onboard/inspection_stage.hpp"

#include <cmath>

#include <opencv2/core.hpp>

#include "netpen/io/config_paths.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::onboard {

InspectionSettings parse_inspection_settings(const io::YamlNode& node) {
  InspectionSettings s;
  s.enabled = node.get_bool("enabled", false);
  if (node.has("inspector")) {
    s.inspector_path = io::existing_file(node, "inspector");
    s.inspector = inspect::load_net_inspector_params(s.inspector_path.string());
  }
  if (node.has("findings")) {
    s.findings_path = io::existing_file(node, "findings");
    s.findings = findings::load_findings_params(s.findings_path);
  }
  s.mesh_pitch_m = node.get_double("mesh_pitch_m", s.mesh_pitch_m, io::Range{0.0, 1.0});
  s.tag_mask_scale = node.get_double("tag_mask_scale", s.tag_mask_scale, io::Range{1.0, 10.0});
  s.camera_index = node.get_int("camera_index", s.camera_index, io::Range{0.0, 0.0});
  node.expect_done();
  return s;
}

Matrix6d camera_pose_covariance(const Eigen::Matrix<double, 6, 6>& cov_p_theta_B, const Pose3& X_WB,
                                const Pose3& X_BC) {
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();  // rows [δθ_C, δp_WC], cols [δp_WB, δθ_B]
  J.block<3, 3>(0, 3) = X_BC.linear().transpose();
  J.block<3, 3>(3, 0) = Eigen::Matrix3d::Identity();
  J.block<3, 3>(3, 3) = -X_WB.linear() * skew(X_BC.translation());
  const Matrix6d P = J * cov_p_theta_B * J.transpose();
  return 0.5 * (P + P.transpose());
}

InspectionStage::InspectionStage(const InspectionSettings& settings, const vision::CameraModel& camera,
                                 const NetSpec& net, double band_top_m, double band_bottom_m)
    : settings_(settings),
      camera_(camera),
      net_(net.polygon_W_m, net.top_depth_m, net.bottom_depth_m),
      inspector_(settings.inspector),
      mapper_(settings.findings, camera, net_,
              band_top_m - settings.findings.coverage.band_margin_m,
              band_bottom_m + settings.findings.coverage.band_margin_m) {}

void InspectionStage::add_frame(const ImageFrame& image, const DetectionFrame& tags, const NavState& state) {
  ++counters_.frames;
  if (image.camera_index != settings_.camera_index) {
    ++counters_.frames_other_camera;
    return;
  }
  if (!state.valid) {
    ++counters_.frames_without_state;
    return;
  }
  const Pose3 X_WB = make_pose(state.q_WB, state.p_WB_m);
  const Pose3& X_BC = camera_.X_GC();  // G = B in an onboard profile
  findings::CameraPoseEstimate pose;
  pose.X_WC = X_WB * X_BC;
  pose.covariance = camera_pose_covariance(state.covariance.topLeftCorner<6, 6>(), X_WB, X_BC);

  inspect::InspectHint hint;
  if (settings_.mesh_pitch_m > 0.0) {
    const Eigen::Vector3d axis_W = pose.X_WC.linear().col(2);
    if (const auto hit = net_.intersect_ray(pose.X_WC.translation(), axis_W, 1e-6)) {
      const double f = 0.5 * (camera_.intrinsics().fx + camera_.intrinsics().fy);
      hint.mesh_pitch_px = settings_.mesh_pitch_m * f * hit->cos_incidence / hit->t;
      ++counters_.hints_from_range;
    }
  }
  for (const TagObservation& t : tags.tags) {
    std::vector<Eigen::Vector2d> poly(t.corners_px.begin(), t.corners_px.end());
    // The tag's quad grown about its centre: its white border is not net either.
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& p : poly) c += p / 4.0;
    for (auto& p : poly) p = c + settings_.tag_mask_scale * (p - c);
    hint.masked_px.push_back(std::move(poly));
  }
  inspect::FrameInspection in = inspector_.inspect(image.image, image.capture_stamp, hint);
  in.stamp = image.capture_stamp;
  ++counters_.frames_inspected;
  cv::Mat view;
  if (image.image.width > 0 && image.image.height > 0 &&
      image.image.pixels.size() == static_cast<std::size_t>(image.image.width) * static_cast<std::size_t>(image.image.height))
    view = cv::Mat(image.image.height, image.image.width, CV_8UC1, const_cast<std::uint8_t*>(image.image.pixels.data()));
  mapper_.add_frame(in, pose, view);
}

}  // namespace netpen::onboard
