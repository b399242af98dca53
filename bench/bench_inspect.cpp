// inspect::NetInspector per frame at the tank camera's resolution (640 x 480): sea-cage frames from
// the camera renderer at 1 m (the mesh resolved) with a 10 cm hole in view and with none, and at 2 m
// (not resolved: the early exit), plus the renderer's own cost with damage in view against none
// (docs/inspection.md, "Speed"). The goal of issue 21: at most 3 ms per frame added onboard.
#include <algorithm>
#include <vector>

#include <benchmark/benchmark.h>

#include "netpen/core/net_frame.hpp"
#include "netpen/inspect/net_inspector.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sim_world.hpp"

namespace {

using namespace netpen;

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

struct Scene {
  sim::SimWorld sw = sim::load_sim_world("sea-cage");
  Pose3 X_WC;
  sim::WorldSpec world;
};

Pose3 look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return make_pose(R, eye);
}

Scene scene(double range_m, double hole_m) {
  Scene s;
  s.world = s.sw.world;
  s.world.net_damage.clear();
  const NetFrame f(s.world.net.polygon_W_m, s.world.net.top_depth_m, s.world.net.bottom_depth_m);
  const double arc = f.panel_start_arc_m(3) + 0.5 * f.panel_length_m(3), depth = 3.5;
  if (hole_m > 0.0) {
    sim::NetDamage d;
    d.kind = NetDamageKind::kHole;
    d.arc_m = arc;
    d.depth_m = depth;
    d.size_m = hole_m;
    s.world.net_damage.push_back(d);
  }
  const Eigen::Vector3d p = f.point_W_m(arc, depth);
  const Eigen::Vector2d n = f.inward_normal(3);
  s.X_WC = look_at(p + range_m * Eigen::Vector3d(n.x(), n.y(), 0.0), p);
  return s;
}

ImageU8 frame(double range_m, double hole_m) {
  const Scene s = scene(range_m, hole_m);
  const sim::CameraRenderer r(s.world, s.sw.cameras.front(), s.sw.camera_sim);
  return r.render(s.X_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1);
}

void BM_Inspect(benchmark::State& state, double range_m, double hole_m) {
  const ImageU8 im = frame(range_m, hole_m);
  inspect::NetInspector insp{inspect::NetInspectorParams{}};
  inspect::InspectHint hint;
  hint.mesh_pitch_px = 381.36 * 0.0275 / range_m;
  std::size_t detections = 0;
  bool resolved = false;
  for (auto _ : state) {
    const auto f = insp.inspect(im, 0, hint);
    detections = f.detections.size();
    resolved = f.net_resolved;
    benchmark::DoNotOptimize(detections);
  }
  state.counters["detections"] = static_cast<double>(detections);
  state.counters["resolved"] = resolved ? 1.0 : 0.0;
}

void BM_InspectNoHint(benchmark::State& state) {
  const ImageU8 im = frame(1.0, 0.1);
  inspect::NetInspector insp{inspect::NetInspectorParams{}};
  for (auto _ : state) benchmark::DoNotOptimize(insp.inspect(im, 0).detections.size());
}

void BM_RenderSeaCage(benchmark::State& state, double hole_m) {
  const Scene s = scene(1.0, hole_m);
  const sim::CameraRenderer r(s.world, s.sw.cameras.front(), s.sw.camera_sim);
  for (auto _ : state) benchmark::DoNotOptimize(r.render(s.X_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 1).pixels.data());
}

}  // namespace

BENCHMARK_CAPTURE(BM_Inspect, sea_cage_1m_hole, 1.0, 0.1)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Inspect, sea_cage_1m_clean, 1.0, 0.0)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_Inspect, sea_cage_2m_unresolved, 2.0, 0.1)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK(BM_InspectNoHint)->Name("BM_Inspect/sea_cage_1m_hole_no_hint")->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_RenderSeaCage, damage_in_view, 0.3)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_CAPTURE(BM_RenderSeaCage, no_damage, 0.0)->Unit(benchmark::kMillisecond)->ComputeStatistics("min", min_of);
BENCHMARK_MAIN();
