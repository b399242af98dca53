// bench_control: one controller step (issue 7 target: NFC step <= 1 us). The limiter is the vehicle's
// allocator in the "with allocator limit" variants, as in a SIL run; "unlimited" isolates the law.
#include <vector>

#include <benchmark/benchmark.h>

#include "netpen/control/load.hpp"
#include "netpen/model/thruster_allocation.hpp"

namespace {

using namespace netpen;

NavState state_at(int k) {
  NavState s;
  s.valid = true;
  s.p_WB_m = Eigen::Vector3d(0.6 + 1e-4 * (k % 7), -0.8 + 1e-3 * (k % 11), 0.3);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * (k % 5), Eigen::Vector3d::UnitZ()));
  s.v_B_m_s = Eigen::Vector3d(0.001, 0.1, 0.0);
  s.w_B_rad_s = Eigen::Vector3d(0, 0, 0.002);
  return s;
}

Reference ref_at(int k) {
  Reference r;
  r.eta_d = Vector4d(0.6, -0.8 + 1e-3 * (k % 11), 0.3, 0.0);
  r.eta_dot_d = Vector4d(0.0, 0.1, 0.0, 0.0);
  return r;
}

control::WrenchLimiter allocator_limiter() {
  const model::ThrustAllocator a(model::ThrusterGeometry::bluerov2_standard(), model::T200Params::blue_robotics_16v());
  return control::WrenchLimiter::from_allocator(a);
}

void run(benchmark::State& st, const std::string& name, const control::WrenchLimiter& lim) {
  auto c = control::load_controller(control::resolve_controller(name), lim);
  // Inputs are precomputed so that only the controller step is timed.
  std::vector<NavState> states;
  std::vector<Reference> refs;
  for (int k = 0; k < 64; ++k) {
    states.push_back(state_at(k));
    refs.push_back(ref_at(k));
  }
  std::size_t k = 0;
  for (auto _ : st) {
    const control::ControlOutput out = c->compute(states[k], refs[k], 0.02);
    benchmark::DoNotOptimize(out);
    k = (k + 1) & 63u;
  }
}

void BM_NfcStep_Unlimited(benchmark::State& st) { run(st, "nfc", control::WrenchLimiter::unlimited()); }
void BM_NfcStep_WithAllocatorLimit(benchmark::State& st) { run(st, "nfc", allocator_limiter()); }
void BM_NfcDobStep_WithAllocatorLimit(benchmark::State& st) { run(st, "nfc-dob", allocator_limiter()); }
void BM_PidStep_WithAllocatorLimit(benchmark::State& st) { run(st, "pid", allocator_limiter()); }
void BM_StsmcStep_WithAllocatorLimit(benchmark::State& st) { run(st, "stsmc", allocator_limiter()); }

BENCHMARK(BM_NfcStep_Unlimited);
BENCHMARK(BM_NfcStep_WithAllocatorLimit);
BENCHMARK(BM_NfcDobStep_WithAllocatorLimit);
BENCHMARK(BM_PidStep_WithAllocatorLimit);
BENCHMARK(BM_StsmcStep_WithAllocatorLimit);

}  // namespace

BENCHMARK_MAIN();
