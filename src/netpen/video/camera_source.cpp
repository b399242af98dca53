#include "netpen/video/camera_source.hpp"

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <utility>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "netpen/video/gst_diagnosis.hpp"

namespace netpen::video {

namespace {

constexpr const char* kRtpH264Caps = "application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=96";

std::string appsink_tail(const CameraSourceOptions& o) {
  return std::string(" ! avdec_h264 ! videoconvert ! video/x-raw,format=") + (o.grayscale ? "GRAY8" : "BGR") +
         " ! appsink drop=true max-buffers=1 sync=false";
}

bool is_live(CameraKind kind) { return kind != CameraKind::kFile; }

// A decoded frame as netpen's grey image; false if the Mat is not 8-bit with 1, 3 or 4 channels.
bool to_image(const cv::Mat& mat, ImageU8* out) {
  if (mat.empty() || mat.depth() != CV_8U) return false;
  cv::Mat grey;
  switch (mat.channels()) {
    case 1: grey = mat; break;
    case 3: cv::cvtColor(mat, grey, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(mat, grey, cv::COLOR_BGRA2GRAY); break;
    default: return false;
  }
  out->width = grey.cols;
  out->height = grey.rows;
  out->pixels.resize(static_cast<std::size_t>(grey.cols) * static_cast<std::size_t>(grey.rows));
  for (int r = 0; r < grey.rows; ++r)
    std::copy_n(grey.ptr<std::uint8_t>(r), grey.cols, out->pixels.data() + static_cast<std::size_t>(r) * grey.cols);
  return true;
}

}  // namespace

std::string camera_pipeline(const CameraUrl& url, const CameraSourceOptions& o) {
  const std::string latency = std::to_string(o.latency_ms_jitterbuffer);
  switch (url.kind) {
    case CameraKind::kRtpH264Udp:
      return "udpsrc address=" + url.host + " port=" + std::to_string(url.port) + " caps=\"" + kRtpH264Caps +
             "\" ! rtpjitterbuffer latency=" + latency + " ! rtph264depay" + appsink_tail(o);
    case CameraKind::kRtsp:
      return "rtspsrc location=\"" + url.text + "\" latency=" + latency + " ! rtph264depay" + appsink_tail(o);
    case CameraKind::kGstreamer: return url.path;
    case CameraKind::kV4l2:
    case CameraKind::kFile: return "";
  }
  return "";
}

struct CameraSource::State {
  CameraUrl url;
  CameraSourceOptions options;
  Clock clock;
  std::string pipeline;

  mutable std::mutex mutex;
  std::condition_variable changed;
  enum class Open { kOpening, kOpen, kFailed } open = Open::kOpening;
  bool constructed = false;  // the constructor stopped waiting: a failed open is no longer thrown
  bool stop = false;
  bool finished = false;  // the thread has left run()
  bool ended = false;
  std::optional<CapturedFrame> latest;  // decoded, not yet handed out
  std::uint64_t next_index = 0;
  CameraStats stats;
  std::string last_error;
  std::string open_error;  // why the first open failed (thrown by the constructor)
  std::string backend;

  // Opens `cap` for the URL; on failure returns false with the reason in *why. Runs on the thread.
  bool open_capture(cv::VideoCapture& cap, std::string* why) const {
    try {
      switch (url.kind) {
        case CameraKind::kRtpH264Udp:
        case CameraKind::kRtsp:
        case CameraKind::kGstreamer:
          if (cap.open(pipeline, cv::CAP_GSTREAMER)) return true;
          *why = url.text + ": pipeline failed: " + pipeline + ": " + detail::diagnose_pipeline(pipeline);
          return false;
        case CameraKind::kV4l2:
          if (cap.open(url.path, cv::CAP_V4L2)) return true;
          *why = url.text + ": cannot open the V4L2 device " + url.path +
                 (std::filesystem::exists(url.path) ? " (it exists: busy, not a capture device, or no permission: "
                                                      "check v4l2-ctl --list-devices and the video group)"
                                                    : " (no such device)");
          return false;
        case CameraKind::kFile:
          if (url.path.find('%') == std::string::npos && !std::filesystem::exists(url.path)) {
            *why = url.text + ": cannot open " + url.path + ": no such file";
            return false;
          }
          if (cap.open(url.path, cv::CAP_FFMPEG) || cap.open(url.path, cv::CAP_IMAGES)) return true;
          *why = url.text + ": cannot open " + url.path +
                 ": neither OpenCV's FFmpeg backend nor its image-sequence backend reads it";
          return false;
      }
    } catch (const cv::Exception& e) {
      *why = url.text + ": " + (pipeline.empty() ? std::string("open failed") : "pipeline failed: " + pipeline) +
             ": OpenCV: " + e.what();
      return false;
    }
    return false;
  }

