// Link endpoints over loopback: udpin/udpout, tcp/tcpin, both directions, real MAVLink frames.
// Registered through in_netns.sh, which runs this binary in a network namespace of its own with only
// loopback up; each test first checks that no other interface exists and skips otherwise. Every wait
// is bounded: at most kMaxPolls polls of kPollMs each.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/cli_run.hpp"
#include "../common/own_netns.hpp"
#include "netpen/net/link.hpp"
#include "netpen/mavlink/parser.hpp"
#include "sample_values.hpp"

namespace netpen::mavlink {
using net::Link;
using net::LinkUrl;
using net::parse_link_url;
using net::LinkKind;
namespace {

constexpr int kPollMs = 20;
constexpr int kMaxPolls = 100;  // 2 s at most per wait

// Reads from `link` into `parser` until `want` frames arrived or kMaxPolls polls passed.
std::vector<Frame> receive_frames(Link& link, Parser& parser, std::size_t want) {
  std::vector<Frame> got;
  std::vector<std::uint8_t> buffer(65536);
  for (int k = 0; k < kMaxPolls && got.size() < want; ++k) {
    const std::size_t n = link.receive(buffer, kPollMs);
    parser.push(std::span<const std::uint8_t>(buffer.data(), n), [&](const Frame& f) { got.push_back(f); });
  }
  return got;
}

EncodedFrame heartbeat(std::uint8_t seq, std::uint8_t sysid) {
  Heartbeat hb;
  hb.type = 12;  // MAV_TYPE_SUBMARINE
  hb.autopilot = 3;  // MAV_AUTOPILOT_ARDUPILOTMEGA
  hb.custom_mode = 19;  // ArduSub MANUAL
  return encode(FrameHeader{seq, sysid, 1}, hb);
}

TEST(MavlinkLink, UdpInAndUdpOutExchangeBothWays) {
  REQUIRE_OWN_NAMESPACE();
  Link vehicle(parse_link_url("udpin:127.0.0.1:0"), 0);
  const std::uint16_t port = vehicle.local_port();
  ASSERT_NE(port, 0);
  // Before any datagram, udpin has nobody to answer.
  EXPECT_FALSE(vehicle.can_send());
  EXPECT_FALSE(vehicle.send(heartbeat(0, 1).view()));
  EXPECT_EQ(vehicle.stats().send_dropped, 1u);

  Link gcs(parse_link_url("udpout:127.0.0.1:" + std::to_string(port)), 0);
  ASSERT_TRUE(gcs.can_send());
  for (std::uint8_t s = 0; s < 5; ++s) ASSERT_TRUE(gcs.send(heartbeat(s, 255).view()));
  Parser at_vehicle;
  const auto got = receive_frames(vehicle, at_vehicle, 5);
  ASSERT_EQ(got.size(), 5u) << vehicle.last_error();
  EXPECT_EQ(got[4].sysid, 255);
  EXPECT_EQ(got[4].seq, 4);
  EXPECT_EQ(vehicle.stats().peer_changes, 1u);

  // The vehicle answers the last sender.
  ASSERT_TRUE(vehicle.can_send());
  const Attitude att = testing::sample_message<Attitude>(4);
  ASSERT_TRUE(vehicle.send(encode(FrameHeader{9, 1, 1}, att).view()));
  Parser at_gcs;
  const auto back = receive_frames(gcs, at_gcs, 1);
  ASSERT_EQ(back.size(), 1u) << gcs.last_error();
  Attitude received;
  ASSERT_TRUE(decode(back[0], received));
  EXPECT_TRUE(testing::same_fields(att, received));
  EXPECT_EQ(at_gcs.stats().rejected(), 0u);
}

TEST(MavlinkLink, UdpOutWithNobodyListeningNeverBlocksOrThrows) {
  REQUIRE_OWN_NAMESPACE();
  Link gcs(parse_link_url("udpout:127.0.0.1:9"), 0);
  for (int k = 0; k < 3; ++k) gcs.send(heartbeat(static_cast<std::uint8_t>(k), 255).view());
  std::vector<std::uint8_t> buffer(512);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(gcs.receive(buffer, kPollMs), 0u);  // ICMP refusals are absorbed
  EXPECT_GE(gcs.stats().bytes_sent, 1u);
}

TEST(MavlinkLink, TcpClientAndServerExchangeBothWays) {
  REQUIRE_OWN_NAMESPACE();
  auto server = std::make_unique<Link>(parse_link_url("tcpin:127.0.0.1:0"), 0);
  const std::uint16_t port = server->local_port();
  ASSERT_NE(port, 0);
  const LinkUrl client_url = parse_link_url("tcp:127.0.0.1:" + std::to_string(port));
  Link client(client_url, 1000);
  ASSERT_TRUE(client.can_send()) << client.last_error();
  EXPECT_EQ(client.stats().connects, 1u);

  // 300 frames in one go: the byte stream arrives in arbitrary pieces and the parser reassembles it.
  std::vector<RcChannelsOverride> sent;
  for (int k = 0; k < 300; ++k) {
    RcChannelsOverride rc = testing::sample_message<RcChannelsOverride>(k);
    sent.push_back(rc);
    ASSERT_TRUE(client.send(encode(FrameHeader{static_cast<std::uint8_t>(k), 255, 190}, rc).view()));
  }
  Parser at_server;
  const auto got = receive_frames(*server, at_server, 300);
  ASSERT_EQ(got.size(), 300u) << server->last_error() << "; " << to_string(at_server.stats());
  EXPECT_EQ(server->stats().connects, 1u);
  for (std::size_t k = 0; k < got.size(); ++k) {
    RcChannelsOverride rc;
    ASSERT_TRUE(decode(got[k], rc));
    ASSERT_TRUE(testing::same_fields(rc, sent[k])) << k;
  }

  // And back.
  ASSERT_TRUE(server->can_send());
  const Odometry odo = testing::sample_message<Odometry>(2);
  ASSERT_TRUE(server->send(encode(FrameHeader{1, 1, 1}, odo).view()));
  Parser at_client;
  const auto back = receive_frames(client, at_client, 1);
  ASSERT_EQ(back.size(), 1u) << client.last_error();
  Odometry received;
  ASSERT_TRUE(decode(back[0], received));
  EXPECT_TRUE(testing::same_fields(odo, received));

  // The server goes away: the client notices within the bounded wait, says so, and stops sending.
  server.reset();
  std::vector<std::uint8_t> buffer(1024);
  for (int k = 0; k < kMaxPolls && client.can_send(); ++k) client.receive(buffer, kPollMs);
  EXPECT_FALSE(client.can_send());
  EXPECT_EQ(client.stats().disconnects, 1u);
  EXPECT_NE(client.last_error().find("connection closed by the peer"), std::string::npos) << client.last_error();
  EXPECT_FALSE(client.send(heartbeat(0, 255).view()));
  // Reconnecting to nobody fails with the system's reason; the Link stays usable.
  EXPECT_FALSE(client.reconnect(200));
  EXPECT_NE(client.last_error().find("Connection refused"), std::string::npos) << client.last_error();
}

TEST(MavlinkLink, TcpServerTakesTheNewestClient) {
  REQUIRE_OWN_NAMESPACE();
  Link server(parse_link_url("tcpin:127.0.0.1:0"), 0);
  const LinkUrl url = parse_link_url("tcp:127.0.0.1:" + std::to_string(server.local_port()));
  Link first(url, 1000);
  std::vector<std::uint8_t> buffer(1024);
  for (int k = 0; k < kMaxPolls && !server.can_send(); ++k) server.receive(buffer, kPollMs);
  ASSERT_TRUE(server.can_send());
  Link second(url, 1000);
  ASSERT_TRUE(second.send(heartbeat(3, 254).view()));
  Parser parser;
  const auto got = receive_frames(server, parser, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].sysid, 254);
  EXPECT_EQ(server.stats().connects, 2u);
  EXPECT_EQ(server.stats().disconnects, 1u);  // the first client, replaced
}

TEST(MavlinkLink, SetupErrorsAreClear) {
  REQUIRE_OWN_NAMESPACE();
  Link first(parse_link_url("udpin:127.0.0.1:0"), 0);
  const std::string url = "udpin:127.0.0.1:" + std::to_string(first.local_port());
  try {
    Link second(parse_link_url(url), 0);
    FAIL() << "a second bind on the same port succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), url + ": bind: Address already in use");
  }
  // Nothing listens: the tcp client does not throw, it reports and stays unconnected.
  Link client(parse_link_url("tcp:127.0.0.1:9"), 200);
  EXPECT_FALSE(client.can_send());
  EXPECT_EQ(client.last_error(), "tcp:127.0.0.1:9: connect: Connection refused");
  EXPECT_EQ(client.stats().connects, 0u);
}

// `netpen mavlink-inspect` end to end: it listens on udpin, this test sends it frames, it prints them.
TEST(MavlinkLink, InspectCommandPrintsDecodedMessages) {
  REQUIRE_OWN_NAMESPACE();
  const auto bad = testing_cli::run_netpen("mavlink-inspect udpin:0.0.0.0:99999");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("udpin:0.0.0.0:99999: port out of range (0..65535)"), std::string::npos) << bad.out;

