// Planning hot paths: the Clipper offset of a 50 m cage, planning a two-layer sea-cage inspection,
// sampling the reference, and one FSM step (called at the control rate).
#include <benchmark/benchmark.h>

#include "netpen/planning/mission.hpp"

namespace {

using namespace netpen;
using namespace netpen::planning;

NetBoundary cage() { return NetBoundary::from_circle({0, 0}, 25.0, 0.05, 0.0, 10.0); }

MissionParams cage_params() {
  MissionParams p;
  p.standoff_m = 1.0;
  p.depths_m = {2.0, 5.0};
  p.localization.max_pose_age_s = 1e6;
  return p;
}

void BM_OffsetCage(benchmark::State& state) {
  const NetBoundary net = cage();
  for (auto _ : state) benchmark::DoNotOptimize(offset_inward(net, 1.0));
}
BENCHMARK(BM_OffsetCage)->Unit(benchmark::kMicrosecond);

void BM_PlanCage(benchmark::State& state) {
  const NetBoundary net = cage();
  const OffsetPath path = offset_inward(net, 1.0);
  const MissionParams p = cage_params();
  for (auto _ : state) benchmark::DoNotOptimize(plan_inspection(net, path, p, Vector4d(0, 0, 0, 0), 0));
}
BENCHMARK(BM_PlanCage)->Unit(benchmark::kMicrosecond);

void BM_SampleCage(benchmark::State& state) {
  const NetBoundary net = cage();
  const Trajectory tr = plan_inspection(net, offset_inward(net, 1.0), cage_params(), Vector4d(0, 0, 0, 0), 0);
  double t = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(tr.sample_at(t));
    t += 0.02;
    if (t > tr.duration_s()) t = 0;
  }
}
BENCHMARK(BM_SampleCage);

void BM_MissionStepCage(benchmark::State& state) {
  Mission m(cage(), cage_params());
  MissionInput in;
  in.nav.valid = true;
  in.nav.covariance = 1e-4 * Eigen::Matrix<double, 12, 12>::Identity();
  Time now = 0;
  MissionOutput out;
  for (auto _ : state) {
    in.now = now;
    in.last_pose_stamp = now;
    if (out.reference_valid) {
      in.nav.p_WB_m = out.reference.eta_d.head<3>();
      in.nav.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(out.reference.eta_d[3], Eigen::Vector3d::UnitZ()));
    }
    out = m.step(in);
    now += from_seconds(0.02);
  }
}
BENCHMARK(BM_MissionStepCage);

}  // namespace

BENCHMARK_MAIN();
