// DvlClient and ReportServer over loopback. Registered through tests/common/in_netns.sh, which runs this
// binary in a network namespace of its own with only loopback up; each test first checks that no other
// interface exists and skips otherwise. Every wait is bounded: at most kMaxPolls polls of kPollMs each.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/cli_run.hpp"
#include "../common/own_netns.hpp"
#include "netpen/dvl/client.hpp"

namespace netpen::dvl {
namespace {

constexpr int kPollMs = 10;
constexpr int kMaxPolls = 200;  // 2 s at most per wait

// A clock the test moves by hand: reconnect timing is checked exactly, not by sleeping.
struct ManualClock {
  Time now = 0;
  std::function<Time()> function() {
    return [this] { return now; };
  }
};

VelocityReport velocity(int k) {
  VelocityReport v;
  v.time_ms = 100.0 + k;
  v.v_D_m_s = Eigen::Vector3d(0.1 * k, -0.2, 0.05);
  v.fom = 0.002;
  v.covariance = Eigen::Matrix3d::Identity() * 1e-6;
  v.altitude_m = 1.5;
  v.velocity_valid = true;
  v.time_of_validity_us = 1'700'000'000'000'000 + k * 100'000;
  v.time_of_transmission_us = v.time_of_validity_us + 20'000;
  for (std::size_t b = 0; b < 4; ++b) v.transducers[b] = Transducer{static_cast<int>(b), 0.01, 1.7, -30, -90, true};
  return v;
}

// Polls the server until it holds a client (it accepts during poll()).
bool wait_for_client(ReportServer& server, DvlClient& client) {
  for (int k = 0; k < kMaxPolls && !server.connected(); ++k) {
    server.poll(kPollMs);
    client.poll(0);
  }
  return server.connected();
}

std::vector<Report> receive(DvlClient& client, ReportServer& server, std::size_t want) {
  std::vector<Report> got;
  for (int k = 0; k < kMaxPolls && got.size() < want; ++k) {
    server.poll(0);
    for (Report& r : client.poll(kPollMs)) got.push_back(std::move(r));
  }
  return got;
}

TEST(DvlClient, RejectsUrlsThatAreNotATcpClient) {
  ManualClock clock;
  EXPECT_THROW(DvlClient("udpin:0.0.0.0:16171", {}, clock.function()), std::invalid_argument);
  EXPECT_THROW(DvlClient("tcpin:0.0.0.0:16171", {}, clock.function()), std::invalid_argument);
  EXPECT_THROW(DvlClient("tcp:127.0.0.1", {}, clock.function()), std::invalid_argument);
  EXPECT_THROW(DvlClient("tcp:127.0.0.1:16171", DvlClient::Options{-1, 1.0}, clock.function()), std::invalid_argument);
  EXPECT_THROW(DvlClient("tcp:127.0.0.1:16171", DvlClient::Options{100, std::nan("")}, clock.function()),
               std::invalid_argument);
  EXPECT_THROW(ReportServer("tcp:127.0.0.1:16171"), std::invalid_argument);
}

TEST(DvlClient, ReceivesReportsAndSendsCommands) {
  REQUIRE_OWN_NAMESPACE();
  ReportServer server("tcpin:127.0.0.1:0");
  ASSERT_NE(server.local_port(), 0);
  ManualClock clock;
  DvlClient client("tcp:127.0.0.1:" + std::to_string(server.local_port()), {}, clock.function());
  ASSERT_TRUE(client.connected()) << client.last_error();
  ASSERT_TRUE(wait_for_client(server, client));

  // 40 velocity reports, a dead-reckoning report and a response, sent back to back.
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(server.send_line(encode(velocity(k))));
  DeadReckoningReport d;
  d.p_m = Eigen::Vector3d(1, 2, 3);
  ASSERT_TRUE(server.send_line(encode(d)));
  Response r;
  r.response_to = "reset_dead_reckoning";
  r.success = true;
  ASSERT_TRUE(server.send_line(encode(r)));
  const auto got = receive(client, server, 42);
  ASSERT_EQ(got.size(), 42u) << to_string(client.parser_stats());
  for (int k = 0; k < 40; ++k) {
    const auto& v = std::get<VelocityReport>(got[static_cast<std::size_t>(k)]);
    EXPECT_EQ(v.time_ms, 100.0 + k);
    EXPECT_EQ(v.v_D_m_s, velocity(k).v_D_m_s);
    EXPECT_EQ(v.time_of_validity_us, velocity(k).time_of_validity_us);
  }
  EXPECT_EQ(std::get<DeadReckoningReport>(got[40]).p_m, d.p_m);
  EXPECT_EQ(std::get<Response>(got[41]).response_to, "reset_dead_reckoning");
  EXPECT_EQ(client.parser_stats().rejected(), 0u);

  // Commands the other way: a line each, the newline added when missing.
  ASSERT_TRUE(client.send_command(command_line("reset_dead_reckoning")));
  ASSERT_TRUE(client.send_command("{\"command\":\"get_config\"}"));
  std::vector<std::string> commands;
  for (int k = 0; k < kMaxPolls && commands.size() < 2; ++k) {
    client.poll(0);
    server.poll(kPollMs);
    while (auto c = server.next_command()) commands.push_back(*c);
  }
  ASSERT_EQ(commands.size(), 2u);
  EXPECT_EQ(parse_command(commands[0])->command, "reset_dead_reckoning");
  EXPECT_EQ(parse_command(commands[1])->command, "get_config");
  EXPECT_EQ(client.stats().connects, 1u);
  EXPECT_EQ(client.stats().disconnects, 0u);
  EXPECT_EQ(client.stats().reconnect_attempts, 0u);
}

// The DVL goes away mid-report: the client counts the disconnect, drops the half report, tries again only
// every reconnect_interval_s of its clock, and reads whole reports again once the DVL is back.
TEST(DvlClient, ReconnectsAfterTheServerGoesAwayAndComesBack) {
  REQUIRE_OWN_NAMESPACE();
  auto server = std::make_unique<ReportServer>("tcpin:127.0.0.1:0");
  const std::uint16_t port = server->local_port();
  ManualClock clock;
  DvlClient client("tcp:127.0.0.1:" + std::to_string(port), DvlClient::Options{200, 0.5}, clock.function());
  ASSERT_TRUE(wait_for_client(*server, client));
  ASSERT_TRUE(server->send_line(encode(velocity(1))));
  ASSERT_EQ(receive(client, *server, 1).size(), 1u);

  // Half a report (no newline), then the DVL is gone. TCP delivers the half before the end of stream.
  const std::string half = encode(velocity(2)).substr(0, 300);
  ASSERT_TRUE(server->send_raw(half));
  server->poll(kPollMs);  // flushes
  server.reset();
  for (int k = 0; k < kMaxPolls && client.connected(); ++k) EXPECT_TRUE(client.poll(kPollMs).empty());
  ASSERT_FALSE(client.connected());
  EXPECT_EQ(client.stats().disconnects, 1u);
  EXPECT_EQ(client.parser_stats().dropped_partial, half.size());  // dropped, not glued to the next report
  EXPECT_EQ(client.parser_stats().rejected(), 0u);

  // Not due yet: no attempt, however often it is polled.
  for (int k = 0; k < 5; ++k) client.poll(0);
  EXPECT_EQ(client.stats().reconnect_attempts, 0u);
  clock.now += from_seconds(0.5);
  client.poll(0);  // due: one attempt, refused (nobody listens)
  EXPECT_EQ(client.stats().reconnect_attempts, 1u);
  EXPECT_FALSE(client.connected());
  EXPECT_FALSE(client.last_error().empty());
  client.poll(0);
  EXPECT_EQ(client.stats().reconnect_attempts, 1u);

  server = std::make_unique<ReportServer>("tcpin:127.0.0.1:" + std::to_string(port));
  clock.now += from_seconds(0.5);
  client.poll(0);
  EXPECT_EQ(client.stats().reconnect_attempts, 2u);
  ASSERT_TRUE(client.connected()) << client.last_error();
  ASSERT_TRUE(wait_for_client(*server, client));
  for (int k = 3; k < 6; ++k) ASSERT_TRUE(server->send_line(encode(velocity(k))));
  const auto got = receive(client, *server, 3);
  ASSERT_EQ(got.size(), 3u) << to_string(client.parser_stats());
  EXPECT_EQ(std::get<VelocityReport>(got[0]).time_ms, 103.0);
  EXPECT_EQ(client.stats().connects, 2u);
  EXPECT_EQ(client.stats().disconnects, 1u);
}

TEST(DvlClient, StartsBeforeTheDvlIsUp) {
  REQUIRE_OWN_NAMESPACE();
  std::uint16_t port = 0;
  {
    ReportServer probe("tcpin:127.0.0.1:0");  // a free port, released again
    port = probe.local_port();
  }
  ManualClock clock;
  DvlClient client("tcp:127.0.0.1:" + std::to_string(port), DvlClient::Options{200, 1.0}, clock.function());
  EXPECT_FALSE(client.connected());
  EXPECT_EQ(client.stats().connects, 0u);
  EXPECT_FALSE(client.send_command(command_line("get_config")));
  ReportServer server("tcpin:127.0.0.1:" + std::to_string(port));
  client.poll(0);
  EXPECT_FALSE(client.connected());  // the first retry is a reconnect_interval_s after the failed start
  clock.now += from_seconds(1.0);
  client.poll(0);
  ASSERT_TRUE(client.connected()) << client.last_error();
  EXPECT_EQ(client.stats().connects, 1u);
  EXPECT_EQ(client.stats().reconnect_attempts, 1u);
  ASSERT_TRUE(wait_for_client(server, client));
  ASSERT_TRUE(server.send_line(encode(velocity(9))));
  EXPECT_EQ(receive(client, server, 1).size(), 1u);
}

TEST(ReportServer, BoundsCommandLines) {
  REQUIRE_OWN_NAMESPACE();
  ReportServer server("tcpin:127.0.0.1:0");
  ManualClock clock;
  DvlClient client("tcp:127.0.0.1:" + std::to_string(server.local_port()), {}, clock.function());
  ASSERT_TRUE(wait_for_client(server, client));
  EXPECT_FALSE(server.next_command().has_value());
  ASSERT_TRUE(client.send_command(std::string(ReportServer::kMaxCommandBytes + 10, 'x')));  // overlong
  for (std::size_t k = 0; k < ReportServer::kMaxQueuedCommands + 3; ++k) {
    ASSERT_TRUE(client.send_command(command_line("trigger_ping")));
  }
  for (int k = 0; k < kMaxPolls && server.commands_dropped() < 4; ++k) {
    client.poll(0);
    server.poll(kPollMs);
  }
  EXPECT_EQ(server.commands_dropped(), 4u);  // the overlong line and the 3 beyond the queue's bound
  std::size_t taken = 0;
  while (auto c = server.next_command()) {
    EXPECT_EQ(parse_command(*c)->command, "trigger_ping");
    ++taken;
  }
  EXPECT_EQ(taken, ReportServer::kMaxQueuedCommands);
}

// `netpen dvl-inspect` end to end: this test is the DVL (a ReportServer), netpen connects, sends
// get_config, prints the reports and the counters.
TEST(DvlClient, InspectCommandPrintsReports) {
  REQUIRE_OWN_NAMESPACE();
  const auto bad = testing_cli::run_netpen("dvl-inspect udpin:0.0.0.0:16171");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("udpin:0.0.0.0:16171: expected tcp:HOST:PORT"), std::string::npos) << bad.out;

