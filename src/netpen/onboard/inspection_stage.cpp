#include "netpen/onboard/inspection_stage.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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
  s.map_tag_margin_m = node.get_double("map_tag_margin_m", s.map_tag_margin_m, io::Range{0.0, 1.0});
  s.net_mask_cell_px = node.get_int("net_mask_cell_px", s.net_mask_cell_px, io::Range{0.0, 4096.0});
  if (s.net_mask_cell_px > 0 && s.net_mask_cell_px < 4)
    node.fail("net_mask_cell_px", "must be 0 (no net mask) or >= 4");
  s.net_mask_margin_m = node.get_double("net_mask_margin_m", s.net_mask_margin_m, io::Range{0.0, 10.0});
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

std::vector<Eigen::Vector3d> net_mask_rays_C(const vision::CameraModel& camera, int width, int height, int cell_px) {
  std::vector<Eigen::Vector3d> rays;
  if (width <= 0 || height <= 0 || cell_px <= 0) return rays;
  const int cols = (width + cell_px - 1) / cell_px, rows = (height + cell_px - 1) / cell_px;
  std::vector<Eigen::Vector2d> px;
  px.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int x0 = c * cell_px, y0 = r * cell_px;
      const int x1 = std::min(width, x0 + cell_px) - 1, y1 = std::min(height, y0 + cell_px) - 1;
      px.emplace_back(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    }
  // One lens inversion for the whole grid; rays through ideal pixels.
  const std::vector<Eigen::Vector2d> ideal = camera.undistort_px(px);
  const auto& k = camera.intrinsics();
  rays.reserve(ideal.size());
  for (const auto& u : ideal) {
    const Eigen::Vector3d d((u.x() - k.cx) / k.fx, (u.y() - k.cy) / k.fy, 1.0);
    rays.push_back(std::isfinite(d.x()) && std::isfinite(d.y()) ? d.normalized() : Eigen::Vector3d::Zero());
  }
  return rays;
}

std::vector<std::vector<Eigen::Vector2d>> off_net_cells_px(const std::vector<Eigen::Vector3d>& rays_C, int width,
                                                           int height, int cell_px, const Pose3& X_WC,
                                                           const NetFrame& net, double margin_m,
                                                           std::int64_t* cells_off) {
  std::vector<std::vector<Eigen::Vector2d>> out;
  if (width <= 0 || height <= 0 || cell_px <= 0) return out;
  const int cols = (width + cell_px - 1) / cell_px, rows = (height + cell_px - 1) / cell_px;
  if (rays_C.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols))
    throw std::invalid_argument("off_net_cells_px: rays_C does not match the image's cell grid");
  const Eigen::Matrix3d& R_WC = X_WC.linear();
  const Eigen::Vector3d p_WC = X_WC.translation();
  const double top = net.top_depth_m() + margin_m, bottom = net.bottom_depth_m() - margin_m;
  auto rect = [&](int c0, int c1, int r) {
    const double x0 = c0 * cell_px - 0.5, x1 = std::min(width, (c1 + 1) * cell_px) - 0.5;
    const double y0 = r * cell_px - 0.5, y1 = std::min(height, (r + 1) * cell_px) - 0.5;
    out.push_back({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
  };
  std::int64_t off = 0;
  for (int r = 0; r < rows; ++r) {
    int run = -1;
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector3d& d_C = rays_C[static_cast<std::size_t>(r * cols + c)];
      bool on = false;
      if (d_C.squaredNorm() > 0.0) {
        const auto hit = net.intersect_ray(p_WC, R_WC * d_C, 1e-6);
        on = hit && hit->at.depth_m >= top && hit->at.depth_m <= bottom;
      }
      if (!on) {
        ++off;
        if (run < 0) run = c;
      } else if (run >= 0) {
        rect(run, c - 1, r);
        run = -1;
      }
    }
    if (run >= 0) rect(run, cols - 1, r);
  }
  if (cells_off != nullptr) *cells_off = off;
  return out;
}

std::optional<std::vector<Eigen::Vector2d>> map_tag_polygon_px(const vision::CameraModel& camera, const Pose3& X_WC,
                                                               const std::array<Eigen::Vector3d, 4>& corners_W,
                                                               double scale, double margin_m, double range_m) {
  const Pose3 X_CW = X_WC.inverse();
  Eigen::Vector3d c_W = Eigen::Vector3d::Zero();
  for (const auto& p : corners_W) c_W += 0.25 * p;
  const double half = 0.5 * (corners_W[1] - corners_W[0]).norm();  // half the edge
  if (half > 0.0) scale += margin_m / half;
  std::vector<Eigen::Vector2d> poly;
  poly.reserve(4);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& p : corners_W) {
    const Eigen::Vector3d p_C = X_CW * Eigen::Vector3d(c_W + scale * (p - c_W));
    if (!(p_C.z() > 0.05) || p_C.norm() > range_m) return std::nullopt;
    Eigen::Vector2d px;
    if (!camera.project(p_C, &px)) return std::nullopt;
    x0 = std::min(x0, px.x());
    x1 = std::max(x1, px.x());
    y0 = std::min(y0, px.y());
    y1 = std::max(y1, px.y());
    poly.push_back(px);
  }
  if (x1 < -0.5 || y1 < -0.5 || x0 > camera.width_px() - 0.5 || y0 > camera.height_px() - 0.5) return std::nullopt;
  return poly;
}

InspectionStage::InspectionStage(const InspectionSettings& settings, const vision::CameraModel& camera,
                                 const NetSpec& net, double band_top_m, double band_bottom_m,
                                 std::vector<std::array<Eigen::Vector3d, 4>> map_tag_corners_W)
    : settings_(settings),
      camera_(camera),
      net_(net.polygon_W_m, net.top_depth_m, net.bottom_depth_m),
      inspector_(settings.inspector),
      mapper_(settings.findings, camera, net_,
              band_top_m - settings.findings.coverage.band_margin_m,
              band_bottom_m + settings.findings.coverage.band_margin_m),
      map_tags_W_(std::move(map_tag_corners_W)) {}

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
  if (settings_.net_mask_cell_px > 0) {
    const int w = image.image.width, h = image.image.height;
    if (mask_size_ != std::pair<int, int>{w, h}) {
      mask_rays_C_ = net_mask_rays_C(camera_, w, h, settings_.net_mask_cell_px);
      mask_size_ = {w, h};
    }
    std::int64_t off = 0;
    hint.masked_px = off_net_cells_px(mask_rays_C_, w, h, settings_.net_mask_cell_px, pose.X_WC, net_,
                                      settings_.net_mask_margin_m, &off);
    counters_.cells_masked_off_net += off;
    counters_.cells_tested += static_cast<std::int64_t>(mask_rays_C_.size());
    if (off == static_cast<std::int64_t>(mask_rays_C_.size()) && off > 0) {
      ++counters_.frames_off_net;
      return;  // nothing in view is net: nothing to inspect or to count as seen
    }
  }
  // The map's tags where the pose estimate puts them (the detected ones, below, where they were seen).
  for (const auto& corners : map_tags_W_) {
    if (auto poly = map_tag_polygon_px(camera_, pose.X_WC, corners, settings_.tag_mask_scale,
                                       settings_.map_tag_margin_m, settings_.findings.placement.max_range_m)) {
      hint.masked_px.push_back(std::move(*poly));
      ++counters_.map_tags_masked;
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
