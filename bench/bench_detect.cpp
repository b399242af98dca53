// TagDetector per-frame time at 640x480 with 4 visible tags over net-like clutter, one thread.
// Target (issue 3): detect <= 3 ms; issue 8 (closed-loop RTF >= 10) needs ~2 ms on tank-line frames.
//   Detect640x480_4Tags_*   synthetic reference scenes (tests/vision/synthetic_tag.hpp): clean, and
//                           a dense net mesh with sensor noise, at decimate 2 and 1
//   TankLine/*              40 consecutive frames of `netpen run --scenario tank-line`'s pass, rendered
//                           by sim::CameraRenderer from config/scenarios/tank-line.yaml (the net fills
//                           the view, 4 tags), vehicle 0.5 m off the net swaying at 0.1 m/s, 20 Hz.
//                           Frames are replayed forwards and backwards so that track() sees a
//                           continuous stream. Settings:
//                             full        detect(), the scenario's settings (decimate 2, refine_edges)
//                             full_quad   detect() with the quad pre-filter of config/detectors/fast.yaml
//                             roi         track() with roi_tracking on (defaults: full frame every 10)
//                             roi_quad    both (config/detectors/fast.yaml)
//                             roi_quad_subpixel   the same with subpixel_refine (its cost)
//   Harbour/*               20 frames of bench_vision's harbour-water net scene, same four settings
//   Counters: tags (mean per frame), full (fraction of frames searched whole), px (mean searched px).
#include <cstdlib>
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/sim/world.hpp"
#include "netpen/vision/tag_detector.hpp"
#include "synthetic_tag.hpp"

