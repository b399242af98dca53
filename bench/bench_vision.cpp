// Per-frame cost of the simulated camera and of the AprilTag front end, 640x480, four visible tags,
// one core (OpenCV's thread pool is set to one thread; the detector runs with threads = 1).
// Run with --benchmark_repetitions=5 and read the _min rows on a loaded machine.
//   render/clear      geometry only: clear water, no blur, no noise
//   render/harbour    every effect on (harbour water, lamps, forward scatter, defocus, motion blur,
//                     vignetting, shot + read noise)
//   scene, sensor     the two stages of render/harbour
//   scene/no_net, scene/no_tags   the scene stage with parts of the world removed (where time goes)
//   detect/clear, detect/harbour  vision::TagDetector (defaults: decimate 2, refine_edges) on those frames
//   render/tank_line, scene/tank_line, sensor/tank_line, detect/tank_line
//                     the closed loop's view in config/scenarios/tank-line.yaml (issue #8): its world,
//                     camera file and camera_sim effects, the vehicle on its pass 0.5 m off the net at
//                     0.3 m depth, swaying at 0.1 m/s, between two tag columns (4 tags in view)
//   detect/tank_line_stream   the closed loop's front end as the scenario configures it (its
//                     `detector:` section: ROI tracking, contrast pre-filter, sub-pixel edges), per
//                     frame over 20 frames of that pass (5 mm apart at 20 Hz), played back and forth
#include <algorithm>
#include <filesystem>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"

#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/vision/tag_detector.hpp"

namespace {

using namespace netpen;
using namespace netpen::sim;

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

// With --benchmark_repetitions: the fastest repetition, the least disturbed by other load on a
// shared machine.
double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

CameraSimParams harbour() {
  CameraSimParams p;
  p.water_type = WaterType::kHarbour;
  p.attenuation_per_m = attenuation_for_water_type(WaterType::kHarbour);
  p.backscatter = 0.25;
  p.ambient = 0.6;
  p.lamp_power = 0.6;
  p.forward_scatter_sigma_px = 2.0;
  p.forward_scatter_per_m = 0.3;
  p.defocus_sigma_px = 0.7;
  p.exposure_s = 0.01;
  p.vignetting_exponent = 4.0;
  p.gain_e_per_dn = 4.0;
  p.read_noise_dn = 1.5;
  return p;
}

// The worst case for both: a net panel across the whole view, 0.1 m in front of the north wall, with
// the four tags mounted on it (1 cm in front of the twine); the camera 1.1 m from the net, a little
// off-axis.
WorldSpec bench_world(bool net, bool tags) {
  WorldSpec w = camera_test::example_world(0.1, false);
  if (net) {
    w.net.polygon_W_m = {Eigen::Vector2d(3.9, 0.2), Eigen::Vector2d(3.9, 2.8)};
    w.net.top_depth_m = 0.05;
    w.net.bottom_depth_m = 1.95;
  }
  for (auto& t : w.tags) t.X_WT.translation().x() -= 0.11;
  if (!tags) w.tags.clear();
  return w;
}

Pose3 bench_pose() {
  return camera_test::look_at(Eigen::Vector3d(2.8, 1.4, 0.95), Eigen::Vector3d(3.9, 1.5, 1.0));
}

const Eigen::Vector3d kV(0.1, 0.05, 0.0), kW(0.0, 0.05, 0.02);

void BM_Render(benchmark::State& state, CameraSimParams params, bool net, bool tags) {
  const CameraRenderer r(bench_world(net, tags), camera_test::example_camera(true), params);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    ImageU8 img = r.render(bench_pose(), kV, kW, ++seed);
    benchmark::DoNotOptimize(img.pixels.data());
  }
}

void BM_Scene(benchmark::State& state, CameraSimParams params, bool net, bool tags) {
  const CameraRenderer r(bench_world(net, tags), camera_test::example_camera(true), params);
  SceneBuffers scene;
  for (auto _ : state) {
    r.render_scene(bench_pose(), &scene);
    benchmark::DoNotOptimize(scene.radiance.data);
  }
  state.counters["primitives"] = scene.primitives_drawn;
}

void BM_Sensor(benchmark::State& state) {
  const CameraRenderer r(bench_world(true, true), camera_test::example_camera(true), harbour());
  SceneBuffers scene;
  r.render_scene(bench_pose(), &scene);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    state.PauseTiming();
    SceneBuffers copy{scene.radiance.clone(), scene.scatter_weight.clone(), scene.centre_range_m, 0};
    state.ResumeTiming();
    ImageU8 img = r.apply_sensor(copy, bench_pose(), kV, kW, ++seed);
    benchmark::DoNotOptimize(img.pixels.data());
  }
}

void BM_Detect(benchmark::State& state, CameraSimParams params) {
  const auto cam = camera_test::example_camera(true);
  const CameraRenderer r(bench_world(true, true), cam, params);
  const ImageU8 img = r.render(bench_pose(), kV, kW, 1);
  const vision::TagDetector det;
  std::size_t found = 0;
  for (auto _ : state) {
    const auto obs = det.detect(img, &cam);
    found = obs.size();
    benchmark::DoNotOptimize(obs.data());
  }
  state.counters["tags"] = static_cast<double>(found);
}

// The tank-line scenario's view, loaded through the same parsers the SIL uses (no mission module).
struct TankLine {
  WorldSpec world;
  vision::CameraModel camera;
  CameraSimParams params;
  Pose3 X_WC;
  Eigen::Vector3d v_C, w_C;
  vision::TagDetectorParams detector;
};

