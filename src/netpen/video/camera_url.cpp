#include "netpen/video/camera_url.hpp"

#include <cctype>
#include <stdexcept>

namespace netpen::video {
namespace {

[[noreturn]] void fail(std::string_view url, const std::string& what) {
  throw std::invalid_argument(std::string(url) + ": " + what);
}

int parse_port(std::string_view url, std::string_view digits) {
  const std::string shown(digits);
  if (digits.empty()) fail(url, "missing port");
  if (digits.size() > 5) fail(url, "port must be an integer in 1..65535, got '" + shown + "'");
  int port = 0;
  for (const char c : digits) {
    if (!std::isdigit(static_cast<unsigned char>(c))) fail(url, "port must be an integer in 1..65535, got '" + shown + "'");
    port = port * 10 + (c - '0');
  }
  if (port < 1 || port > 65535) fail(url, "port must be an integer in 1..65535, got '" + shown + "'");
  return port;
}

// "HOST:PORT", "HOST", "[V6]:PORT", "[V6]" into host and port (default_port when absent; 0 = required).
void split_host_port(std::string_view url, std::string_view authority, int default_port, std::string* host, int* port) {
  std::string_view rest;
  if (!authority.empty() && authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) fail(url, "unterminated '[' in the host");
    *host = std::string(authority.substr(1, close - 1));
    rest = authority.substr(close + 1);
    if (!rest.empty() && rest.front() != ':') fail(url, "unexpected text after ']' in the host");
  } else {
    const std::size_t colon = authority.rfind(':');
    *host = std::string(authority.substr(0, colon));
    rest = colon == std::string_view::npos ? std::string_view() : authority.substr(colon);
  }
  if (host->empty()) fail(url, "missing host");
  for (const char c : *host)  // the host goes into a GStreamer pipeline description: nothing that could end a word
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_' && c != ':' && c != '%')
      fail(url, "unexpected character '" + std::string(1, c) + "' in the host");
  if (rest.empty()) {
    if (default_port == 0) fail(url, "missing port");
    *port = default_port;
  } else {
    *port = parse_port(url, rest.substr(1));
  }
}

bool is_scheme_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.'; }

}  // namespace

CameraUrl parse_camera_url(std::string_view url) {
  CameraUrl out;
  out.text = std::string(url);
  if (url.empty()) fail("(empty)", "empty camera URL; expected udp:PORT, rtsp://HOST/PATH, v4l2:/dev/videoN, file:PATH or gst:PIPELINE");
  if (url.find_first_of("\r\n") != std::string_view::npos) fail(url, "line break in the URL");

  // A scheme is letters, digits, + - . before the first ':', starting with a letter (RFC 3986).
  std::string_view scheme;
  const std::size_t colon = url.find(':');
  if (colon != std::string_view::npos && colon > 0 && std::isalpha(static_cast<unsigned char>(url[0]))) {
    bool all = true;
    for (std::size_t i = 0; i < colon; ++i) all = all && is_scheme_char(url[i]);
    if (all) scheme = url.substr(0, colon);
  }
  const std::string_view body = scheme.empty() ? url : url.substr(colon + 1);

  if (scheme.empty()) {  // a plain path
    out.path = std::string(url);
    const std::string_view dev = "/dev/video";
    out.kind = url.substr(0, dev.size()) == dev ? CameraKind::kV4l2 : CameraKind::kFile;
    return out;
  }
  if (scheme == "udp") {
    out.kind = CameraKind::kRtpH264Udp;
    if (body.substr(0, 2) == "//") {
      const std::string_view authority = body.substr(2);
      if (authority.empty()) fail(url, "missing HOST:PORT after udp://");
      if (authority.find('/') != std::string_view::npos) fail(url, "a udp URL has no path: udp://HOST:PORT");
      split_host_port(url, authority, 0, &out.host, &out.port);
    } else {
      out.host = "0.0.0.0";
      out.port = parse_port(url, body);
    }
    return out;
  }
  if (scheme == "rtsp" || scheme == "rtsps" || scheme == "rtspt") {
    out.kind = CameraKind::kRtsp;
    if (body.substr(0, 2) != "//") fail(url, "expected rtsp://HOST[:PORT]/PATH");
    for (const char c : url)  // the URL goes into the pipeline as location="..."
      if (std::isspace(static_cast<unsigned char>(c)) || c == '"' || c == '\\' || c == '!')
        fail(url, "unexpected character in an RTSP URL (white space, quote, backslash or '!'); percent-encode it");
    std::string_view rest = body.substr(2);
    const std::size_t slash = rest.find('/');
    std::string_view authority = rest.substr(0, slash);
    const std::size_t at = authority.rfind('@');
    if (at != std::string_view::npos) authority = authority.substr(at + 1);  // credentials stay in `text`
    if (authority.empty()) fail(url, "missing host");
    split_host_port(url, authority, 554, &out.host, &out.port);
    if (slash == std::string_view::npos || slash + 1 == rest.size()) fail(url, "empty path: expected rtsp://HOST[:PORT]/PATH");
    out.path = std::string(rest.substr(slash));
    return out;
  }
  if (scheme == "v4l2") {
    out.kind = CameraKind::kV4l2;
    if (body.empty()) fail(url, "empty device path: expected v4l2:/dev/videoN");
    if (body.front() != '/') fail(url, "the device must be an absolute path such as /dev/video0");
    out.path = std::string(body);
    return out;
  }
  if (scheme == "file") {
    out.kind = CameraKind::kFile;
    std::string_view path = body;
    if (path.substr(0, 2) == "//") path = path.substr(2);  // file:///abs/path
    if (path.empty()) fail(url, "empty path: expected file:PATH");
    out.path = std::string(path);
    return out;
  }
  if (scheme == "gst") {
    out.kind = CameraKind::kGstreamer;
    std::size_t b = 0;
    while (b < body.size() && std::isspace(static_cast<unsigned char>(body[b]))) ++b;
    if (b == body.size()) fail(url, "empty pipeline: expected gst:PIPELINE ending in appsink");
    out.path = std::string(body.substr(b));
    if (out.path.find("appsink") == std::string::npos)
      fail(url, "the pipeline must end in appsink (OpenCV reads frames from it), e.g. gst:videotestsrc ! videoconvert ! "
                "video/x-raw,format=GRAY8 ! appsink");
    return out;
  }
  fail(url, "unknown scheme '" + std::string(scheme) +
                "'; expected udp:PORT, udp://HOST:PORT, rtsp://HOST[:PORT]/PATH, v4l2:/dev/videoN, file:PATH, gst:PIPELINE "
                "or a plain path");
}

const char* to_string(CameraKind kind) {
  switch (kind) {
    case CameraKind::kRtpH264Udp: return "udp";
    case CameraKind::kRtsp: return "rtsp";
    case CameraKind::kV4l2: return "v4l2";
    case CameraKind::kFile: return "file";
    case CameraKind::kGstreamer: return "gst";
  }
  return "?";
}

}  // namespace netpen::video
