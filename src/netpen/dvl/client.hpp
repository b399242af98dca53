#pragma once
// The DVL's TCP side, on net::Link. The DVL is the server (port 16171): DvlClient is what the vehicle
// runs; ReportServer is the other end, for the simulated A50 of `netpen sim-vehicle` and for tests.
//
// Both do a bounded amount of work per call (at most one connect attempt and one read) and wait no longer
// than the timeouts the caller passes. Wire-side failures never throw: they are counted. Only construction
// throws, for a URL that cannot be set up at all.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/core/time.hpp"
#include "netpen/dvl/protocol.hpp"
#include "netpen/net/link.hpp"

namespace netpen::dvl {

// The DVL's default TCP port (protocol document: "The DVL runs a TCP server on port 16171").
inline constexpr std::uint16_t kDefaultPort = 16171;

// Reports from a DVL over "tcp:HOST:PORT". After a lost connection (or a failed first one) it tries again
// every reconnect_interval_s of the injected clock, one attempt per poll() at most; each new connection
// starts with an empty line buffer.
class DvlClient {
 public:
  struct Options {
    int connect_timeout_ms = 1000;      // longest wait for one connect attempt (0..60000)
    double reconnect_interval_s = 1.0;  // time between attempts while disconnected (finite, >= 0)
  };
  struct Stats {
    std::uint64_t connects = 0;            // connections made, the first one included
    std::uint64_t disconnects = 0;         // connections lost
    std::uint64_t reconnect_attempts = 0;  // attempts after the constructor's, successful or not
  };

  // Throws std::invalid_argument "URL: what" for a URL that is not tcp:HOST:PORT or for bad options, and
  // std::runtime_error if the host cannot be resolved. Makes the first connect attempt (waiting at most
  // connect_timeout_ms); if it fails, poll() tries again once reconnect_interval_s has passed.
  DvlClient(std::string_view url, Options options, std::function<Time()> clock);

  // One reconnect attempt if disconnected and due, then at most one read waiting at most timeout_ms (the
  // whole wait even when disconnected). Returns the reports completed by the bytes read.
  std::vector<Report> poll(int timeout_ms);

  bool connected() const;
  // Sends one command line (command_line()); a missing '\n' is added. False when not connected or the
  // link's send queue is full.
  bool send_command(std::string_view line);

  Stats stats() const;
  const ParserStats& parser_stats() const { return parser_.stats(); }
  const net::LinkStats& link_stats() const { return link_->stats(); }
  // The link's last failure ("tcp:127.0.0.1:16171: connect: Connection refused"), or empty.
  const std::string& last_error() const { return link_->last_error(); }
  // The parser's last rejection, or empty.
  const std::string& last_rejection() const { return parser_.last_error(); }

  static constexpr std::size_t kReadBytes = 64 * 1024;  // at most this much per poll()

 private:
  Options options_;
  std::function<Time()> clock_;
  std::unique_ptr<net::Link> link_;
  ReportParser parser_;
  std::vector<std::uint8_t> buffer_;
  std::uint64_t reconnect_attempts_ = 0;
  std::uint64_t seen_disconnects_ = 0;
  Time next_attempt_ = 0;
};

// A DVL-side endpoint on "tcpin:ADDR:PORT" (PORT 0: any free port): sends report lines to the one
// connected client (a new client replaces the old one) and collects the command lines it sends.
class ReportServer {
 public:
  // Throws std::invalid_argument for a URL that is not tcpin:ADDR:PORT, std::runtime_error if it
  // cannot listen there.
  explicit ReportServer(std::string_view url);

  // At most one accept or one read, waiting at most timeout_ms; complete command lines are queued.
  void poll(int timeout_ms);
  // Sends one line (encode()); a missing '\n' is added. False when no client is connected or the send
  // queue is full.
  bool send_line(std::string_view line);
  // Sends bytes exactly as given, no newline added: for fault injection (a DVL that dies mid-report).
  bool send_raw(std::string_view bytes);
  // The oldest command line received and not yet taken, without its '\n'.
  std::optional<std::string> next_command();

  bool connected() const { return link_.can_send(); }
  std::uint16_t local_port() const { return link_.local_port(); }
  const net::LinkStats& link_stats() const { return link_.stats(); }
  // Command lines lost: longer than kMaxCommandBytes, or arriving while kMaxQueuedCommands wait.
  std::uint64_t commands_dropped() const { return commands_dropped_; }

  static constexpr std::size_t kMaxCommandBytes = 4096;
  static constexpr std::size_t kMaxQueuedCommands = 64;

 private:
  net::Link link_;
  std::vector<std::uint8_t> buffer_;
  std::string partial_;
  bool discarding_ = false;
  std::deque<std::string> commands_;
  std::uint64_t commands_dropped_ = 0;
  std::uint64_t seen_connects_ = 0;
};

}  // namespace netpen::dvl