const TankLine& tank_line() {
  static const TankLine tl = [] {
    // tank-line's world (truth: world, camera, renderer) and its onboard profile (the detector).
    const std::filesystem::path dir = std::filesystem::path(NETPEN_CONFIG_DIR);
    const io::YamlNode root = io::YamlNode::load_file(dir / "worlds" / "tank.yaml");
    const io::YamlNode onboard = io::YamlNode::load_file(dir / "onboard" / "tank.yaml");
    TankLine t{parse_world_spec(root.at("world")),
               vision::load_camera_file(root.get_path("camera")),
               parse_camera_sim_params(root.at("camera_sim")),
               Pose3::Identity(),
               Eigen::Vector3d::Zero(),
               Eigen::Vector3d::Zero(),
               vision::parse_tag_detector_params(onboard.at("detector"))};
    // Level body (FRD) facing the net at y = 0.05 (yaw -90 deg), 0.5 m off it, at x = 1.445: halfway
    // between the tag columns at x = 1.295 and 1.595, so the two columns (4 tags) are in view.
    Pose3 X_WB = Pose3::Identity();
    X_WB.linear() = Eigen::AngleAxisd(deg_to_rad(-90.0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_WB.translation() = Eigen::Vector3d(1.445, 0.55, 0.30);
    t.X_WC = X_WB * t.camera.X_GC();
    const Eigen::Matrix3d R_CB = t.camera.X_GC().linear().transpose();
    t.v_C = R_CB * Eigen::Vector3d(0.0, 0.1, 0.0);  // sway at the mission's 0.1 m/s
    return t;
  }();
  return tl;
}

void BM_RenderTankLine(benchmark::State& state) {
  const TankLine& tl = tank_line();
  const CameraRenderer r(tl.world, tl.camera, tl.params);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    ImageU8 img = r.render(tl.X_WC, tl.v_C, tl.w_C, tl.params.frame_seed(++seed));
    benchmark::DoNotOptimize(img.pixels.data());
  }
}

void BM_SceneTankLine(benchmark::State& state) {
  const TankLine& tl = tank_line();
  const CameraRenderer r(tl.world, tl.camera, tl.params);
  SceneBuffers scene;
  for (auto _ : state) {
    r.render_scene(tl.X_WC, &scene);
    benchmark::DoNotOptimize(scene.radiance.data);
  }
  state.counters["primitives"] = scene.primitives_drawn;
}

void BM_SensorTankLine(benchmark::State& state) {
  const TankLine& tl = tank_line();
  const CameraRenderer r(tl.world, tl.camera, tl.params);
  SceneBuffers scene;
  r.render_scene(tl.X_WC, &scene);
  std::uint64_t seed = 0;
  for (auto _ : state) {
    state.PauseTiming();
    SceneBuffers copy{scene.radiance.clone(), scene.scatter_weight.clone(), scene.centre_range_m, 0};
    state.ResumeTiming();
    ImageU8 img = r.apply_sensor(copy, tl.X_WC, tl.v_C, tl.w_C, tl.params.frame_seed(++seed));
    benchmark::DoNotOptimize(img.pixels.data());
  }
}

void BM_DetectTankLine(benchmark::State& state) {
  const TankLine& tl = tank_line();
  const CameraRenderer r(tl.world, tl.camera, tl.params);
  const ImageU8 img = r.render(tl.X_WC, tl.v_C, tl.w_C, tl.params.frame_seed(1));
  const vision::TagDetector det;
  std::size_t found = 0;
  for (auto _ : state) {
    const auto obs = det.detect(img, &tl.camera);
    found = obs.size();
    benchmark::DoNotOptimize(obs.data());
  }
  state.counters["tags"] = static_cast<double>(found);
}

BENCHMARK(BM_RenderTankLine)->Name("BM_Render/tank_line")->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK(BM_SceneTankLine)->Name("BM_Scene/tank_line")->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK(BM_SensorTankLine)->Name("BM_Sensor/tank_line")->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
// The stream as the SIL runs it: TagDetector::track with the scenario's detector section.
void BM_DetectTankLineStream(benchmark::State& state) {
  const TankLine& tl = tank_line();
  const CameraRenderer r(tl.world, tl.camera, tl.params);
  std::vector<ImageU8> frames;
  for (int k = 0; k < 20; ++k) {
    Pose3 T = tl.X_WC;
    T.translation() += Eigen::Vector3d(0.005 * k, 0.0, 0.0);  // along the net (world x) at 0.1 m/s, 20 Hz
    frames.push_back(r.render(T, tl.v_C, tl.w_C, tl.params.frame_seed(static_cast<std::uint64_t>(k))));
  }
  vision::TagDetector det(tl.detector);
  std::size_t found = 0, n = 0;
  long full = 0;
  for (auto _ : state) {
    const std::size_t i = n++ % 38;  // 0..19, then 18..1: back and forth, no jump
    vision::DetectionStats stats;
    const auto obs = det.track(frames[i < 20 ? i : 38 - i], &tl.camera, &stats);
    found += obs.size();
    full += stats.full_frame ? 1 : 0;
    benchmark::DoNotOptimize(obs.data());
  }
  state.counters["tags"] = n ? static_cast<double>(found) / static_cast<double>(n) : 0.0;
  state.counters["full"] = n ? static_cast<double>(full) / static_cast<double>(n) : 0.0;
}

BENCHMARK(BM_DetectTankLine)->Name("BM_Detect/tank_line")->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK(BM_DetectTankLineStream)->Name("BM_Detect/tank_line_stream")->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Render, clear, CameraSimParams::clear_water(), true, true)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Render, harbour, harbour(), true, true)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Scene, all, harbour(), true, true)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Scene, no_net, harbour(), false, true)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Scene, no_tags, harbour(), true, false)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Scene, background_only, harbour(), false, false)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK(BM_Sensor)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Detect, clear, CameraSimParams::clear_water())->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Detect, harbour, harbour())->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the target states
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
