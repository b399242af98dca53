#include "netpen/net/link.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdexcept>
#include <unistd.h>

namespace netpen::net {

namespace {

bool is_listening(LinkKind k) { return k == LinkKind::kUdpIn || k == LinkKind::kTcpIn; }
bool is_tcp(LinkKind k) { return k == LinkKind::kTcpClient || k == LinkKind::kTcpIn; }

[[noreturn]] void bad_url(std::string_view url, const std::string& what) {
  throw std::invalid_argument(std::string(url) + ": " + what);
}

struct Resolved {
  sockaddr_storage address{};
  socklen_t length = 0;
  int family = AF_INET;
};

Resolved resolve(const LinkUrl& url) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = is_tcp(url.kind) ? SOCK_STREAM : SOCK_DGRAM;
  hints.ai_flags = AI_NUMERICSERV | (is_listening(url.kind) ? AI_PASSIVE : 0);
  addrinfo* found = nullptr;
  const std::string port = std::to_string(url.port);
  const int rc = ::getaddrinfo(url.host.c_str(), port.c_str(), &hints, &found);
  if (rc != 0 || found == nullptr) {
    throw std::runtime_error(url.text + ": cannot resolve '" + url.host + "': " + ::gai_strerror(rc));
  }
  Resolved out;
  std::memcpy(&out.address, found->ai_addr, found->ai_addrlen);
  out.length = found->ai_addrlen;
  out.family = found->ai_family;
  ::freeaddrinfo(found);
  return out;
}

int open_socket(int family, int type) {
  return ::socket(family, type | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
}

bool same_address(const sockaddr_storage& a, socklen_t la, const sockaddr_storage& b, socklen_t lb) {
  return la == lb && std::memcmp(&a, &b, la) == 0;
}

bool would_block(int err) { return err == EAGAIN || err == EWOULDBLOCK || err == EINTR; }

}  // namespace

LinkUrl parse_link_url(std::string_view url) {
  LinkUrl out;
  out.text = std::string(url);
  const std::size_t colon = url.find(':');
  if (colon == std::string_view::npos) bad_url(url, "expected SCHEME:HOST:PORT (udpin, udpout, tcp or tcpin)");
  const std::string_view scheme = url.substr(0, colon);
  if (scheme == "udpin") {
    out.kind = LinkKind::kUdpIn;
  } else if (scheme == "udpout") {
    out.kind = LinkKind::kUdpOut;
  } else if (scheme == "tcp") {
    out.kind = LinkKind::kTcpClient;
  } else if (scheme == "tcpin") {
    out.kind = LinkKind::kTcpIn;
  } else {
    bad_url(url, "unknown scheme '" + std::string(scheme) + "' (expected udpin, udpout, tcp or tcpin)");
  }
  std::string_view rest = url.substr(colon + 1);
  std::string_view host;
  std::string_view port;
  if (!rest.empty() && rest.front() == '[') {
    const std::size_t close = rest.find(']');
    if (close == std::string_view::npos) bad_url(url, "missing ']' after an IPv6 address");
    host = rest.substr(1, close - 1);
    if (close + 1 >= rest.size() || rest[close + 1] != ':') bad_url(url, "expected :PORT after ']'");
    port = rest.substr(close + 2);
  } else {
    const std::size_t sep = rest.rfind(':');
    if (sep == std::string_view::npos) bad_url(url, "expected SCHEME:HOST:PORT, the port is missing");
    host = rest.substr(0, sep);
    port = rest.substr(sep + 1);
    if (host.find(':') != std::string_view::npos) bad_url(url, "an IPv6 address goes in brackets, e.g. [::1]:14550");
  }
  if (host.empty()) bad_url(url, "empty host");
  if (port.empty()) bad_url(url, "empty port");
  unsigned long value = 0;
  for (const char c : port) {
    if (c < '0' || c > '9') bad_url(url, "port '" + std::string(port) + "' is not a number");
    value = value * 10 + static_cast<unsigned long>(c - '0');
    if (value > 65535) break;
  }
  const bool listening = is_listening(out.kind);
  if (value > 65535) bad_url(url, listening ? "port out of range (0..65535)" : "port out of range (1..65535)");
  if (value == 0 && !listening) bad_url(url, "port 0 is only valid for udpin and tcpin (any free port)");
  out.host = std::string(host);
  out.port = static_cast<std::uint16_t>(value);
  return out;
}

Link::Link(const LinkUrl& url, int connect_timeout_ms) : url_(url) {
  const Resolved where = resolve(url_);
  switch (url_.kind) {
    case LinkKind::kUdpIn:
    case LinkKind::kTcpIn: {
      socket_ = open_socket(where.family, url_.kind == LinkKind::kUdpIn ? SOCK_DGRAM : SOCK_STREAM);
      if (socket_ < 0) throw std::runtime_error(url_.text + ": socket: " + std::strerror(errno));
      if (url_.kind == LinkKind::kTcpIn) {
        const int one = 1;
        ::setsockopt(socket_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      }
      if (::bind(socket_, reinterpret_cast<const sockaddr*>(&where.address), where.length) != 0) {
        const int err = errno;
        ::close(socket_);
        socket_ = -1;
        throw std::runtime_error(url_.text + ": bind: " + std::strerror(err));
      }
      if (url_.kind == LinkKind::kTcpIn && ::listen(socket_, 4) != 0) {
        const int err = errno;
        ::close(socket_);
        socket_ = -1;
        throw std::runtime_error(url_.text + ": listen: " + std::strerror(err));
      }
      break;
    }
    case LinkKind::kUdpOut:
      socket_ = open_socket(where.family, SOCK_DGRAM);
      if (socket_ < 0) throw std::runtime_error(url_.text + ": socket: " + std::strerror(errno));
      peer_ = where.address;
      peer_length_ = where.length;
      break;
    case LinkKind::kTcpClient:
      peer_ = where.address;
      peer_length_ = where.length;
      connect_client(connect_timeout_ms);
      break;
  }
}

Link::~Link() {
  if (connection_ >= 0) ::close(connection_);
  if (socket_ >= 0) ::close(socket_);
}

void Link::fail(const char* what, int err) {
  ++stats_.socket_errors;
  last_error_ = url_.text + ": " + what + ": " + std::strerror(err);
}

void Link::close_connection() {
  if (url_.kind == LinkKind::kTcpClient) {
    if (socket_ >= 0) ::close(socket_);
    socket_ = -1;
    if (tcp_connected_) ++stats_.disconnects;
    tcp_connected_ = false;
  } else if (url_.kind == LinkKind::kTcpIn && connection_ >= 0) {
    ::close(connection_);
    connection_ = -1;
    ++stats_.disconnects;
  }
  tcp_queue_.clear();
}

bool Link::connect_client(int timeout_ms) {
  close_connection();
  socket_ = open_socket(peer_.ss_family, SOCK_STREAM);
  if (socket_ < 0) {
    fail("socket", errno);
    return false;
  }
  const int one = 1;
  ::setsockopt(socket_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  if (::connect(socket_, reinterpret_cast<const sockaddr*>(&peer_), peer_length_) != 0) {
    if (errno != EINPROGRESS) {
      fail("connect", errno);
      close_connection();
      return false;
    }
    pollfd p{socket_, POLLOUT, 0};
    const int ready = ::poll(&p, 1, timeout_ms < 0 ? 0 : timeout_ms);
    if (ready <= 0) {
      ++stats_.socket_errors;
      last_error_ = url_.text + ": connect: no answer within " + std::to_string(timeout_ms) + " ms";
      close_connection();
      return false;
    }
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(socket_, SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) {
      fail("connect", err);
      close_connection();
      return false;
    }
  }
  tcp_connected_ = true;
  ++stats_.connects;
  return true;
}

bool Link::reconnect(int timeout_ms) {
  if (url_.kind != LinkKind::kTcpClient) return can_send();
  return connect_client(timeout_ms);
}

bool Link::can_send() const {
  switch (url_.kind) {
    case LinkKind::kUdpOut: return true;
    case LinkKind::kUdpIn: return peer_length_ != 0;
    case LinkKind::kTcpClient: return tcp_connected_;
    case LinkKind::kTcpIn: return connection_ >= 0;
  }
  return false;
}

std::uint16_t Link::local_port() const {
  if (socket_ < 0) return 0;
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  if (::getsockname(socket_, reinterpret_cast<sockaddr*>(&a), &len) != 0) return 0;
  if (a.ss_family == AF_INET) return ntohs(reinterpret_cast<const sockaddr_in*>(&a)->sin_port);
  if (a.ss_family == AF_INET6) return ntohs(reinterpret_cast<const sockaddr_in6*>(&a)->sin6_port);
  return 0;
}

void Link::flush_tcp() {
  const int fd = url_.kind == LinkKind::kTcpIn ? connection_ : socket_;
  if (fd < 0 || tcp_queue_.empty()) return;
  const ssize_t n = ::send(fd, tcp_queue_.data(), tcp_queue_.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  if (n > 0) {
    stats_.bytes_sent += static_cast<std::uint64_t>(n);
    tcp_queue_.erase(tcp_queue_.begin(), tcp_queue_.begin() + n);
  } else if (n < 0 && !would_block(errno)) {
    fail("send", errno);
    close_connection();
  }
}

bool Link::send(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return true;
  if (!can_send()) {
    ++stats_.send_dropped;
    return false;
  }
  if (!is_tcp(url_.kind)) {
    const ssize_t n = ::sendto(socket_, bytes.data(), bytes.size(), MSG_DONTWAIT,
                               reinterpret_cast<const sockaddr*>(&peer_), peer_length_);
    if (n < 0) {
      // ECONNREFUSED here is an ICMP report from an earlier datagram: nobody listens (yet).
      if (!would_block(errno)) fail("sendto", errno);
      ++stats_.send_dropped;
      return false;
    }
    stats_.bytes_sent += static_cast<std::uint64_t>(n);
    return true;
  }
  if (tcp_queue_.size() + bytes.size() > kTcpQueueBytes) {
    ++stats_.send_dropped;
    return false;
  }
  tcp_queue_.insert(tcp_queue_.end(), bytes.begin(), bytes.end());
  flush_tcp();
  return true;
}

std::size_t Link::receive(std::span<std::uint8_t> buffer, int timeout_ms) {
  if (url_.kind == LinkKind::kTcpClient && !tcp_connected_) {
    ::poll(nullptr, 0, timeout_ms < 0 ? 0 : timeout_ms);  // nothing to read: still take the time given
    return 0;
  }
  pollfd fds[2];
  nfds_t count = 0;
  fds[count++] = pollfd{socket_, static_cast<short>(POLLIN | (url_.kind == LinkKind::kTcpClient && !tcp_queue_.empty() ? POLLOUT : 0)), 0};
  if (url_.kind == LinkKind::kTcpIn && connection_ >= 0) {
    fds[count++] = pollfd{connection_, static_cast<short>(POLLIN | (!tcp_queue_.empty() ? POLLOUT : 0)), 0};
  }
  const int ready = ::poll(fds, count, timeout_ms < 0 ? 0 : timeout_ms);
  if (ready < 0) {
    if (errno != EINTR) fail("poll", errno);
    return 0;
  }
  if (ready == 0) return 0;

  if (url_.kind == LinkKind::kUdpIn || url_.kind == LinkKind::kUdpOut) {
    if ((fds[0].revents & (POLLIN | POLLERR)) == 0) return 0;
    sockaddr_storage from{};
    socklen_t from_length = sizeof from;
    const ssize_t n = ::recvfrom(socket_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&from), &from_length);
    if (n < 0) {
      // ECONNREFUSED: an ICMP "port unreachable" for an earlier udpout datagram; nobody listens yet.
      if (!would_block(errno)) fail("recvfrom", errno);
      return 0;
    }
    std::size_t got = static_cast<std::size_t>(n);
    if (got > buffer.size()) {
      ++stats_.truncated_datagrams;
      got = buffer.size();
    }
    if (url_.kind == LinkKind::kUdpIn && !same_address(from, from_length, peer_, peer_length_)) {
      peer_ = from;
      peer_length_ = from_length;
      ++stats_.peer_changes;
    }
    ++stats_.reads;
    stats_.bytes_received += got;
    return got;
  }

  int data_fd = socket_;
  short data_events = fds[0].revents;
  if (url_.kind == LinkKind::kTcpIn) {
    if (fds[0].revents & POLLIN) {
      const int client = ::accept4(socket_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (client >= 0) {
        if (connection_ >= 0) close_connection();  // the new client replaces the old one
        const int one = 1;
        ::setsockopt(client, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        connection_ = client;
        ++stats_.connects;
        ++stats_.peer_changes;
        return 0;  // its data, if any, is read on the next call
      }
      if (!would_block(errno)) fail("accept", errno);
    }
    if (count < 2) return 0;
    data_fd = connection_;
    data_events = fds[1].revents;
  }
  if (data_events & POLLOUT) flush_tcp();
  if (data_fd < 0 || !can_send()) return 0;
  if ((data_events & (POLLIN | POLLHUP | POLLERR)) == 0) return 0;
  const ssize_t n = ::recv(data_fd, buffer.data(), buffer.size(), MSG_DONTWAIT);
  if (n == 0) {
    last_error_ = url_.text + ": connection closed by the peer";
    close_connection();
    return 0;
  }
  if (n < 0) {
    if (!would_block(errno)) {
      fail("recv", errno);
      close_connection();
    }
    return 0;
  }
  ++stats_.reads;
  stats_.bytes_received += static_cast<std::uint64_t>(n);
  return static_cast<std::size_t>(n);
}

}  // namespace netpen::net
