// The EKF's hot path: one IMU prediction plus one correction, as the SIL runner calls them.
// Target (issue 5): <= 5 us for one predict + one update.
#include <benchmark/benchmark.h>

#include <cmath>

#include "netpen/estimation/ekf.hpp"
#include "netpen/estimation/ekf_params.hpp"

namespace {

using namespace netpen;
using namespace netpen::estimation;

EkfParams bench_params() {
  EkfParams p = load_ekf_params(NETPEN_CONFIG_DIR "/estimators/ekf.yaml");
  p.gravity_alignment.enabled = false;  // keep the measured work to exactly one update
  p.rig_pose.rejection_threshold = 1e9;
  p.depth.rejection_threshold = 1e9;
  p.dvl.rejection_threshold = 1e9;
  return p;
}

// A vehicle at rest with small deterministic motion in the readings, so nothing is degenerate.
ImuSample imu_at(Time t) {
  ImuSample m;
  m.stamp = t;
  const double s = to_seconds(t);
  m.gyro_rad_s = Eigen::Vector3d(0.01 * std::sin(s), 0.01 * std::cos(s), 0.02);
  m.accel_m_s2 = Eigen::Vector3d(0.02 * std::sin(s), 0.0, -9.81);
  return m;
}

RigPoseMeasurement pose_at(Time t) {
  RigPoseMeasurement m;
  m.capture_stamp = m.delivery_stamp = t;
  m.X_WG = make_pose(rotation_from_rpy(0.0, 0.0, 0.02 * to_seconds(t)), Eigen::Vector3d(1.0, 2.0, 0.3));
  m.covariance = Matrix6d::Identity() * 1e-4;
  return m;
}

template <typename Update>
void run(benchmark::State& state, Update update) {
  Ekf ekf(bench_params());
  ekf.initialize(make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.0, 2.0, 0.3)), 0);
  const Time dt = period_from_hz(200.0);
  Time t = 0;
  for (auto _ : state) {
    t += dt;
    ekf.add_imu(imu_at(t));
    update(ekf, t);
    benchmark::DoNotOptimize(ekf.error_covariance().data());
  }
  state.counters["resets"] = static_cast<double>(ekf.stats().resets);
}

void BM_ImuPredictOnly(benchmark::State& state) {
  run(state, [](Ekf&, Time) {});
}

void BM_ImuPredictPlusRigPose6Dof(benchmark::State& state) {
  run(state, [](Ekf& ekf, Time t) { ekf.add_rig_pose(pose_at(t)); });
}

void BM_ImuPredictPlusDepth(benchmark::State& state) {
  run(state, [](Ekf& ekf, Time t) {
    DepthSample d;
    d.stamp = t;
    d.depth_m = 0.3;
    ekf.add_depth(d);
  });
}

void BM_ImuPredictPlusDvl(benchmark::State& state) {
  run(state, [](Ekf& ekf, Time t) {
    DvlSample d;
    d.stamp = t;
    d.valid = true;
    ekf.add_dvl(d);
  });
}

// A pose 150 ms late: roll back ~30 IMU entries and replay them (the camera's real case).
void BM_ImuPredictPlusRigPoseLate150ms(benchmark::State& state) {
  Ekf ekf(bench_params());
  ekf.initialize(make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1.0, 2.0, 0.3)), 0);
  const Time dt = period_from_hz(200.0);
  Time t = 0;
  for (int k = 0; k < 100; ++k) ekf.add_imu(imu_at(t += dt));
  for (auto _ : state) {
    t += dt;
    ekf.add_imu(imu_at(t));
    RigPoseMeasurement m = pose_at(t - netpen::from_seconds(0.150));
    m.delivery_stamp = t;
    ekf.add_rig_pose(m);
    benchmark::DoNotOptimize(ekf.error_covariance().data());
  }
}

}  // namespace

BENCHMARK(BM_ImuPredictOnly);
BENCHMARK(BM_ImuPredictPlusRigPose6Dof);
BENCHMARK(BM_ImuPredictPlusDepth);
BENCHMARK(BM_ImuPredictPlusDvl);
BENCHMARK(BM_ImuPredictPlusRigPoseLate150ms);
BENCHMARK_MAIN();
