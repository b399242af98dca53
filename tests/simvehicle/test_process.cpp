// `netpen sim-vehicle` as a separate process, seen from a GCS over TCP on loopback (run by
// tests/common/in_netns.sh inside a network namespace of its own): HEARTBEAT arrives, SCALED_IMU2
// comes at the rate SET_MESSAGE_INTERVAL asks for (counted on the vehicle's clock), arming is
// acknowledged and shows in the heartbeat, and SIGTERM ends the process cleanly with its outputs.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gcs_frames.hpp"
#include "netpen/mavlink/parser.hpp"
#include "netpen/net/link.hpp"

namespace netpen::simvehicle {
namespace {

using namespace testing;
using Clock = std::chrono::steady_clock;

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Process, GcsOverTcpSeesHeartbeatRatesAndArming) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("netpen-simvehicle-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string url = "tcpin:127.0.0.1:15760";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string log = (dir / "netpen.log").string();
    std::freopen(log.c_str(), "w", stdout);
    std::freopen(log.c_str(), "a", stderr);
    const std::string out = (dir / "out").string();
    ::execl(NETPEN_BINARY, NETPEN_BINARY, "sim-vehicle", "--scenario", "tank-line", "--mavlink", url.c_str(), "--out",
            out.c_str(), "--duration", "60", static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  struct Reaper {  // never leave the process behind, whatever fails
    pid_t pid;
    bool done = false;
    ~Reaper() {
      if (!done) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
      }
    }
  } reaper{child};

  net::Link link(net::parse_link_url("tcp:127.0.0.1:15760"), 200);
  const Clock::time_point t0 = Clock::now();
  while (!link.can_send() && Clock::now() - t0 < std::chrono::seconds(20)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    link.reconnect(200);
  }
  ASSERT_TRUE(link.can_send()) << slurp(dir / "netpen.log");

  mavlink::Parser parser;
  std::vector<std::uint8_t> buffer(65536);
  std::uint64_t heartbeats = 0;
  bool interval_acked = false, arm_acked = false, armed_seen = false;
  std::uint32_t ack_boot_ms = 0;
  std::uint32_t last_boot_ms = 0;
  std::vector<std::uint32_t> imu_ms;
  bool interval_sent = false, arm_sent = false;
  Clock::time_point next_hb = Clock::now(), next_mc = Clock::now();
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(40);
  while (Clock::now() < deadline && !(armed_seen && interval_acked && last_boot_ms > ack_boot_ms + 3000)) {
    if (Clock::now() >= next_hb) {
      link.send(encode_frame(gcs_heartbeat()).view());
      next_hb += std::chrono::seconds(1);
    }
    if (Clock::now() >= next_mc) {
      link.send(encode_frame(manual_control(0, 0, 500, 0)).view());
      next_mc += std::chrono::milliseconds(100);
    }
    const std::size_t n = link.receive(buffer, 20);
    parser.push(std::span<const std::uint8_t>(buffer.data(), n), [&](const mavlink::Frame& f) {
      EXPECT_EQ(f.sysid, 1);
      mavlink::Heartbeat hb;
      mavlink::CommandAck ack;
      mavlink::ScaledImu2 imu;
      mavlink::SystemTime st;
      if (mavlink::decode(f, hb)) {
        ++heartbeats;
        EXPECT_EQ(hb.type, 12);
        if (arm_acked && (hb.base_mode & 128) != 0) armed_seen = true;
      } else if (mavlink::decode(f, ack)) {
        if (ack.command == 511) {
          EXPECT_EQ(ack.result, 0);
          interval_acked = true;
          ack_boot_ms = last_boot_ms;
        }
        if (ack.command == 400) {
          EXPECT_EQ(ack.result, 0);
          arm_acked = true;
        }
      } else if (mavlink::decode(f, imu)) {
        last_boot_ms = std::max(last_boot_ms, imu.time_boot_ms);
        if (interval_acked) imu_ms.push_back(imu.time_boot_ms);
      } else if (mavlink::decode(f, st)) {
        last_boot_ms = std::max(last_boot_ms, st.time_boot_ms);
      }
    });
    if (heartbeats > 0 && !interval_sent) {
      link.send(encode_frame(interval_command(116, 50000.0f)).view());  // SCALED_IMU2 at 20 Hz
      interval_sent = true;
    }
    if (interval_acked && !arm_sent) {
      link.send(encode_frame(arm_command(true)).view());
      arm_sent = true;
    }
  }
  EXPECT_GE(heartbeats, 2u);
  EXPECT_TRUE(interval_acked);
  EXPECT_TRUE(arm_acked);
  EXPECT_TRUE(armed_seen);
  // SCALED_IMU2 in a 2 s window of vehicle time, starting 0.5 s after the ACK: 20 Hz -> 40.
  const std::uint32_t w0 = ack_boot_ms + 500, w1 = ack_boot_ms + 2500;
  const auto in_window = std::count_if(imu_ms.begin(), imu_ms.end(), [&](std::uint32_t t) { return t >= w0 && t < w1; });
  EXPECT_NEAR(static_cast<double>(in_window), 40.0, 2.0) << "SCALED_IMU2 per 2 s of boot time";
  EXPECT_EQ(parser.stats().bad_crc, 0u);

  ASSERT_EQ(::kill(child, SIGTERM), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  reaper.done = true;
  ASSERT_TRUE(WIFEXITED(status)) << slurp(dir / "netpen.log");
  EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(dir / "netpen.log");
  const std::string summary = slurp(dir / "out" / "summary.json");
  EXPECT_NE(summary.find("\"interrupted\": true"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"realtime_factor\""), std::string::npos);
  const std::string events = slurp(dir / "out" / "events.csv");
  EXPECT_NE(events.find(",arm,"), std::string::npos) << events;
  EXPECT_NE(events.find(",interval,"), std::string::npos) << events;
  EXPECT_FALSE(slurp(dir / "out" / "truth.tum").empty());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace netpen::simvehicle
