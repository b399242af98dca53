// TagDetector per-frame time at 640x480 with 4 visible tags over net-like clutter, one thread.
// Target (issue 3): detect <= 3 ms. Measures the default settings (decimate 2, refine_edges) on a
// clean scene and on one with a dense net mesh and sensor noise, and full resolution on the latter.
#include <random>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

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
BENCHMARK(BM_Detect640x480_4Tags_Clean_Decimate2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Detect640x480_4Tags_NetNoise_Decimate2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Detect640x480_4Tags_NetNoise_Decimate1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
