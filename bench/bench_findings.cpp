// The net inspection per camera frame, on 20 rendered frames of the sea cage (config/worlds/
// sea-cage.yaml: its world, true camera and renderer), the camera 1 m inside the net facing it at
// 2 m depth, swaying along the panel at 0.15 m/s (20 Hz):
//   Inspector/*     inspect::NetInspector::inspect with the range hint
//   Mapper/*        findings::FindingMapper::add_frame on the inspector's outputs (placement,
//                   merging, coverage footprint, fouling), crops from the image
//   Stage/*         onboard::InspectionStage::add_frame: both, as the stack runs them
// Issue 21's budget: <= 3 ms per frame for the whole stage.
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/onboard/inspection_stage.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/world.hpp"

namespace {

using namespace netpen;

struct Frames {
  vision::CameraModel camera;
  NetSpec net;
  std::vector<ImageU8> images;
  std::vector<NavState> states;
};

const Frames& frames() {
  static const Frames f = [] {
    const io::YamlNode root =
        io::YamlNode::load_file(std::filesystem::path(NETPEN_CONFIG_DIR) / "worlds" / "sea-cage.yaml");
    Frames out{vision::load_camera_file(root.get_path("camera")), {}, {}, {}};
    const sim::WorldSpec world = sim::parse_world_spec(root.at("world"));
    out.net = world.net;
    const sim::CameraSimParams params = sim::parse_camera_sim_params(root.at("camera_sim"));
    const sim::CameraRenderer r(world, out.camera, params);
    const NetFrame net(world.net.polygon_W_m, world.net.top_depth_m, world.net.bottom_depth_m);
    const Eigen::Vector2d n = net.inward_normal(0);
    const Eigen::Vector2d t = net.tangent(0);
    const double yaw = std::atan2(-n.y(), -n.x());  // body x toward the net
    const Eigen::Matrix3d R_CB = out.camera.X_GC().linear().transpose();
    for (int k = 0; k < 20; ++k) {
      const double arc = 0.4 * net.panel_length_m(0) + 0.0075 * k;
      Eigen::Vector3d p = net.point_W_m(arc, 2.0);
      p.head<2>() += 1.0 * n;
      Pose3 X_WB = make_pose(Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), p);
      const Eigen::Vector3d v_B = X_WB.linear().transpose() * Eigen::Vector3d(0.15 * t.x(), 0.15 * t.y(), 0.0);
      out.images.push_back(r.render(X_WB * out.camera.X_GC(), R_CB * v_B, Eigen::Vector3d::Zero(),
                                    params.frame_seed(static_cast<std::uint64_t>(k))));
      NavState s;
      s.valid = true;
      s.p_WB_m = X_WB.translation();
      s.q_WB = Eigen::Quaterniond(X_WB.linear());
      s.covariance = Eigen::Matrix<double, 12, 12>::Identity() * 1e-4;
      out.states.push_back(s);
    }
    return out;
  }();
  return f;
}

onboard::InspectionSettings settings() {
  onboard::InspectionSettings s;
  s.enabled = true;
  s.inspector = inspect::load_net_inspector_params((std::filesystem::path(NETPEN_CONFIG_DIR) / "inspect" / "default.yaml").string());
  s.findings = findings::load_findings_params(std::filesystem::path(NETPEN_CONFIG_DIR) / "inspect" / "findings.yaml");
  return s;
}

ImageFrame frame_at(const Frames& f, std::size_t i, Time stamp) {
  ImageFrame im;
  im.capture_stamp = stamp;
  im.delivery_stamp = stamp;
  im.image = f.images[i];
  return im;
}

void BM_Stage(benchmark::State& state) {
  const Frames& f = frames();
  onboard::InspectionStage stage(settings(), f.camera, f.net, 2.0, 5.0);
  std::size_t i = 0;
  Time t = 0;
  const DetectionFrame no_tags;
  std::vector<ImageFrame> images;
  for (std::size_t k = 0; k < f.images.size(); ++k) images.push_back(frame_at(f, k, 0));
  for (auto _ : state) {
    ImageFrame& im = images[i % images.size()];
    im.capture_stamp = t;
    stage.add_frame(im, no_tags, f.states[i % f.states.size()]);
    ++i;
    t += 50'000'000;
  }
  state.counters["detections_per_frame"] =
      static_cast<double>(stage.mapper().counters().detections) / static_cast<double>(std::max<std::size_t>(1, i));
  state.counters["findings"] = static_cast<double>(stage.mapper().findings().size());
  state.counters["resolved_fraction"] =
      static_cast<double>(stage.inspector().stats().frames_resolved) / static_cast<double>(std::max<std::size_t>(1, i));
}
BENCHMARK(BM_Stage)->Unit(benchmark::kMillisecond);

