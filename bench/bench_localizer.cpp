// bench_localizer: mapping::Localizer::localize on frames with exactly 4 visible tags (0.3 px
// noise, plumb-bob camera), in sequence so the previous estimate warm-starts each frame, as at the
// camera rate. Target (issue 4): <= 0.5 ms per frame. Covariance included. BM_LocalizeFourTagsCold:
// the same frames with the previous estimate forgotten each time (reset()), i.e. the full IPPE
// hypothesis search of a first frame or a relocalisation.
#include <random>

#include <benchmark/benchmark.h>

#include "netpen/core/angles.hpp"
#include "netpen/mapping/localizer.hpp"
#include "synthetic.hpp"

namespace {

using namespace netpen;

void run(benchmark::State& state, bool cold) {
  mapping::TagMap map;
  map.bodies.push_back(mapping::MapBody{"map", true, {}});
  for (int i = 0; i < 4; ++i) {
    mapping::MapTag t;
    t.id = i;
    t.size_m = 0.12;
    t.X_WT = mapping::testing::wall_tag_pose(Eigen::Vector3d(2.0, -0.25 + 0.5 * (i % 2), 1.0 + 0.3 * (i / 2)),
                                                  Eigen::Vector3d(-1, 0, 0));
    map.bodies.front().tags.push_back(t);
  }
  const vision::CameraModel cam = mapping::testing::make_camera();
  std::mt19937 rng(1);
  std::vector<DetectionFrame> frames;
  for (int k = 0; k < 200; ++k) {
    const Pose3 T = make_pose(rotation_from_rpy(0.02, -0.01, deg_to_rad(2.0 * std::sin(0.05 * k))),
                              Eigen::Vector3d(0.9 + 0.001 * k, 0.02 * std::sin(0.03 * k), 1.15));
    DetectionFrame f = mapping::testing::observe_frame(cam, T, map, 0.3, rng, static_cast<Time>(k) * 50'000'000);
    if (f.tags.size() != 4) {
      state.SkipWithError("scene does not show 4 tags");
      return;
    }
    frames.push_back(f);
  }
  mapping::Localizer loc(map, {cam},
                         mapping::load_localizer_params(NETPEN_CONFIG_DIR "/mapping/localizer.yaml"));
  std::size_t i = 0;
  Time t = 0;
  for (auto _ : state) {
    DetectionFrame f = frames[i++ % frames.size()];
    f.capture_stamp = t;
    t += 50'000'000;
    if (cold) loc.reset();
    auto m = loc.localize(f);
    benchmark::DoNotOptimize(m);
  }
  state.counters["tags_used_per_frame"] =
      static_cast<double>(loc.stats().tags_used) / static_cast<double>(std::max<long>(1, loc.stats().frames_localized));
  state.counters["localized_fraction"] =
      static_cast<double>(loc.stats().frames_localized) / static_cast<double>(std::max<long>(1, loc.stats().frames));
}
void BM_LocalizeFourTags(benchmark::State& state) { run(state, false); }
void BM_LocalizeFourTagsCold(benchmark::State& state) { run(state, true); }
BENCHMARK(BM_LocalizeFourTags)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LocalizeFourTagsCold)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
