// netpen mavlink-inspect: listen on a MAVLink endpoint for a bounded time and print every message
// netpen decodes, then the counts per message and the parser's and link's counters. The operator's
// first check that the vehicle link works (URL, ports, sysid) before flying anything over it.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "netpen/net/link.hpp"
#include "netpen/mavlink/parser.hpp"
#include "signals.hpp"

namespace netpen::app {

void register_mavlink_inspect(CLI::App& app) {
  struct Opts {
    std::string url;
    double seconds = 10.0;
    bool heartbeat = false;
    bool summary_only = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "mavlink-inspect",
      "Print the MAVLink messages netpen decodes from an endpoint (udpin:ADDR:PORT, udpout:HOST:PORT, tcp:HOST:PORT, "
      "tcpin:ADDR:PORT) for a bounded time, then per-message counts and the parser's rejection counters.");
  sub->add_option("URL", o->url, "MAVLink endpoint, e.g. udpin:0.0.0.0:14550 (BlueOS's default GCS endpoint)")
      ->required();
  sub->add_option("--seconds", o->seconds, "how long to listen (default 10)")->check(kFinite)->check(CLI::Range(0.1, 86400.0));
  sub->add_flag("--heartbeat", o->heartbeat,
                "send a GCS HEARTBEAT (sysid 255, compid 190) once a second, as a ground station does; on udpin "
                "only after the first datagram arrived");
  sub->add_flag("--summary-only", o->summary_only, "print only the counts at the end");
  sub->callback([o] {
    net::LinkUrl url;
    try {
      url = net::parse_link_url(o->url);
    } catch (const std::invalid_argument& e) {
      throw CommandError(e.what(), 2);
    }
    net::Link link(url, 2000);
    if (!link.last_error().empty()) std::fprintf(stderr, "netpen: %s\n", link.last_error().c_str());
    const auto* stop = install_interrupt_handler();
    mavlink::Parser parser;
    std::map<std::string, std::uint64_t> counts;
    std::vector<std::uint8_t> buffer(65536);
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    const Clock::time_point end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o->seconds));
    Clock::time_point next_heartbeat = start;
    std::uint8_t seq = 0;
    const auto print = [&](const mavlink::Frame& f) {
      ++counts[std::string(f.def->name)];
      if (o->summary_only) return;
      const double t_s = std::chrono::duration<double>(Clock::now() - start).count();
      std::printf("%8.3f v%d sys %3u comp %3u seq %3u %s\n", t_s, f.version, f.sysid, f.compid, f.seq,
                  mavlink::to_string(mavlink::view(f)).c_str());
    };
    while (!stop->load()) {
      const Clock::time_point now = Clock::now();
      if (now >= end) break;
      if (o->heartbeat && now >= next_heartbeat && link.can_send()) {
        mavlink::Heartbeat hb;
        hb.type = 6;        // MAV_TYPE_GCS
        hb.autopilot = 8;   // MAV_AUTOPILOT_INVALID
        hb.system_status = 4;  // MAV_STATE_ACTIVE
        link.send(mavlink::encode(mavlink::FrameHeader{seq++, 255, 190}, hb).view());
        next_heartbeat = now + std::chrono::seconds(1);
      }
      if (url.kind == net::LinkKind::kTcpClient && !link.can_send()) link.reconnect(500);
      const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(end - now).count();
      const std::size_t n = link.receive(buffer, static_cast<int>(std::clamp<long long>(left_ms, 0, 100)));
      parser.push(std::span<const std::uint8_t>(buffer.data(), n), print);
    }
    parser.finish(print);
    std::printf("messages:");
    if (counts.empty()) std::printf(" none");
    for (const auto& [name, count] : counts) std::printf(" %s %llu", name.c_str(), static_cast<unsigned long long>(count));
    std::printf("\nparser: %s\n", mavlink::to_string(parser.stats()).c_str());
    const net::LinkStats& s = link.stats();
    std::printf("link: bytes_received %llu, bytes_sent %llu, send_dropped %llu, connects %llu, disconnects %llu, "
                "socket_errors %llu%s%s\n",
                static_cast<unsigned long long>(s.bytes_received), static_cast<unsigned long long>(s.bytes_sent),
                static_cast<unsigned long long>(s.send_dropped), static_cast<unsigned long long>(s.connects),
                static_cast<unsigned long long>(s.disconnects), static_cast<unsigned long long>(s.socket_errors),
                link.last_error().empty() ? "" : "; last error: ", link.last_error().c_str());
  });
}

}  // namespace netpen::app
