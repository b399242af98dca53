#pragma once
// CameraSource: frames from a camera URL (camera_url.hpp) through OpenCV's videoio, with a capture
// thread inside that keeps only the newest frame. docs/video.md describes the pipelines, the time
// stamps and the failure behaviour in full; in short:
// - udp, rtsp and gst: URLs are GStreamer pipelines opened with cv::CAP_GSTREAMER (pipeline() gives
//   the string); v4l2 uses cv::CAP_V4L2; files OpenCV's FFmpeg backend, then its image-sequence one.
// - The thread grabs frames as they come. A live source keeps only the newest one: a frame replaced
//   before read() took it is counted in dropped_overwritten. A file is paced by the reader instead
//   (the next frame is decoded once the previous one was handed out), so no frame of a file is lost.
// - arrival_stamp is the injected clock, called on the capture thread the moment grab() returns (so
//   the clock must be callable from another thread). Subtracting the stream's latency is the
//   runtime's job. stream_pts_s is CAP_PROP_POS_MSEC when the backend gives a finite, non-negative
//   one, else NaN: for RTP/RTSP it is the receiving pipeline's running time (GStreamer stamps
//   buffers on arrival), not the sender's capture time; for files it is the file's own time stamp.
// - read(timeout_ms) waits at most timeout_ms. A stream that stops (the sender gone) shows as
//   timeouts, never as a hang.
// - ended(): the source will give no more frames: end of a file; for live sources a grab failure
//   (end of stream or pipeline error) when reopen_interval_ms is 0. With reopen_interval_ms > 0 a
//   live source is reopened after a failure instead (counted in reopens) and does not end.
//
// OpenCV 4.6's GStreamer backend waits without a time limit, both in open (until the first frame
// is decoded: the frame size comes from the caps on appsink) and in grab (gst_app_sink_pull_sample).
// So both run on the capture thread: the constructor waits open_timeout_ms for the open to finish,
// throws if it failed, and otherwise returns with the open still pending (the stream may start
// later; read() times out until it does). The destructor waits stop_timeout_ms for the thread; a
// thread still blocked inside OpenCV then (a silent stream) is detached, owning its capture, and
// ends with the process or with the next packet.
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "netpen/core/msgs.hpp"
#include "netpen/core/time.hpp"
#include "netpen/video/camera_url.hpp"

namespace netpen::video {

struct CameraSourceOptions {
  int open_timeout_ms = 5000;        // how long the constructor waits for the open to finish (>= 0)
  int latency_ms_jitterbuffer = 0;   // rtpjitterbuffer / rtspsrc latency (ms, >= 0): 0 hands frames on at once
  bool grayscale = true;             // GStreamer: ask the pipeline for GRAY8 (the decoder's luma plane);
                                     // false: BGR, converted to grey with cv::cvtColor
  int reopen_interval_ms = 1000;     // live sources: reopen this long after a grab failure (0: end instead)
  int stop_timeout_ms = 1000;        // destructor: wait this long for the capture thread before detaching it
};

struct CapturedFrame {
  ImageU8 image;
  Time arrival_stamp = 0;   // from the injected clock, when grab() returned
  double stream_pts_s = NAN;  // the backend's time stamp of the frame, when it gives one
  std::uint64_t index = 0;  // 0, 1, 2, ... over every frame the capture thread decoded
};

struct CameraStats {
  std::uint64_t frames = 0;               // frames decoded by the capture thread
  std::uint64_t empty_reads = 0;          // grab() succeeded but no usable image came out (counted, skipped)
  std::uint64_t timeouts = 0;             // read() calls that waited timeout_ms without a new frame
  std::uint64_t dropped_overwritten = 0;  // frames replaced by a newer one before read() took them
  std::uint64_t reopens = 0;              // successful reopens after a failure (live sources)
  std::uint64_t failures = 0;             // grab failures of a live source and failed (re)opens
};

class CameraSource {
 public:
  using Clock = std::function<Time()>;  // the runtime's clock (no hidden clocks); called on the capture thread
  // Throws std::invalid_argument for bad options or a null clock, and std::runtime_error
  // "URL: pipeline failed: PIPELINE: HINT" (or "URL: cannot open ...") when the source cannot be opened.
  CameraSource(const CameraUrl& url, const CameraSourceOptions& options, Clock clock);
  ~CameraSource();  // stops and joins the thread (detaches it after stop_timeout_ms, see above)
  CameraSource(const CameraSource&) = delete;
  CameraSource& operator=(const CameraSource&) = delete;

  // The newest frame not yet handed out, waiting at most timeout_ms (< 0 counts as 0) for one;
  // nullopt after the wait (counted in timeouts), or at once without counting when ended().
  std::optional<CapturedFrame> read(int timeout_ms);
  bool ended() const;
  bool opened() const;  // the open finished (false while a live stream has not delivered a first frame)
  CameraStats stats() const;
  std::string last_error() const;  // the latest failure or state worth telling an operator; "" if none
  std::string pipeline() const;    // the GStreamer pipeline string used (empty for V4L2 and files)
  std::string backend() const;     // OpenCV's backend name once opened ("GSTREAMER", "V4L2", "FFMPEG", ...)


 private:
  struct State;
  static void run(std::shared_ptr<State> state);  // the capture thread
  std::shared_ptr<State> state_;
  std::thread thread_;
};

// The GStreamer pipeline for a udp, rtsp or gst URL (gst: as given); "" for V4L2 and files.
std::string camera_pipeline(const CameraUrl& url, const CameraSourceOptions& options);

}  // namespace netpen::video
