// The onboard stack's fault detection (onboard/sensor_health.hpp) on synthetic streams, and the
// allocator's reallocation around a failed thruster (model/thruster_allocation.hpp).
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "netpen/io/yaml_node.hpp"
#include "netpen/model/thruster_allocation.hpp"
#include "netpen/model/vehicle_params.hpp"
#include "netpen/onboard/sensor_health.hpp"

namespace netpen::onboard {
namespace {

model::VehicleParams vehicle() { return model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) + "/vehicles/bluerov2.yaml"); }

// Telemetry as a healthy ESC would read it: the commanded thrust through a first-order lag (the
// plant's spin-up, 0.1 s), thrust ~ rpm^2, plus noise; thruster `dead` reads noise only.
struct EscStream {
  model::T200 t200;
  double rpm_max = 3500.0;
  int dead = -1;
  std::array<double, kThrusterCount> thrust{};
  std::mt19937_64 rng{3};
  EscTelemetry step(const ThrusterCommands& c, Time stamp, double dt_s) {
    std::normal_distribution<double> n(0.0, 20.0);
    EscTelemetry m;
    m.stamp = stamp;
    for (int i = 0; i < kThrusterCount; ++i) {
      const auto k = static_cast<std::size_t>(i);
      thrust[k] += (1.0 - std::exp(-dt_s / 0.1)) * (t200.thrust_from_command_N(c[k]) - thrust[k]);
      m.rpm[k] = (i == dead ? 0.0 : rpm_for_thrust(thrust[k], t200, rpm_max)) + n(rng);
    }
    return m;
  }
};

TEST(ThrusterHealth, ADeadThrusterIsMarkedFailedAfterTheConfirmingWindowsAndOnlyIt) {
  const model::VehicleParams v = vehicle();
  ThrusterHealthParams p;  // 0.5 s windows, 2 strikes
  ThrusterHealthMonitor mon(p, v.t200);
  EscStream esc{model::T200(v.t200)};
  esc.dead = 2;
  const ThrusterCommands c{0.4, -0.4, 0.4, -0.4, 0.3, 0.3};
  mon.set_commands(0, c);
  std::vector<int> flagged;
  Time flagged_at = -1;
  for (int k = 0; k <= 30; ++k) {  // 10 Hz for 3 s
    const Time t = from_seconds(0.1 * k);
    for (int i : mon.add_telemetry(esc.step(c, t, 0.1))) {
      flagged.push_back(i);
      flagged_at = t;
    }
  }
  ASSERT_EQ(flagged, (std::vector<int>{2}));
  EXPECT_NEAR(to_seconds(flagged_at), 1.0, 1e-9);  // the end of the second 0.5 s window
  EXPECT_TRUE(mon.failed()[2]);
  for (int i : {0, 1, 3, 4, 5}) EXPECT_FALSE(mon.failed()[static_cast<std::size_t>(i)]) << i;
  EXPECT_NEAR(mon.last_ratio()[0], 1.0, 0.1);
}

TEST(ThrusterHealth, HealthyThrustersWithChangingCommandsAreNeverFlagged) {
  const model::VehicleParams v = vehicle();
  ThrusterHealthMonitor mon(ThrusterHealthParams{}, v.t200);
  EscStream esc{model::T200(v.t200)};
  // Commands that swing between directions at 0.5 Hz (the lag costs a little, never 70 %).
  for (int k = 0; k < 600; ++k) {
    const double t_s = 0.1 * k;
    ThrusterCommands c;
    for (int i = 0; i < kThrusterCount; ++i) c[static_cast<std::size_t>(i)] = 0.6 * std::sin(M_PI * t_s + i);
    mon.set_commands(from_seconds(t_s), c);
    EXPECT_TRUE(mon.add_telemetry(esc.step(c, from_seconds(t_s), 0.1)).empty()) << t_s;
  }
}

TEST(ThrusterHealth, IdleThrustersAreNotJudgedAndBadSamplesAreCounted) {
  const model::VehicleParams v = vehicle();
  ThrusterHealthMonitor mon(ThrusterHealthParams{}, v.t200);
  mon.set_commands(0, {0.02, 0, 0, 0, 0, 0});  // inside the deadband: nothing is expected to spin
  EscTelemetry zero;
  for (int k = 0; k < 50; ++k) {
    zero.stamp = from_seconds(0.1 * k);
    EXPECT_TRUE(mon.add_telemetry(zero).empty());
  }
  EXPECT_TRUE(std::isnan(mon.last_ratio()[0]));
  EscTelemetry bad;
  bad.stamp = from_seconds(10);
  bad.rpm[3] = std::nan("");
  mon.add_telemetry(bad);
  zero.stamp = from_seconds(1);  // older than the last one
  mon.add_telemetry(zero);
  EXPECT_EQ(mon.rejected(), 2);
  mon.mark_failed(4);
  EXPECT_TRUE(mon.failed()[4]);
  EXPECT_THROW(mon.mark_failed(6), std::out_of_range);
}

