// parse_camera_url: every accepted form, and a clear error for every malformed one.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "netpen/video/camera_url.hpp"
#include "netpen/video/camera_source.hpp"

namespace netpen::video {
namespace {

TEST(CameraUrl, UdpShortFormListensOnEveryInterface) {
  const CameraUrl u = parse_camera_url("udp:5600");
  EXPECT_EQ(u.kind, CameraKind::kRtpH264Udp);
  EXPECT_EQ(u.host, "0.0.0.0");
  EXPECT_EQ(u.port, 5600);
  EXPECT_EQ(u.text, "udp:5600");
}

TEST(CameraUrl, UdpWithHost) {
  const CameraUrl u = parse_camera_url("udp://192.168.2.1:5601");
  EXPECT_EQ(u.kind, CameraKind::kRtpH264Udp);
  EXPECT_EQ(u.host, "192.168.2.1");
  EXPECT_EQ(u.port, 5601);
  const CameraUrl v6 = parse_camera_url("udp://[::]:5600");
  EXPECT_EQ(v6.host, "::");
  EXPECT_EQ(v6.port, 5600);
}

TEST(CameraUrl, Rtsp) {
  const CameraUrl u = parse_camera_url("rtsp://192.168.2.2:8554/video_stream__dev_video2");
  EXPECT_EQ(u.kind, CameraKind::kRtsp);
  EXPECT_EQ(u.host, "192.168.2.2");
  EXPECT_EQ(u.port, 8554);
  EXPECT_EQ(u.path, "/video_stream__dev_video2");
  const CameraUrl d = parse_camera_url("rtsp://user:secret@blueos.local/cam");
  EXPECT_EQ(d.host, "blueos.local");
  EXPECT_EQ(d.port, 554);  // RTSP's default
  EXPECT_EQ(d.path, "/cam");
  EXPECT_EQ(d.text, "rtsp://user:secret@blueos.local/cam");  // credentials stay in the location
}

TEST(CameraUrl, V4l2FileAndGst) {
  EXPECT_EQ(parse_camera_url("v4l2:/dev/video2").kind, CameraKind::kV4l2);
  EXPECT_EQ(parse_camera_url("v4l2:/dev/video2").path, "/dev/video2");
  EXPECT_EQ(parse_camera_url("/dev/video0").kind, CameraKind::kV4l2);
  EXPECT_EQ(parse_camera_url("/dev/video0").path, "/dev/video0");
  EXPECT_EQ(parse_camera_url("file:dive.mp4").kind, CameraKind::kFile);
  EXPECT_EQ(parse_camera_url("file:dive.mp4").path, "dive.mp4");
  EXPECT_EQ(parse_camera_url("file:///data/dive.mp4").path, "/data/dive.mp4");
  EXPECT_EQ(parse_camera_url("runs/frames/img_%04d.png").kind, CameraKind::kFile);
  const CameraUrl g = parse_camera_url("gst:  videotestsrc ! videoconvert ! appsink");
  EXPECT_EQ(g.kind, CameraKind::kGstreamer);
  EXPECT_EQ(g.path, "videotestsrc ! videoconvert ! appsink");
}

// The error names the URL and says what is wrong.
void expect_error(const std::string& url, const std::string& fragment) {
  try {
    parse_camera_url(url);
    ADD_FAILURE() << url << ": accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(url.empty() ? "(empty)" : url, 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << url << " -> " << what;
  }
}

TEST(CameraUrl, MalformedFormsAreRejectedClearly) {
  expect_error("", "empty camera URL");
  expect_error("udp:", "missing port");
  expect_error("udp:0", "1..65535, got '0'");
  expect_error("udp:65536", "1..65535, got '65536'");
  expect_error("udp:5600x", "1..65535, got '5600x'");
  expect_error("udp:-1", "got '-1'");
  expect_error("udp:99999999999", "1..65535");
  expect_error("udp://", "missing HOST:PORT");
  expect_error("udp://0.0.0.0", "missing port");
  expect_error("udp://:5600", "missing host");
  expect_error("udp://0.0.0.0:5600/x", "no path");
  expect_error("udp://[::1:5600", "unterminated '['");
  expect_error("udp://a b:5600", "unexpected character ' '");
  expect_error("udp://h!x:5600", "unexpected character '!'");
  expect_error("rtsp:host/path", "expected rtsp://");
  expect_error("rtsp://host", "empty path");
  expect_error("rtsp://host:8554/", "empty path");
  expect_error("rtsp://host:85x4/p", "got '85x4'");
  expect_error("rtsp:///path", "missing host");
  expect_error("rtsp://host/a b", "unexpected character");
  expect_error("rtsp://host/a\"b", "unexpected character");
  expect_error("v4l2:", "empty device path");
  expect_error("v4l2:video0", "absolute path");
  expect_error("file:", "empty path");
  expect_error("file://", "empty path");
  expect_error("gst:", "empty pipeline");
  expect_error("gst:   ", "empty pipeline");
  expect_error("gst:videotestsrc ! fakesink", "must end in appsink");
  expect_error("http://blueos.local/video", "unknown scheme 'http'");
  expect_error("udpin:0.0.0.0:5600", "unknown scheme 'udpin'");
  expect_error("udp:5600\n", "line break");
}

TEST(CameraPipeline, UdpIsBlueOsRtpH264WithCaps) {
  CameraSourceOptions o;
  o.latency_ms_jitterbuffer = 30;
  const std::string p = camera_pipeline(parse_camera_url("udp:5600"), o);
  EXPECT_EQ(p,
            "udpsrc address=0.0.0.0 port=5600 caps=\"application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,"
            "payload=96\" ! rtpjitterbuffer latency=30 ! rtph264depay ! avdec_h264 ! videoconvert ! "
            "video/x-raw,format=GRAY8 ! appsink drop=true max-buffers=1 sync=false");
  o.grayscale = false;
  const std::string r = camera_pipeline(parse_camera_url("rtsp://10.0.0.2:8554/cam"), o);
  EXPECT_EQ(r,
            "rtspsrc location=\"rtsp://10.0.0.2:8554/cam\" latency=30 ! rtph264depay ! avdec_h264 ! videoconvert ! "
            "video/x-raw,format=BGR ! appsink drop=true max-buffers=1 sync=false");
  EXPECT_EQ(camera_pipeline(parse_camera_url("/dev/video0"), o), "");
  EXPECT_EQ(camera_pipeline(parse_camera_url("gst:a ! appsink"), o), "a ! appsink");
}

}  // namespace
}  // namespace netpen::video
