#include "netpen/dvl/client.hpp"

#include <cmath>
#include <stdexcept>

namespace netpen::dvl {

namespace {

net::LinkUrl url_of_kind(std::string_view url, net::LinkKind kind, const char* expected) {
  net::LinkUrl parsed = net::parse_link_url(url);  // throws std::invalid_argument "URL: what"
  if (parsed.kind != kind) throw std::invalid_argument(std::string(url) + ": expected " + expected);
  return parsed;
}

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

std::string with_newline(std::string_view line) {
  std::string out(line);
  if (out.empty() || out.back() != '\n') out += '\n';
  return out;
}

}  // namespace

DvlClient::DvlClient(std::string_view url, Options options, std::function<Time()> clock)
    : options_(options), clock_(std::move(clock)), buffer_(kReadBytes) {
  const net::LinkUrl parsed =
      url_of_kind(url, net::LinkKind::kTcpClient, "tcp:HOST:PORT (the DVL is a TCP server, port 16171)");
  if (options_.connect_timeout_ms < 0 || options_.connect_timeout_ms > 60000) {
    throw std::invalid_argument(std::string(url) + ": connect_timeout_ms must be in 0..60000, got " +
                                std::to_string(options_.connect_timeout_ms));
  }
  if (!std::isfinite(options_.reconnect_interval_s) || options_.reconnect_interval_s < 0.0) {
    throw std::invalid_argument(std::string(url) + ": reconnect_interval_s must be a finite number >= 0");
  }
  if (!clock_) throw std::invalid_argument(std::string(url) + ": no clock given");
  link_ = std::make_unique<net::Link>(parsed, options_.connect_timeout_ms);
  if (!link_->can_send()) next_attempt_ = clock_() + from_seconds(options_.reconnect_interval_s);
}

bool DvlClient::connected() const { return link_->can_send(); }

std::vector<Report> DvlClient::poll(int timeout_ms) {
  if (!link_->can_send() && clock_() >= next_attempt_) {
    ++reconnect_attempts_;
    if (!link_->reconnect(options_.connect_timeout_ms)) {
      next_attempt_ = clock_() + from_seconds(options_.reconnect_interval_s);
    }
  }
  const std::size_t n = link_->receive(buffer_, timeout_ms);
  std::vector<Report> reports = parser_.feed(std::span<const std::uint8_t>(buffer_.data(), n));
  if (link_->stats().disconnects != seen_disconnects_) {  // lost in this read (or its flush)
    seen_disconnects_ = link_->stats().disconnects;
    parser_.reset();  // the tail of a report cut off by the disconnect is no report
    next_attempt_ = clock_() + from_seconds(options_.reconnect_interval_s);
  }
  return reports;
}

bool DvlClient::send_command(std::string_view line) {
  const std::string text = with_newline(line);
  return link_->send(bytes_of(text));
}

DvlClient::Stats DvlClient::stats() const {
  Stats s;
  s.connects = link_->stats().connects;
  s.disconnects = link_->stats().disconnects;
  s.reconnect_attempts = reconnect_attempts_;
  return s;
}

ReportServer::ReportServer(std::string_view url)
    : link_(url_of_kind(url, net::LinkKind::kTcpIn, "tcpin:ADDR:PORT"), 0), buffer_(kMaxCommandBytes) {}

void ReportServer::poll(int timeout_ms) {
  const std::size_t n = link_.receive(buffer_, timeout_ms);
  if (link_.stats().connects != seen_connects_) {  // a new client: nothing of the old one carries over
    seen_connects_ = link_.stats().connects;
    partial_.clear();
    discarding_ = false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const char c = static_cast<char>(buffer_[i]);
    if (c != '\n') {
      if (discarding_) continue;
      if (partial_.size() >= kMaxCommandBytes) {  // overlong: dropped up to its newline
        ++commands_dropped_;
        partial_.clear();
        discarding_ = true;
        continue;
      }
      partial_ += c;
      continue;
    }
    if (discarding_) {
      discarding_ = false;
      continue;
    }
    if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
    if (partial_.empty()) continue;
    if (commands_.size() >= kMaxQueuedCommands) {
      ++commands_dropped_;
    } else {
      commands_.push_back(std::move(partial_));
    }
    partial_.clear();
  }
}

bool ReportServer::send_line(std::string_view line) {
  const std::string text = with_newline(line);
  return link_.send(bytes_of(text));
}

bool ReportServer::send_raw(std::string_view bytes) {
  return link_.send(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

std::optional<std::string> ReportServer::next_command() {
  if (commands_.empty()) return std::nullopt;
  std::string out = std::move(commands_.front());
  commands_.pop_front();
  return out;
}

}  // namespace netpen::dvl
