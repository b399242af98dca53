// The closed loop end to end: run_mission on tank-line (20 s simulated, seed 1, the world's true tag
// map so that no survey runs first), with the camera pipeline off (threads 1) and on (threads 2).
// Counter realtime_x: simulated seconds per wall second. Issue 20's goals: >= 25 on one core
// (taskset -c 0), >= 40 on two. Same runs either way (test SilCameraPipeline.GivesTheSameRunAsOneThread).
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "netpen/mission/metrics.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sil_runner.hpp"
#include "netpen/mission/sim_environment.hpp"

namespace {

void BM_TankLine20s(benchmark::State& state) {
  const netpen::mission::Scenario sc =
      netpen::mission::load_scenario(std::string(NETPEN_CONFIG_DIR) + "/scenarios/tank-line.yaml");
  const netpen::mapping::TagMap map = netpen::mission::true_tag_map(netpen::mission::true_world(sc, 1).world);
  netpen::mission::RunOptions o;
  o.seed = 1;
  o.duration_s = 20.0;
  o.show_progress = false;
  o.print_events = false;
  o.threads = static_cast<int>(state.range(0));
  double sim_s = 0.0;
  for (auto _ : state) {
    const netpen::mission::RunResult r = netpen::mission::run_mission(sc, map, o);
    sim_s += r.summary["sim_time_s"].get<double>();
    benchmark::DoNotOptimize(r.summary.size());
  }
  state.counters["realtime_x"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TankLine20s)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