  // Waits up to ms or until stop; returns false on stop.
  bool pause(int ms) {
    std::unique_lock lock(mutex);
    return !changed.wait_for(lock, std::chrono::milliseconds(ms), [&] { return stop; });
  }
};

void CameraSource::run(std::shared_ptr<State> s) {
  cv::VideoCapture cap;
  std::string why;
  const bool ok = s->open_capture(cap, &why);
  {
    std::unique_lock lock(s->mutex);
    if (ok) {
      s->open = State::Open::kOpen;
      s->backend = cap.getBackendName();
      if (s->constructed) s->last_error.clear();  // "waiting for the stream" is over
    } else if (!s->constructed) {
      s->open = State::Open::kFailed;
      s->open_error = why;
      s->finished = true;
      s->changed.notify_all();
      return;
    } else {
      ++s->stats.failures;
      s->last_error = why;
    }
  }
  bool is_open = ok;
  cv::Mat mat;
  while (true) {
    {
      std::unique_lock lock(s->mutex);
      if (s->stop) break;
      if (!is_live(s->url.kind) && is_open)  // a file is paced by the reader: decode once the last frame was taken
        s->changed.wait(lock, [&] { return s->stop || !s->latest; });
      if (s->stop) break;
    }
    if (!is_open) {  // reopen after a failure (live sources with reopen_interval_ms > 0)
      if (!s->pause(s->options.reopen_interval_ms)) break;
      cap.release();
      is_open = s->open_capture(cap, &why);
      std::unique_lock lock(s->mutex);
      if (is_open) {
        ++s->stats.reopens;
        s->open = State::Open::kOpen;
        s->backend = cap.getBackendName();
      } else {
        ++s->stats.failures;
        s->last_error = why;
      }
      continue;
    }
    bool grabbed = false;
    std::string grab_error;
    try {
      grabbed = cap.grab();
    } catch (const cv::Exception& e) {
      grab_error = s->url.text + ": grab: OpenCV: " + e.what();
    }
    if (!grabbed) {
      std::unique_lock lock(s->mutex);
      if (s->stop) break;
      if (!is_live(s->url.kind)) {
        s->ended = true;  // end of the file
        s->last_error = grab_error.empty() ? s->url.text + ": end of file after " + std::to_string(s->stats.frames) + " frames"
                                           : grab_error;
        s->changed.notify_all();
        break;
      }
      ++s->stats.failures;
      s->last_error = !grab_error.empty() ? grab_error
                                          : s->url.text + ": grab failed (end of stream or pipeline error" +
                                                (s->pipeline.empty() || s->url.kind == CameraKind::kGstreamer  // a gst: URL is its pipeline
                                                     ? std::string(")")
                                                     : "; pipeline " + s->pipeline + ")");
      if (s->options.reopen_interval_ms <= 0) {
        s->ended = true;
        s->changed.notify_all();
        break;
      }
      is_open = false;
      continue;
    }
    const Time arrival = s->clock();
    double pts_ms = NAN;
    bool retrieved = false;
    try {
      retrieved = cap.retrieve(mat);
      pts_ms = cap.get(cv::CAP_PROP_POS_MSEC);
    } catch (const cv::Exception& e) {
      std::unique_lock lock(s->mutex);
      s->last_error = s->url.text + ": retrieve: OpenCV: " + e.what();
    }
    CapturedFrame frame;
    if (!retrieved || !to_image(mat, &frame.image)) {
      std::unique_lock lock(s->mutex);
      ++s->stats.empty_reads;
      continue;
    }
    frame.arrival_stamp = arrival;
    frame.stream_pts_s = std::isfinite(pts_ms) && pts_ms >= 0.0 ? pts_ms * 1e-3 : NAN;
    std::unique_lock lock(s->mutex);
    frame.index = s->next_index++;
    if (s->latest) ++s->stats.dropped_overwritten;
    s->latest = std::move(frame);
    ++s->stats.frames;
    s->changed.notify_all();
  }
  cap.release();
  std::unique_lock lock(s->mutex);
  s->finished = true;
  s->changed.notify_all();
}

CameraSource::CameraSource(const CameraUrl& url, const CameraSourceOptions& options, Clock clock)
    : state_(std::make_shared<State>()) {
  const auto check = [&](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(url.text + ": camera option " + what);
  };
  check(options.open_timeout_ms >= 0, "open_timeout_ms must be >= 0");
  check(options.latency_ms_jitterbuffer >= 0, "latency_ms_jitterbuffer must be >= 0");
  check(options.reopen_interval_ms >= 0, "reopen_interval_ms must be >= 0");
  check(options.stop_timeout_ms >= 0, "stop_timeout_ms must be >= 0");
  check(static_cast<bool>(clock), "clock: none given");
  state_->url = url;
  state_->options = options;
  state_->clock = std::move(clock);
  state_->pipeline = camera_pipeline(url, options);
  thread_ = std::thread(&CameraSource::run, state_);
  std::unique_lock lock(state_->mutex);
  state_->changed.wait_for(lock, std::chrono::milliseconds(options.open_timeout_ms),
                           [&] { return state_->open != State::Open::kOpening; });
  if (state_->open == State::Open::kFailed) {
    const std::string why = state_->open_error;
    lock.unlock();
    thread_.join();  // it has returned already
    throw std::runtime_error(why);
  }
  state_->constructed = true;
  if (state_->open == State::Open::kOpening)
    state_->last_error = url.text + ": waiting for the stream (not opened after " + std::to_string(options.open_timeout_ms) +
                         " ms: OpenCV's GStreamer open returns with the first decoded frame)";
}

CameraSource::~CameraSource() {
  std::unique_lock lock(state_->mutex);
  state_->stop = true;
  state_->changed.notify_all();
  const bool finished = state_->changed.wait_for(lock, std::chrono::milliseconds(state_->options.stop_timeout_ms),
                                                 [&] { return state_->finished; });
  lock.unlock();
  if (finished)
    thread_.join();
  else
    thread_.detach();  // blocked inside OpenCV on a silent stream; it owns its share of the state
}

std::optional<CapturedFrame> CameraSource::read(int timeout_ms) {
  std::unique_lock lock(state_->mutex);
  if (!state_->latest && !state_->ended)
    state_->changed.wait_for(lock, std::chrono::milliseconds(std::max(timeout_ms, 0)),
                             [&] { return state_->latest.has_value() || state_->ended; });
  if (state_->latest) {
    std::optional<CapturedFrame> out = std::move(state_->latest);
    state_->latest.reset();
    state_->changed.notify_all();  // a file's thread decodes the next frame
    return out;
  }
  if (!state_->ended) ++state_->stats.timeouts;
  return std::nullopt;
}

bool CameraSource::ended() const {
  std::lock_guard lock(state_->mutex);
  return state_->ended && !state_->latest;
}

bool CameraSource::opened() const {
  std::lock_guard lock(state_->mutex);
  return state_->open == State::Open::kOpen;
}

CameraStats CameraSource::stats() const {
  std::lock_guard lock(state_->mutex);
  return state_->stats;
}

std::string CameraSource::last_error() const {
  std::lock_guard lock(state_->mutex);
  return state_->last_error;
}

std::string CameraSource::pipeline() const { return state_->pipeline; }

std::string CameraSource::backend() const {
  std::lock_guard lock(state_->mutex);
  return state_->backend;
}

}  // namespace netpen::video
