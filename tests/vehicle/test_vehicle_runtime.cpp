// VehicleRuntime against a scripted autopilot: MAVLink frames both ways through the real codec and
// parser, no sockets. The autopilot's clock is its boot time, 42 s ahead of the companion's.
#include <gtest/gtest.h>

#include <map>

#include "netpen/mavlink/parser.hpp"
#include "netpen/vehicle/vehicle_runtime.hpp"

using namespace netpen;
using namespace netpen::vehicle;

namespace {

const Time kBootOffset = from_seconds(42.0);

struct FakeAutopilot {
  bool armed = false;
  std::uint32_t mode = 0;  // STABILIZE at boot
  bool heartbeats = true;        // sends its heartbeat
  bool to_gcs = true;            // anything reaches netpen
  bool ack_commands = true;
  std::map<std::uint32_t, int> received;  // per message id
  std::vector<mavlink::CommandLong> commands;
  std::vector<Time> manual_control_times;
  std::uint8_t seq = 0;
  Time next_hb = 0, next_imu = 0, next_press = 0;
  mavlink::Parser from_gcs;
  std::vector<std::vector<std::uint8_t>> outbox;

  template <class Msg>
  void send(const Msg& m) {
    if (!to_gcs) return;
    const auto f = mavlink::encode(mavlink::FrameHeader{seq++, 1, 1}, m);
    outbox.emplace_back(f.view().begin(), f.view().end());
  }
  void receive(const mavlink::Frame& gcs_frame, Time now) {
    const auto wire = to_wire(gcs_frame);
    from_gcs.push(wire.view(), [&](const mavlink::Frame& f) {
      ++received[f.msgid];
      EXPECT_EQ(f.sysid, 255);
      EXPECT_EQ(f.compid, 190);
      const Time vnow = now + kBootOffset;
      if (f.msgid == mavlink::Timesync::kId) {
        mavlink::Timesync t;
        mavlink::decode(f, t);
        if (t.tc1 == 0) {
          mavlink::Timesync a;
          a.tc1 = vnow;
          a.ts1 = t.ts1;
          send(a);
        }
      } else if (f.msgid == mavlink::CommandLong::kId) {
        mavlink::CommandLong c;
        mavlink::decode(f, c);
        commands.push_back(c);
        if (c.command == kCmdDoSetMode) mode = static_cast<std::uint32_t>(c.param2);
        if (c.command == kCmdComponentArmDisarm) armed = c.param1 == 1.0f;
        if (ack_commands) {
          mavlink::CommandAck a;
          a.command = c.command;
          a.result = kMavResultAccepted;
          a.target_system = 255;
          a.target_component = 190;
          send(a);
        }
      } else if (f.msgid == mavlink::ManualControl::kId) {
        manual_control_times.push_back(now);
        mavlink::ManualControl m;
        mavlink::decode(f, m);
        EXPECT_EQ(m.target, 1);
      }
    });
  }
  void step(Time now) {
    const Time vnow = now + kBootOffset;
    if (heartbeats && now >= next_hb) {
      mavlink::Heartbeat hb;
      hb.type = 12;
      hb.autopilot = 3;
      hb.base_mode = static_cast<std::uint8_t>(1 | (armed ? 128 : 0));
      hb.custom_mode = mode;
      send(hb);
      next_hb = now + kNanosecondsPerSecond;
    }
    if (now >= next_imu) {
      mavlink::ScaledImu2 m;
      m.time_boot_ms = static_cast<std::uint32_t>(vnow / 1'000'000);
      m.zacc = -1000;
      send(m);
      next_imu = now + from_seconds(0.02);
    }
    if (now >= next_press) {
      mavlink::ScaledPressure2 p;
      p.time_boot_ms = static_cast<std::uint32_t>(vnow / 1'000'000);
      p.press_abs = 1013.25f;
      send(p);
      next_press = now + from_seconds(0.05);
    }
  }
};

struct Rig {
  onboard::OnboardProfile profile =
      onboard::load_onboard_profile(std::string(NETPEN_CONFIG_DIR) + "/onboard/tank.yaml");
  LinkConfig config = load_link_config(*profile.vehicle_link_path);
  mapping::TagMap map;
  std::unique_ptr<onboard::NavigationStack> stack;
  std::unique_ptr<VehicleRuntime> runtime;
  FakeAutopilot ap;
  mavlink::Parser from_vehicle;

