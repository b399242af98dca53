#pragma once
// Camera URLs: where the onboard stack's images come from.
//   udp:PORT, udp://HOST:PORT   RTP H.264 over UDP, as BlueOS streams it (default port 5600); HOST is
//                               the local address to bind (0.0.0.0: every interface; a multicast
//                               group is joined)
//   rtsp://[USER:PASS@]HOST[:PORT]/PATH   an RTSP server (port 554 when not given); H.264
//   v4l2:/dev/videoN, /dev/videoN         a V4L2 device
//   file:PATH, or a plain PATH  a video file or an image sequence (OpenCV's FFmpeg / image backends)
//   gst:PIPELINE                a full GStreamer pipeline ending in appsink (GRAY8 or BGR)
// Parsing is pure: nothing is opened here (camera_source.hpp does that).
#include <string>
#include <string_view>

namespace netpen::video {

enum class CameraKind { kRtpH264Udp, kRtsp, kV4l2, kFile, kGstreamer };

struct CameraUrl {
  CameraKind kind = CameraKind::kRtpH264Udp;
  std::string text;  // the URL as given
  std::string host;  // udp: local bind address; rtsp: server (brackets of an IPv6 literal removed)
  int port = 0;      // udp, rtsp
  std::string path;  // rtsp: "/PATH"; v4l2: device; file: path; gst: the pipeline
};

// Throws std::invalid_argument "URL: what is wrong", e.g. "udp:70000: port must be an integer in
// 1..65535, got '70000'".
CameraUrl parse_camera_url(std::string_view url);

const char* to_string(CameraKind kind);

}  // namespace netpen::video