TEST(DepthStuck, RepeatedRawValuesAreCaughtAtTheNthSample) {
  DepthStuckDetector d(5, 0.0);
  DepthSample m;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 0.002);
  for (int k = 0; k < 200; ++k) {  // a live sensor: never
    m.depth_m = 0.3 + n(rng);
    EXPECT_FALSE(d.stuck(m, 0.0));
  }
  m.depth_m = 0.31;
  for (int k = 1; k <= 8; ++k) EXPECT_EQ(d.stuck(m, 0.0), k >= 5) << k;
  m.depth_m = 0.3100001;
  EXPECT_FALSE(d.stuck(m, 0.0));  // changing again
  // With a speed condition (a quantised sensor at rest may repeat): only while the estimate moves.
  DepthStuckDetector q(3, 0.05);
  m.depth_m = 0.2;
  for (int k = 0; k < 6; ++k) EXPECT_FALSE(q.stuck(m, 0.01));
  EXPECT_TRUE(q.stuck(m, 0.08));
  EXPECT_FALSE(DepthStuckDetector(0, 0.0).stuck(m, 1.0));  // off
}

TEST(FrameFreeze, AnIdenticalImageIsFrozenAOneByteChangeIsNot) {
  FrameFreezeDetector f;
  ImageU8 a;
  a.width = 7;
  a.height = 3;  // 21 bytes: the 8-byte loop and the tail
  a.pixels.resize(21);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) a.pixels[i] = static_cast<std::uint8_t>(i * 13);
  EXPECT_FALSE(f.frozen(a));
  EXPECT_TRUE(f.frozen(a));
  ImageU8 b = a;
  b.pixels[20] ^= 1;  // the tail byte
  EXPECT_FALSE(f.frozen(b));
  ImageU8 c = b;
  c.pixels[3] ^= 1;  // inside a word
  EXPECT_FALSE(f.frozen(c));
  EXPECT_TRUE(f.frozen(c));
  EXPECT_NE(image_hash(a), image_hash(b));
}

TEST(HealthParams, ParsesAndRejectsWithFileLineKey) {
  const auto parse = [](const std::string& text) {
    return parse_health_params(io::YamlNode::parse_string(text, "p.yaml").at("health"));
  };
  const HealthParams p = parse("health:\n  imu_timeout_s: 0.5\n  thrusters: {window_s: 1.0, reallocate: false}\n");
  EXPECT_EQ(p.imu_timeout_s, 0.5);
  EXPECT_EQ(p.thrusters.window_s, 1.0);
  EXPECT_FALSE(p.thrusters.reallocate);
  EXPECT_TRUE(p.reject_frozen_frames);
  const auto err = [&](const std::string& text) -> std::string {
    try {
      parse(text);
    } catch (const io::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(err("health:\n  imu_timeout_s: -1\n").find("p.yaml:2: health.imu_timeout_s: "), std::string::npos);
  EXPECT_NE(err("health:\n  depth_stuck_samples: 1\n").find("p.yaml:2: health.depth_stuck_samples: must be 0"),
            std::string::npos);
  EXPECT_NE(err("health:\n  thrusters:\n    failed_ratio: 1.0\n").find("p.yaml:3: health.thrusters.failed_ratio: "),
            std::string::npos);
  EXPECT_NE(err("health:\n  bogus: 1\n").find("health.bogus"), std::string::npos);
}

// ---- reallocation ---------------------------------------------------------------------------

TEST(Reallocation, AnyOneOfTheSixThrustersCanFailAndTheRestStillMakeXYZN) {
  const model::VehicleParams v = vehicle();
  const model::ThrustAllocator full(v.geometry, v.t200, v.allocation);
  for (int dead = 0; dead < kThrusterCount; ++dead) {
    model::AllocatorParams ap = v.allocation;
    ap.failed[static_cast<std::size_t>(dead)] = true;
    const model::ThrustAllocator a(v.geometry, v.t200, ap);
    // A wrench well inside the reduced envelope is reproduced exactly, without the dead thruster.
    const Wrench4 tau(3.0, -2.0, 4.0, 0.5);
    const model::Allocation r = a.allocate_detailed(tau);
    EXPECT_EQ(r.thrust_N[static_cast<std::size_t>(dead)], 0.0) << dead;
    EXPECT_EQ(r.commands[static_cast<std::size_t>(dead)], 0.0) << dead;
    EXPECT_LT((a.wrench_from_thrusts_N(r.thrust_N) - tau).norm(), 1e-9) << dead;
    EXPECT_FALSE(r.saturated) << dead;
    // The pseudo-inverse is still a right inverse of B.
    EXPECT_TRUE((a.matrix() * a.pseudo_inverse()).isApprox(Eigen::Matrix4d::Identity(), 1e-12)) << dead;
    // Losing a thruster can only shrink the envelope.
    for (int k = 0; k < 4; ++k) {
      EXPECT_LE(a.max_wrench()[k], full.max_wrench()[k] + 1e-9) << dead << " axis " << k;
      EXPECT_GE(a.min_wrench()[k], full.min_wrench()[k] - 1e-9) << dead << " axis " << k;
    }
    // The full allocator would ask the dead thruster for thrust: the reallocation is needed.
    EXPECT_GT(std::abs(full.allocate_detailed(tau).thrust_N[static_cast<std::size_t>(dead)]), 0.01) << dead;
  }
}

TEST(Reallocation, TwoVerticalsOutLeaveNoHeaveAndAreRejected) {
  const model::VehicleParams v = vehicle();
  model::AllocatorParams ap = v.allocation;
  ap.failed[4] = ap.failed[5] = true;
  try {
    model::ThrustAllocator a(v.geometry, v.t200, ap);
    FAIL() << "rank 3 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("without the failed thrusters"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace netpen::onboard
