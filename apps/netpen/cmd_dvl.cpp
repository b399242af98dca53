// netpen dvl-inspect: connect to a Water Linked DVL A50/A125 (its JSON protocol over TCP, port 16171)
// for a bounded time, print every report netpen decodes, then the counts and the parser's and link's
// counters. The operator's first check that the DVL is reachable and talks the protocol netpen reads,
// before flying with it. Optionally sends one command first (get_config, reset_dead_reckoning, ...).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <variant>

#include "commands.hpp"
#include "netpen/dvl/client.hpp"
#include "signals.hpp"

namespace netpen::app {

namespace {

void print_report(double t_s, const dvl::Report& report) {
  if (const auto* v = std::get_if<dvl::VelocityReport>(&report)) {
    const std::int64_t delay_us = v->time_of_transmission_us - v->time_of_validity_us;
    std::printf("%8.3f velocity %s v_D [%+.4f %+.4f %+.4f] m/s fom %.5f altitude %.3f m status %d beams %d%d%d%d",
                t_s, v->velocity_valid ? "valid  " : "invalid", v->v_D_m_s.x(), v->v_D_m_s.y(), v->v_D_m_s.z(), v->fom,
                v->altitude_m, v->status, v->transducers[0].beam_valid, v->transducers[1].beam_valid,
                v->transducers[2].beam_valid, v->transducers[3].beam_valid);
    if (v->time_of_validity_us > 0) std::printf(" tot-tov %.1f ms", static_cast<double>(delay_us) * 1e-3);
    std::printf(" (%s)\n", v->format.c_str());
  } else if (const auto* d = std::get_if<dvl::DeadReckoningReport>(&report)) {
    std::printf("%8.3f position_local ts %.3f p [%+.3f %+.3f %+.3f] m std %.3f m rpy [%+.2f %+.2f %+.2f] deg status %d (%s)\n",
                t_s, d->ts_s, d->p_m.x(), d->p_m.y(), d->p_m.z(), d->std_m, d->rpy_deg.x(), d->rpy_deg.y(),
                d->rpy_deg.z(), d->status, d->format.c_str());
  } else if (const auto* r = std::get_if<dvl::Response>(&report)) {
    std::printf("%8.3f response to %s: %s%s%s result %s\n", t_s, r->response_to.c_str(),
                r->success ? "success" : "FAILED", r->error_message.empty() ? "" : ": ", r->error_message.c_str(),
                r->result.dump().c_str());
  }
}

}  // namespace

void register_dvl_inspect(CLI::App& app) {
  struct Opts {
    std::string url;
    double seconds = 10.0;
    std::string command;
    bool summary_only = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "dvl-inspect",
      "Print the reports of a Water Linked DVL A50/A125 (JSON over TCP, port 16171) for a bounded time, then "
      "per-type counts and the parser's rejection counters.");
  sub->add_option("URL", o->url, "the DVL, e.g. tcp:192.168.194.95:16171 (the A50's fallback address)")->required();
  sub->add_option("--seconds", o->seconds, "how long to listen (default 10)")->check(kFinite)->check(CLI::Range(0.1, 86400.0));
  sub->add_option("--command", o->command,
                  "send this command once connected: get_config, calibrate_gyro, reset_dead_reckoning, trigger_ping")
      ->check(CLI::IsMember({"get_config", "calibrate_gyro", "reset_dead_reckoning", "trigger_ping"}));
  sub->add_flag("--summary-only", o->summary_only, "print only the counts at the end");
  sub->callback([o] {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    const auto now_ns = [start] {
      return static_cast<Time>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
    };
    std::unique_ptr<dvl::DvlClient> client;
    try {
      client = std::make_unique<dvl::DvlClient>(o->url, dvl::DvlClient::Options{2000, 1.0}, now_ns);
    } catch (const std::invalid_argument& e) {
      throw CommandError(e.what(), 2);
    }
    if (!client->connected()) std::fprintf(stderr, "netpen: %s (retrying every 1 s)\n", client->last_error().c_str());
    const auto* stop = install_interrupt_handler();
    const Clock::time_point end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o->seconds));
    bool command_sent = o->command.empty();
    while (!stop->load()) {
      const Clock::time_point now = Clock::now();
      if (now >= end) break;
      if (!command_sent && client->connected()) command_sent = client->send_command(dvl::command_line(o->command));
      const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(end - now).count();
      for (const dvl::Report& r : client->poll(static_cast<int>(std::clamp<long long>(left_ms, 0, 100)))) {
        if (!o->summary_only) print_report(to_seconds(now_ns()), r);
      }
    }
    const dvl::ParserStats& p = client->parser_stats();
    std::printf("reports: velocity %llu, position_local %llu, response %llu\n",
                static_cast<unsigned long long>(p.velocity), static_cast<unsigned long long>(p.dead_reckoning),
                static_cast<unsigned long long>(p.responses));
    std::printf("parser: %s%s%s\n", dvl::to_string(p).c_str(), client->last_rejection().empty() ? "" : "; last rejection: ",
                client->last_rejection().c_str());
    const dvl::DvlClient::Stats c = client->stats();
    const net::LinkStats& s = client->link_stats();
    std::printf("link: connects %llu, disconnects %llu, reconnect_attempts %llu, bytes_received %llu, bytes_sent %llu%s%s\n",
                static_cast<unsigned long long>(c.connects), static_cast<unsigned long long>(c.disconnects),
                static_cast<unsigned long long>(c.reconnect_attempts), static_cast<unsigned long long>(s.bytes_received),
                static_cast<unsigned long long>(s.bytes_sent), client->last_error().empty() ? "" : "; last error: ",
                client->last_error().c_str());
  });
}

}  // namespace netpen::app
