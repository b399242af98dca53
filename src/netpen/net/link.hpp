#pragma once
// Byte links (MAVLink, the DVL): bytes over UDP or TCP, in the URL forms of MAVProxy and BlueOS.
//   udpin:ADDR:PORT   bind ADDR:PORT and listen; replies go to the last sender (PORT 0: any free port)
//   udpout:HOST:PORT  send to HOST:PORT; anything that comes back to the local port is read
//   tcp:HOST:PORT     TCP client
//   tcpin:ADDR:PORT   TCP server holding one client; a new client replaces the old one (PORT 0: any)
// IPv6 addresses go in brackets: udpin:[::]:14550.
//
// A Link does I/O only: it moves bytes and knows nothing of MAVLink framing (parser.hpp does that).
// Sockets are non-blocking; the only waits are the poll() timeouts the caller passes, and every call
// does a bounded amount of work (one poll, at most one accept and one read). Wire-side failures never
// throw: they are counted in stats() and described by last_error(). Only construction throws, for a
// URL that cannot be set up at all. Resolving a host name may block on the system resolver; numeric
// addresses do not.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <sys/socket.h>
#include <vector>

namespace netpen::net {

enum class LinkKind { kUdpIn, kUdpOut, kTcpClient, kTcpIn };

struct LinkUrl {
  LinkKind kind = LinkKind::kUdpIn;
  std::string host;  // brackets removed
  std::uint16_t port = 0;
  std::string text;  // the URL as given
};

// Throws std::invalid_argument "URL: what", e.g. "udpin:0.0.0.0:99999: port out of range (0..65535)".
LinkUrl parse_link_url(std::string_view url);

struct LinkStats {
  std::uint64_t bytes_received = 0;
  std::uint64_t bytes_sent = 0;        // accepted by the kernel
  std::uint64_t reads = 0;             // datagrams (UDP) or reads (TCP) that returned data
  std::uint64_t truncated_datagrams = 0;  // a datagram longer than the caller's buffer: its tail is lost
  std::uint64_t send_dropped = 0;      // sends refused: no peer yet, not connected, or buffers full
  std::uint64_t peer_changes = 0;      // udpin: a new sender address; tcpin: a new client
  std::uint64_t connects = 0;          // TCP connections made (client) or accepted (server)
  std::uint64_t disconnects = 0;       // TCP connections lost
  std::uint64_t socket_errors = 0;     // failed system calls other than "would block"
};

class Link {
 public:
  // Binds (udpin, tcpin) or resolves (udpout, tcp). A tcp client then connects, waiting at most
  // connect_timeout_ms; if that fails the Link stays unconnected and reconnect() may try again.
  // Throws std::runtime_error "URL: what" if the socket cannot be set up (name not found, port in use).
  Link(const LinkUrl& url, int connect_timeout_ms);
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  // Waits at most timeout_ms (0: not at all) for input, then reads what is there into `buffer`: at
  // most one datagram, or one read of a TCP stream. Returns the number of bytes read (0 on timeout or
  // after a failure, which is counted). Also flushes pending TCP output.
  std::size_t receive(std::span<std::uint8_t> buffer, int timeout_ms);

  // Queues `bytes` (a whole frame, or several) without blocking: one datagram for UDP; for TCP what the
  // kernel does not take now waits in a bounded queue (kTcpQueueBytes) and goes out on the next calls.
  // False, counted in send_dropped, when nothing was queued: udpin before any datagram arrived, TCP
  // not connected, or the queue full. Bytes are never split: a frame goes whole or not at all.
  bool send(std::span<const std::uint8_t> bytes);

  // udpout: always; udpin: once a datagram arrived; tcp/tcpin: while a connection is up.
  bool can_send() const;
  // tcp only: closes any connection and connects again, waiting at most timeout_ms. True if connected.
  bool reconnect(int timeout_ms);

  std::uint16_t local_port() const;  // the bound port (useful with port 0)
  const LinkUrl& url() const { return url_; }
  const LinkStats& stats() const { return stats_; }
  const std::string& last_error() const { return last_error_; }

  static constexpr std::size_t kTcpQueueBytes = 64 * 1024;

 private:
  void fail(const char* what, int err);
  void close_connection();
  bool connect_client(int timeout_ms);
  void flush_tcp();

  LinkUrl url_;
  int socket_ = -1;      // the UDP socket, the TCP client socket, or the tcpin listening socket
  int connection_ = -1;  // tcpin: the accepted client
  bool tcp_connected_ = false;  // tcp client
  sockaddr_storage peer_{};    // udpout and tcp: the remote address; udpin: the last sender
  socklen_t peer_length_ = 0;  // 0: no peer known
  std::vector<std::uint8_t> tcp_queue_;
  LinkStats stats_{};
  std::string last_error_;
};

}  // namespace netpen::net
