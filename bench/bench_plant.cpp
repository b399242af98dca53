// 6-DoF RK4 truth-plant steps per second on one core (target >= 1,000,000 steps/s, i.e. 1000x real
// time at 1 kHz). Each step: 4 RK4 stages + 1 derivative for the IMU accelerations, thruster lag on.
#include <benchmark/benchmark.h>

#include "netpen/model/vehicle_params.hpp"
#include "netpen/sim/plant.hpp"

namespace {

void BM_PlantStep1kHz(benchmark::State& state) {
  const auto vehicle = netpen::model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) + "/vehicles/bluerov2.yaml");
  netpen::sim::TruthState x0;
  x0.p_WB_m.z() = 1.0;
  netpen::sim::Plant plant(vehicle, netpen::sim::PlantParams{}, x0);
  const netpen::ThrusterCommands c{-0.5, -0.4, 0.6, 0.5, 0.2, 0.25};
  const Eigen::Vector3d current(0.1, -0.05, 0.0);
  const netpen::Vector6d ext = netpen::Vector6d::Zero();
  for (auto _ : state) {
    plant.step(c, current, ext, 1e-3);
    benchmark::DoNotOptimize(plant.state().v_B_m_s.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["realtime_x_at_1kHz"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PlantStep1kHz);

void BM_AllocatorAllocate(benchmark::State& state) {
  const auto vehicle = netpen::model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) + "/vehicles/bluerov2.yaml");
  const netpen::model::ThrustAllocator alloc(vehicle.geometry, vehicle.t200, vehicle.allocation);
  netpen::Wrench4 tau(40.0, -20.0, 15.0, 3.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(alloc.allocate(tau));
    tau[0] = -tau[0];
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AllocatorAllocate);

}  // namespace

BENCHMARK_MAIN();
