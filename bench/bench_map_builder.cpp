// bench_map_builder: mapping::MapBuilder::build on a synthetic 15,000-frame survey (20 Hz, 750 s)
// of 57 tags on a 1.5 m ring, with IMU and depth, 0.3 px corner noise. The survey is generated
// outside the timed region. Target (issue 4): <= 20 s. Prints the map error against truth too.
#include <cstdio>

#include <benchmark/benchmark.h>

#include "netpen/core/angles.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "synthetic.hpp"

namespace {

using namespace netpen;

void BM_BuildMap15kFrames57Tags(benchmark::State& state) {
  const mapping::TagMap truth = mapping::testing::ring_of_tags(57, 1.5, 0.1, 1.15, 1.45);
  const auto survey = mapping::testing::make_survey(truth, 15000, 20.0, 0.3, 5);
  mapping::MapBuilderParams p =
      mapping::load_map_builder_params(NETPEN_CONFIG_DIR "/mapping/map-builder.yaml");
  p.reference_tag_id = 0;
  p.T_map_reference_tag = truth.find(0)->X_WT;
  mapping::MapBuildReport rep;
  mapping::TagMap map;
  for (auto _ : state) {
    map = mapping::MapBuilder(p).build(survey.rec, &rep);
  }
  double ps = 0, rs = 0;
  for (const auto& t : map.all_tags()) {
    const auto* g = truth.find(t.id);
    ps += (t.X_WT.translation() - g->X_WT.translation()).squaredNorm();
    rs += std::pow(rad_to_deg(Eigen::AngleAxisd(t.X_WT.linear().transpose() * g->X_WT.linear()).angle()), 2);
  }
  const double n = static_cast<double>(map.tag_count());
  state.counters["frames"] = rep.frames;
  state.counters["keyframes"] = rep.keyframes;
  state.counters["tags"] = n;
  state.counters["observations_used"] = rep.observations_used;
  state.counters["position_rms_mm"] = 1e3 * std::sqrt(ps / n);
  state.counters["rotation_rms_deg"] = std::sqrt(rs / n);
  state.counters["reprojection_rms_px"] = rep.reprojection_rms_px;
}
BENCHMARK(BM_BuildMap15kFrames57Tags)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
