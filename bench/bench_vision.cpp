// Per-frame cost of the simulated camera and of the AprilTag front end, 640x480, four visible tags,
// one core (OpenCV's thread pool is set to one thread; the detector runs with threads = 1).
//   render/clear      geometry only: clear water, no blur, no noise
//   render/harbour    every effect on (harbour water, lamps, forward scatter, defocus, motion blur,
//                     vignetting, shot + read noise)
//   scene, sensor     the two stages of render/harbour
//   scene/no_net, scene/no_tags   the scene stage with parts of the world removed (where time goes)
//   detect/clear, detect/harbour  vision::TagDetector (defaults: decimate 2, refine_edges) on those frames
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/vision/tag_detector.hpp"

namespace {

using namespace netpen;
using namespace netpen::sim;

const Eigen::Vector3d kZero = Eigen::Vector3d::Zero();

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
  for (auto& t : w.tags) t.T_W_tag.translation().x() -= 0.11;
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

BENCHMARK_CAPTURE(BM_Render, clear, CameraSimParams::clear_water(), true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, harbour, harbour(), true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Scene, all, harbour(), true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Scene, no_net, harbour(), false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Scene, no_tags, harbour(), true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Scene, background_only, harbour(), false, false)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Sensor)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, clear, CameraSimParams::clear_water())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Detect, harbour, harbour())->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the target states
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
