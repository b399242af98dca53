// Link URLs: the accepted forms and the messages for the rejected ones (no sockets opened).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "netpen/net/link.hpp"

namespace netpen::net {  // the URL forms of net::Link
namespace {

std::string error_of(const std::string& url) {
  try {
    parse_link_url(url);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(MavlinkUrl, AcceptedForms) {
  LinkUrl u = parse_link_url("udpin:0.0.0.0:14550");
  EXPECT_EQ(u.kind, LinkKind::kUdpIn);
  EXPECT_EQ(u.host, "0.0.0.0");
  EXPECT_EQ(u.port, 14550);
  u = parse_link_url("udpout:192.168.2.1:14550");
  EXPECT_EQ(u.kind, LinkKind::kUdpOut);
  u = parse_link_url("tcp:localhost:5760");
  EXPECT_EQ(u.kind, LinkKind::kTcpClient);
  EXPECT_EQ(u.host, "localhost");
  u = parse_link_url("tcpin:[::1]:5760");
  EXPECT_EQ(u.kind, LinkKind::kTcpIn);
  EXPECT_EQ(u.host, "::1");
  EXPECT_EQ(u.port, 5760);
  EXPECT_EQ(parse_link_url("udpin:127.0.0.1:0").port, 0);  // any free port
  EXPECT_EQ(parse_link_url("udpout:h:65535").port, 65535);
}

TEST(MavlinkUrl, RejectedFormsSayWhy) {
  EXPECT_EQ(error_of("udpin:0.0.0.0:99999"), "udpin:0.0.0.0:99999: port out of range (0..65535)");
  EXPECT_EQ(error_of("udpout:10.0.0.1:70000"), "udpout:10.0.0.1:70000: port out of range (1..65535)");
  EXPECT_EQ(error_of("udpout:10.0.0.1:0"), "udpout:10.0.0.1:0: port 0 is only valid for udpin and tcpin (any free port)");
  EXPECT_EQ(error_of("serial:/dev/ttyACM0:115200"),
            "serial:/dev/ttyACM0:115200: unknown scheme 'serial' (expected udpin, udpout, tcp or tcpin)");
  EXPECT_EQ(error_of("14550"), "14550: expected SCHEME:HOST:PORT (udpin, udpout, tcp or tcpin)");
  EXPECT_EQ(error_of("udpin:14550"), "udpin:14550: expected SCHEME:HOST:PORT, the port is missing");
  EXPECT_EQ(error_of("udpin::14550"), "udpin::14550: empty host");
  EXPECT_EQ(error_of("tcp:host:"), "tcp:host:: empty port");
  EXPECT_EQ(error_of("tcp:host:57x"), "tcp:host:57x: port '57x' is not a number");
  EXPECT_EQ(error_of("tcp:::1:5760"), "tcp:::1:5760: an IPv6 address goes in brackets, e.g. [::1]:14550");
  EXPECT_EQ(error_of("tcp:[::1:5760"), "tcp:[::1:5760: missing ']' after an IPv6 address");
  EXPECT_EQ(error_of("tcp:[::1]5760"), "tcp:[::1]5760: expected :PORT after ']'");
  EXPECT_EQ(error_of("tcp:h:99999999999999999999"), "tcp:h:99999999999999999999: port out of range (1..65535)");
}

}  // namespace
}  // namespace netpen::net
