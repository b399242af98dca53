// The per-sample path allocates nothing: the history is a preallocated ring buffer and every
// matrix is fixed-size. Counted by replacing the global allocation functions in this test
// program only.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "netpen/estimation/ekf.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace netpen::estimation {
namespace {

TEST(EkfAllocation, SteadyStateFusionDoesNotAllocate) {
  EkfParams p;
  p.history_length_s = 0.5;
  p.history_capacity = 400;
  Ekf ekf(p);
  ekf.initialize(make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 0.3)), 0);
  const Time dt = period_from_hz(200.0);
  auto step = [&](Time t) {
    ImuSample m;
    m.stamp = t;
    m.accel_m_s2 = Eigen::Vector3d(0.01, 0.0, -9.81);
    m.gyro_rad_s = Eigen::Vector3d(0.0, 0.0, 0.01);
    ekf.add_imu(m);
    DepthSample d;
    d.stamp = t + 1000;
    d.depth_m = 0.3;
    ekf.add_depth(d);
    DvlSample v;
    v.stamp = t + 2000;
    v.valid = true;
    ekf.add_dvl(v);
    RigPoseMeasurement r;
    r.capture_stamp = t - from_seconds(0.1);  // late: exercises the rollback too
    r.delivery_stamp = t;
    r.X_WG = make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 0.3));
    r.covariance = Matrix6d::Identity() * 1e-4;
    ekf.add_rig_pose(r);
    (void)ekf.state();
  };
  Time t = 0;
  for (int k = 0; k < 400; ++k) step(t += dt);  // fill the history, record the init event
  const long before = g_allocations.load();
  for (int k = 0; k < 400; ++k) step(t += dt);
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(ekf.stats().resets, 0);
  EXPECT_GT(ekf.stats().of(Sensor::kRigPose).delayed, 300);
}

}  // namespace
}  // namespace netpen::estimation