namespace {

using netpen::vision::testing::facing_pose;

const std::vector<netpen::vision::testing::SceneTag>& tags() {
  static const std::vector<netpen::vision::testing::SceneTag> t{{1, 0.12, facing_pose(-0.35, -0.2, 1.2, 5, 20)},
                                                                {2, 0.12, facing_pose(0.35, -0.2, 1.3, -10, -25)},
                                                                {3, 0.12, facing_pose(-0.3, 0.25, 1.1, 30, 10)},
                                                                {4, 0.12, facing_pose(0.3, 0.25, 1.4, 0, 35)}};
  return t;
}

// The same four tags on a uniform background, without noise: libapriltag's best case.
const cv::Mat& clean_scene() {
  static const cv::Mat img =
      netpen::vision::testing::render_tags(netpen::vision::testing::pinhole_640x480(381.36), tags(), "tag36h11", 4, 120);
  return img;
}

const cv::Mat& scene() {
  static const cv::Mat img = [] {
    const auto cam = netpen::vision::testing::pinhole_640x480(381.36);  // the sim camera's 80 deg FOV
    cv::Mat base(480, 640, CV_8UC1, cv::Scalar(90));
    // A net mesh: a grid of thin bright twines, so that the quad search sees clutter.
    for (int x = 0; x < 640; x += 11) cv::line(base, {x, 0}, {x + 40, 479}, cv::Scalar(150), 1, cv::LINE_AA);
    for (int y = 0; y < 480; y += 11) cv::line(base, {0, y}, {639, y + 30}, cv::Scalar(150), 1, cv::LINE_AA);
    cv::Mat img = netpen::vision::testing::render_tags(cam, tags(), "tag36h11", 4, 200, base);
    cv::Mat noise(img.size(), CV_16SC1);
    cv::theRNG().state = 7;
    cv::randn(noise, 0, 4);
    cv::Mat out;
    img.convertTo(out, CV_16SC1);
    out += noise;
    out.convertTo(out, CV_8UC1);
    return out;
  }();
  return img;
}

void run(benchmark::State& state, double decimate, const cv::Mat& img) {
  netpen::vision::TagDetectorParams p;
  p.decimate = decimate;
  p.threads = 1;
  const netpen::vision::TagDetector det(p);
  std::size_t found = 0;
  for (auto _ : state) {
    auto obs = det.detect(img);
    found = obs.size();
    benchmark::DoNotOptimize(obs);
  }
  state.counters["tags"] = static_cast<double>(found);
  if (found != 4) state.SkipWithError("expected 4 tags");
}

void BM_Detect640x480_4Tags_Clean_Decimate2(benchmark::State& s) { run(s, 2.0, clean_scene()); }
void BM_Detect640x480_4Tags_NetNoise_Decimate2(benchmark::State& s) { run(s, 2.0, scene()); }
void BM_Detect640x480_4Tags_NetNoise_Decimate1(benchmark::State& s) { run(s, 1.0, scene()); }
void BM_Track640x480_4Tags_NetNoise_Decimate2(benchmark::State& state) {
  netpen::vision::TagDetectorParams p;
  p.roi.enabled = true;
  netpen::vision::TagDetector det(p);
  std::size_t found = 0;
  for (auto _ : state) {
    auto obs = det.track(scene());
    found = obs.size();
    benchmark::DoNotOptimize(obs);
  }
  state.counters["tags"] = static_cast<double>(found);
}

// ---- tank-line frames ----------------------------------------------------------------------

struct TankLineFrames {
  netpen::vision::CameraModel camera;
  std::vector<netpen::ImageU8> frames;
};

const TankLineFrames& tank_line() {
  static const TankLineFrames tl = [] {
    using namespace netpen;
    // tank-line's simulated world (config/worlds/tank.yaml): its world, true camera and renderer.
    const io::YamlNode root = io::YamlNode::load_file(std::filesystem::path(NETPEN_CONFIG_DIR) / "worlds" / "tank.yaml");
    TankLineFrames t{vision::load_camera_file(root.get_path("camera")), {}};
    const sim::CameraSimParams params = sim::parse_camera_sim_params(root.at("camera_sim"));
    const sim::CameraRenderer r(sim::parse_world_spec(root.at("world")), t.camera, params);
    // Level body (FRD) facing the net at y = 0.05 (yaw -90 deg), 0.5 m off it, at 0.3 m depth, swaying
    // along world +x at 0.1 m/s through x = 1.345 .. 1.54 (between two tag columns: 4 tags in view).
    const Eigen::Matrix3d R_CB = t.camera.X_GC().linear().transpose();
    const Eigen::Vector3d v_C = R_CB * Eigen::Vector3d(0.0, 0.1, 0.0);
    for (int k = 0; k < 40; ++k) {
      Pose3 X_WB = Pose3::Identity();
      X_WB.linear() = Eigen::AngleAxisd(deg_to_rad(-90.0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      X_WB.translation() = Eigen::Vector3d(1.345 + 0.005 * k, 0.55, 0.30);
      t.frames.push_back(r.render(X_WB * t.camera.X_GC(), v_C, Eigen::Vector3d::Zero(),
                                  params.frame_seed(static_cast<std::uint64_t>(k))));
    }
    return t;
  }();
  return tl;
}

// The quad pre-filter of config/detectors/fast.yaml (NETPEN_DETECTOR_CONFIG overrides the file).
netpen::vision::QuadThresholdParams fast_quad() {
  static const netpen::vision::QuadThresholdParams q = [] {
    const char* env = std::getenv("NETPEN_DETECTOR_CONFIG");
    const std::filesystem::path file =
        env ? std::filesystem::path(env) : std::filesystem::path(NETPEN_CONFIG_DIR) / "detectors" / "fast.yaml";
    return netpen::vision::parse_tag_detector_params(netpen::io::YamlNode::load_file(file).at("detector")).quad;
  }();
  return q;
}

void BM_TankLine(benchmark::State& state, bool roi, bool quad, bool refine = false) {
  const TankLineFrames& tl = tank_line();
  netpen::vision::TagDetectorParams p;
  p.roi.enabled = roi;
  p.subpixel_refine = refine;
  if (quad) p.quad = fast_quad();
  netpen::vision::TagDetector det(p);
  const int n = static_cast<int>(tl.frames.size());
  long frames = 0, tags = 0, full = 0, px = 0;
  int k = 0, dir = 1;
  for (auto _ : state) {
    netpen::vision::DetectionStats st;
    auto obs = roi ? det.track(tl.frames[static_cast<std::size_t>(k)], &tl.camera, &st)
                   : det.detect(tl.frames[static_cast<std::size_t>(k)], &tl.camera, &st);
    benchmark::DoNotOptimize(obs.data());
    ++frames, tags += static_cast<long>(obs.size()), full += st.full_frame ? 1 : 0, px += st.searched_pixels;
    if (k + dir < 0 || k + dir >= n) dir = -dir;
    k += dir;
  }
  state.counters["tags"] = static_cast<double>(tags) / static_cast<double>(frames);
  state.counters["full"] = static_cast<double>(full) / static_cast<double>(frames);
  state.counters["px"] = static_cast<double>(px) / static_cast<double>(frames);
  if (tags < 4 * frames) state.SkipWithError("expected 4 tags in every frame");
}

// ---- harbour water --------------------------------------------------------------------------
// bench_vision's worst case (renderer-owned scene, used read-only): a net panel across the view with
// four tags on it, 1.1 m away, harbour water with every optical effect and sensor noise. Checks that
// the fast settings still find the tags when the water takes contrast away.
const std::vector<netpen::ImageU8>& harbour_frames() {
  static const std::vector<netpen::ImageU8> frames = [] {
    using namespace netpen::sim;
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
    WorldSpec w = camera_test::example_world(0.1, false);
    w.net.polygon_W_m = {Eigen::Vector2d(3.9, 0.2), Eigen::Vector2d(3.9, 2.8)};
    w.net.top_depth_m = 0.05;
    w.net.bottom_depth_m = 1.95;
    for (auto& t : w.tags) t.X_WT.translation().x() -= 0.11;
    const CameraRenderer r(w, camera_test::example_camera(true), p);
    std::vector<netpen::ImageU8> out;
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d eye(2.8, 1.4 + 0.005 * k, 0.95);
      out.push_back(r.render(camera_test::look_at(eye, eye + Eigen::Vector3d(1.1, 0.1, 0.05)),
                             Eigen::Vector3d(0.1, 0.05, 0.0), Eigen::Vector3d(0.0, 0.05, 0.02),
                             static_cast<std::uint64_t>(k + 1)));
    }
    return out;
  }();
  return frames;
}

void BM_Harbour(benchmark::State& state, bool roi, bool quad) {
  const auto& frames = harbour_frames();
  netpen::vision::TagDetectorParams p;
  p.roi.enabled = roi;
  if (quad) p.quad = fast_quad();
  netpen::vision::TagDetector det(p);
  const int n = static_cast<int>(frames.size());
  long count = 0, tags = 0, full = 0;
  int k = 0, dir = 1;
  for (auto _ : state) {
    netpen::vision::DetectionStats st;
    auto obs = det.track(frames[static_cast<std::size_t>(k)], nullptr, &st);
    benchmark::DoNotOptimize(obs.data());
    ++count, tags += static_cast<long>(obs.size()), full += st.full_frame ? 1 : 0;
    if (k + dir < 0 || k + dir >= n) dir = -dir;
    k += dir;
  }
  state.counters["tags"] = static_cast<double>(tags) / static_cast<double>(count);
  state.counters["full"] = static_cast<double>(full) / static_cast<double>(count);
}

BENCHMARK(BM_Detect640x480_4Tags_Clean_Decimate2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Track640x480_4Tags_NetNoise_Decimate2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TankLine, full, false, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TankLine, full_quad, false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TankLine, roi, true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TankLine, roi_quad, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_TankLine, roi_quad_subpixel, true, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Harbour, full, false, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Harbour, full_quad, false, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Harbour, roi, true, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Harbour, roi_quad, true, true)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Detect640x480_4Tags_NetNoise_Decimate2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Detect640x480_4Tags_NetNoise_Decimate1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