  const std::string cmd =
      "'" + testing_cli::netpen_binary() + "' mavlink-inspect udpin:127.0.0.1:14550 --seconds 4 --heartbeat 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  Link gcs(parse_link_url("udpout:127.0.0.1:14550"), 0);
  const Attitude att = testing::sample_message<Attitude>(0);
  // Until netpen answers with its GCS heartbeat (it is bound and knows us), at most 3 s.
  Parser parser;
  bool answered = false;
  std::vector<std::uint8_t> buffer(512);
  for (int k = 0; k < 60 && !answered; ++k) {
    gcs.send(encode(FrameHeader{static_cast<std::uint8_t>(k), 1, 1}, att).view());
    const std::size_t n = gcs.receive(buffer, 50);
    parser.push(std::span<const std::uint8_t>(buffer.data(), n),
                [&](const Frame& f) { answered = answered || (f.msgid == Heartbeat::kId && f.sysid == 255); });
  }
  EXPECT_TRUE(answered) << "no HEARTBEAT from netpen mavlink-inspect --heartbeat";
  for (int k = 0; k < 5; ++k) gcs.send(encode(FrameHeader{static_cast<std::uint8_t>(200 + k), 1, 1}, att).view());
  std::string out;
  std::array<char, 4096> line{};
  while (std::fgets(line.data(), line.size(), p)) out += line.data();  // netpen exits after 4 s
  const int status = ::pclose(p);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  EXPECT_NE(out.find("sys   1 comp   1 seq 204 ATTITUDE {time_boot_ms="), std::string::npos) << out;
  EXPECT_NE(out.find("messages: ATTITUDE "), std::string::npos) << out;
  EXPECT_NE(out.find("bad_crc 0"), std::string::npos) << out;
}

}  // namespace
}  // namespace netpen::mavlink