  ReportServer server("tcpin:127.0.0.1:0");
  const std::string cmd = "'" + testing_cli::netpen_binary() + "' dvl-inspect tcp:127.0.0.1:" +
                          std::to_string(server.local_port()) + " --seconds 2 --command get_config 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  // Serve for at most 3 s: a velocity report every 20 ms, one bad line, and the answer to the command.
  bool answered = false;
  int sent = 0;
  for (int k = 0; k < 150; ++k) {
    server.poll(20);
    if (!server.connected()) continue;
    if (sent < 20 && server.send_line(encode(velocity(sent)))) {
      ++sent;
      if (sent == 10) {
        EXPECT_TRUE(server.send_line("{\"type\": \"velocity\"}"));  // no fields: rejected
      }
    }
    if (auto c = server.next_command(); c && parse_command(*c) && parse_command(*c)->command == "get_config") {
      Response r;
      r.response_to = "get_config";
      r.success = true;
      r.result = {{"speed_of_sound", 1475.0}, {"range_mode", "auto"}};
      answered = server.send_line(encode(r));
    }
    if (answered && sent == 20) break;
  }
  std::string out;
  std::array<char, 4096> line{};
  while (std::fgets(line.data(), line.size(), p)) out += line.data();  // netpen exits after 2 s
  const int status = ::pclose(p);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  EXPECT_TRUE(answered) << out;
  EXPECT_NE(out.find("velocity valid   v_D [+1.9000 -0.2000 +0.0500] m/s"), std::string::npos) << out;
  EXPECT_NE(out.find("tot-tov 20.0 ms (json_v3.1)"), std::string::npos) << out;
  EXPECT_NE(out.find("response to get_config: success result {\"range_mode\":\"auto\",\"speed_of_sound\":1475.0}"),
            std::string::npos) << out;
  EXPECT_NE(out.find("reports: velocity 20, position_local 0, response 1"), std::string::npos) << out;
  EXPECT_NE(out.find("missing_fields 1"), std::string::npos) << out;
  EXPECT_NE(out.find("connects 1, disconnects 0"), std::string::npos) << out;
}

}  // namespace
}  // namespace netpen::dvl