  explicit Rig(RuntimeOptions options, void (*edit)(LinkConfig&) = nullptr) {
    if (edit != nullptr) edit(config);
    map.bodies.push_back({});
    map.bodies[0].tags.push_back(mapping::MapTag{0, 0.08, Pose3::Identity()});
    stack = std::make_unique<onboard::NavigationStack>(profile, map, onboard::make_controller(profile));
    runtime = std::make_unique<VehicleRuntime>(config, *stack, options);
  }
  // Runs [from, to) in 10 ms steps.
  void run(double from_s, double to_s) {
    for (Time t = from_seconds(from_s); t < from_seconds(to_s); t += from_seconds(0.01)) {
      ap.step(t);
      for (const auto& bytes : ap.outbox) {
        from_vehicle.push(bytes, [&](const mavlink::Frame& f) { runtime->on_mavlink(f, t); });
      }
      ap.outbox.clear();
      for (const mavlink::Frame& f : runtime->tick(t)) ap.receive(f, t);
    }
  }
  double first(const std::string& kind) const {
    for (const Event& e : runtime->events().events()) {
      if (e.kind == kind) return to_seconds(e.stamp);
    }
    return -1.0;
  }
};

}  // namespace

TEST(VehicleRuntime, StartupSyncsTheClockRequestsStreamsSetsManualArmsAndFlies) {
  Rig rig(RuntimeOptions{.arm = true});
  rig.run(0.0, 3.0);
  EXPECT_EQ(rig.runtime->phase(), RuntimePhase::kRunning);
  EXPECT_TRUE(rig.ap.armed);
  EXPECT_EQ(rig.ap.mode, kModeManual);
  // Six stream intervals, then the mode, then the arm, in that order.
  ASSERT_EQ(rig.ap.commands.size(), 8u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(rig.ap.commands[static_cast<std::size_t>(i)].command, kCmdSetMessageInterval);
  EXPECT_EQ(rig.ap.commands[0].param1, static_cast<float>(mavlink::ScaledImu2::kId));
  EXPECT_EQ(rig.ap.commands[0].param2, 10000.0f);  // 100 Hz, the shipped link file's imu rate
  EXPECT_EQ(rig.ap.commands[6].command, kCmdDoSetMode);
  EXPECT_EQ(rig.ap.commands[7].command, kCmdComponentArmDisarm);
  // The clock: offset 42 s, within the (zero here) round trip of a 10 ms step.
  EXPECT_TRUE(rig.runtime->clock().synced());
  EXPECT_NEAR(static_cast<double>(rig.runtime->clock().offset_ns()), static_cast<double>(kBootOffset), 1e7);
  EXPECT_GT(rig.runtime->sensors().imu_counters().accepted, 100u);
  EXPECT_TRUE(rig.runtime->sensors().surface_calibrated());
  // MANUAL_CONTROL at the command rate (50 Hz) once running.
  EXPECT_GT(rig.ap.manual_control_times.size(), 50u);
  EXPECT_EQ(rig.runtime->failsafe_state(), FailsafeState::kNominal);
  EXPECT_GE(rig.ap.received[mavlink::Heartbeat::kId], 3);
  const nlohmann::json s = rig.runtime->summary();
  EXPECT_EQ(s["commands"]["accepted"], 8);
  EXPECT_EQ(s["phase"], "running");
}

TEST(VehicleRuntime, HeartbeatLossHoldsThenSurfacesThenStopsCommandingOnTheConfiguredTimeline) {
  Rig rig(RuntimeOptions{.arm = true});
  rig.run(0.0, 5.0);
  ASSERT_EQ(rig.runtime->phase(), RuntimePhase::kRunning);
  rig.ap.to_gcs = false;  // the vehicle -> netpen direction dies at 5 s (last heartbeat at 4 s)
  const LinkConfig& c = rig.config;
  const double t_stop = 4.0 + c.failsafe.heartbeat_timeout_s + c.failsafe.hold_s + c.failsafe.surface_s;
  rig.run(5.0, t_stop + 3.0);
  const double hold = rig.first("failsafe_hold");
  EXPECT_NEAR(hold, 4.0 + c.failsafe.heartbeat_timeout_s, 0.02);
  EXPECT_NEAR(rig.first("failsafe_surface"), hold + c.failsafe.hold_s, 0.02);
  EXPECT_NEAR(rig.first("failsafe_stopped"), hold + c.failsafe.hold_s + c.failsafe.surface_s, 0.02);
  EXPECT_EQ(rig.runtime->failsafe_state(), FailsafeState::kStopped);
  // Hold asked for ALT_HOLD, Surface for SURFACE (the vehicle got them; its ACKs did not come back).
  bool alt_hold = false, surface = false;
  for (const auto& cmd : rig.ap.commands) {
    alt_hold = alt_hold || (cmd.command == kCmdDoSetMode && cmd.param2 == 2.0f);
    surface = surface || (cmd.command == kCmdDoSetMode && cmd.param2 == 9.0f);
  }
  EXPECT_TRUE(alt_hold);
  EXPECT_TRUE(surface);
  // No MANUAL_CONTROL after Stopped; neutral ones during Hold.
  ASSERT_FALSE(rig.ap.manual_control_times.empty());
  EXPECT_LE(to_seconds(rig.ap.manual_control_times.back()), rig.first("failsafe_stopped") + 1e-9);
  EXPECT_GT(to_seconds(rig.ap.manual_control_times.back()), rig.first("failsafe_stopped") - 0.05);
}

TEST(VehicleRuntime, DryRunSendsNoManualControlArmOrMode) {
  Rig rig(RuntimeOptions{.arm = true, .dry_run = true});
  rig.run(0.0, 4.0);
  EXPECT_EQ(rig.runtime->phase(), RuntimePhase::kRunning);
  EXPECT_EQ(rig.ap.received[mavlink::ManualControl::kId], 0);
  EXPECT_EQ(rig.ap.received[mavlink::RcChannelsOverride::kId], 0);
  EXPECT_FALSE(rig.ap.armed);
  EXPECT_EQ(rig.ap.mode, 0u);
  ASSERT_EQ(rig.ap.commands.size(), 6u);  // the stream requests only
  for (const auto& cmd : rig.ap.commands) EXPECT_EQ(cmd.command, kCmdSetMessageInterval);
  EXPECT_GT(rig.runtime->counters().dry_run_suppressed, 50u);
  EXPECT_GE(rig.runtime->events().count("dry_run_would_send"), 3u);  // mode, arm, the first sticks
  EXPECT_GT(rig.runtime->counters().control_steps, 100u);
  EXPECT_TRUE(rig.runtime->shutdown(from_seconds(4.0)).empty());
}

TEST(VehicleRuntime, ACommandAckThatNeverComesFailsTheStartupAfterBoundedRetries) {
  Rig rig(RuntimeOptions{.arm = true});
  rig.ap.ack_commands = false;
  rig.run(0.0, 40.0);
  EXPECT_EQ(rig.runtime->phase(), RuntimePhase::kFailed);
  const int attempts = 1 + rig.config.commands.retries;
  // The six stream requests time out (logged, not fatal), then set_mode does and fails the startup.
  EXPECT_EQ(rig.ap.commands.size(), static_cast<std::size_t>(7 * attempts));
  EXPECT_EQ(rig.runtime->events().count("command_timed_out"), 7u);
  EXPECT_EQ(rig.runtime->events().count("startup_failed"), 1u);
  EXPECT_EQ(rig.runtime->events().count("command_cancelled"), 1u);  // the arm never goes
  EXPECT_FALSE(rig.ap.armed);
  EXPECT_EQ(rig.ap.received[mavlink::ManualControl::kId], 0);
  for (const Event& e : rig.runtime->events().events()) {
    if (e.kind == "startup_failed") {
      EXPECT_NE(e.detail.find("set_mode MANUAL timed_out"), std::string::npos);
    }
  }
  EXPECT_GE(rig.ap.received[mavlink::Heartbeat::kId], 39);  // heartbeats go on
}

TEST(VehicleRuntime, RcOverrideModeSendsChannelsAndReleasesThemWhenStopped) {
  Rig rig(RuntimeOptions{.arm = true}, [](LinkConfig& c) {
    c.control_mode = ControlMode::kRcOverride;
    c.failsafe.hold_s = 0.5;
    c.failsafe.surface_s = 0.5;
  });
  rig.run(0.0, 3.0);
  EXPECT_GT(rig.ap.received[mavlink::RcChannelsOverride::kId], 50);
  EXPECT_EQ(rig.ap.received[mavlink::ManualControl::kId], 0);
  rig.ap.heartbeats = false;
  rig.run(3.0, 9.0);
  EXPECT_EQ(rig.runtime->failsafe_state(), FailsafeState::kStopped);
  const int n = rig.ap.received[mavlink::RcChannelsOverride::kId];
  rig.run(9.0, 10.0);
  EXPECT_EQ(rig.ap.received[mavlink::RcChannelsOverride::kId], n);  // one release, then nothing
}