void BM_Inspector(benchmark::State& state) {
  const Frames& f = frames();
  inspect::NetInspector inspector(settings().inspector);
  inspect::InspectHint hint;
  hint.mesh_pitch_px = 0.0275 * f.camera.intrinsics().fx / 1.0;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(inspector.inspect(f.images[i % f.images.size()], 0, hint));
    ++i;
  }
}
BENCHMARK(BM_Inspector)->Unit(benchmark::kMillisecond);

void BM_Mapper(benchmark::State& state) {
  const Frames& f = frames();
  inspect::NetInspector inspector(settings().inspector);
  inspect::InspectHint hint;
  hint.mesh_pitch_px = 0.0275 * f.camera.intrinsics().fx / 1.0;
  std::vector<inspect::FrameInspection> ins;
  for (const ImageU8& im : f.images) ins.push_back(inspector.inspect(im, 0, hint));
  const onboard::InspectionSettings s = settings();
  const NetFrame net(f.net.polygon_W_m, f.net.top_depth_m, f.net.bottom_depth_m);
  findings::FindingMapper mapper(s.findings, f.camera, net, 1.5, 5.5);
  std::size_t i = 0;
  Time t = 0;
  for (auto _ : state) {
    const std::size_t k = i % f.images.size();
    inspect::FrameInspection in = ins[k];
    in.stamp = t;
    findings::CameraPoseEstimate pose;
    const NavState& st = f.states[k];
    const Pose3 X_WB = make_pose(st.q_WB, st.p_WB_m);
    pose.X_WC = X_WB * f.camera.X_GC();
    pose.covariance = onboard::camera_pose_covariance(st.covariance.topLeftCorner<6, 6>(), X_WB, f.camera.X_GC());
    const ImageU8& im = f.images[k];
    const cv::Mat view(im.height, im.width, CV_8UC1, const_cast<std::uint8_t*>(im.pixels.data()));
    mapper.add_frame(in, pose, view);
    ++i;
    t += 50'000'000;
  }
  state.counters["detections_per_frame"] =
      static_cast<double>(mapper.counters().detections) / static_cast<double>(std::max<std::size_t>(1, i));
}
BENCHMARK(BM_Mapper)->Unit(benchmark::kMillisecond);

// The mapper's worst case: every frame resolved (coverage footprint) with 20 detections of 8-vertex
// outlines (placement with its 16 Jacobian rays, gating, fusion, crops) and a 15 x 20 fouling grid.
void BM_MapperBusy(benchmark::State& state) {
  const Frames& f = frames();
  const onboard::InspectionSettings s = settings();
  const NetFrame net(f.net.polygon_W_m, f.net.top_depth_m, f.net.bottom_depth_m);
  findings::FindingMapper mapper(s.findings, f.camera, net, 1.5, 5.5);
  inspect::FrameInspection base;
  base.net_resolved = true;
  base.fouling_rows = 15;
  base.fouling_cols = 20;
  base.fouling_fraction.assign(300, 0.2f);
  for (int d = 0; d < 20; ++d) {
    inspect::ImageDetection det;
    det.kind = d % 5 == 0 ? NetDamageKind::kFouling : NetDamageKind::kHole;
    det.centroid_px = Eigen::Vector2d(40.0 + 28.0 * d, 60.0 + 17.0 * d);
    for (int a = 0; a < 8; ++a)
      det.outline_px.push_back(det.centroid_px + 12.0 * Eigen::Vector2d(std::cos(a * 0.785), std::sin(a * 0.785)));
    det.score = 0.5;
    base.detections.push_back(det);
  }
  std::size_t i = 0;
  Time t = 0;
  for (auto _ : state) {
    const std::size_t k = i % f.images.size();
    inspect::FrameInspection in = base;
    in.stamp = t;
    findings::CameraPoseEstimate pose;
    const NavState& st = f.states[k];
    const Pose3 X_WB = make_pose(st.q_WB, st.p_WB_m);
    pose.X_WC = X_WB * f.camera.X_GC();
    pose.covariance = onboard::camera_pose_covariance(st.covariance.topLeftCorner<6, 6>(), X_WB, f.camera.X_GC());
    const ImageU8& im = f.images[k];
    const cv::Mat view(im.height, im.width, CV_8UC1, const_cast<std::uint8_t*>(im.pixels.data()));
    mapper.add_frame(in, pose, view);
    ++i;
    t += 50'000'000;
  }
  state.counters["findings"] = static_cast<double>(mapper.findings().size());
}
BENCHMARK(BM_MapperBusy)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
