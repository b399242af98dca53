// netpen camera-probe: open a camera URL (docs/video.md) for a bounded time and print what arrives:
// frame size, rate, the spacing of arrivals, how old frames are when read, the stream's own time
// stamps against arrival, and CameraSource's counters. The operator's check that the BlueOS stream
// (udp:5600) or a camera works before flying on it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "netpen/video/camera_source.hpp"
#include "signals.hpp"

namespace netpen::app {

namespace {

Time steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

}  // namespace

void register_camera_probe(CLI::App& app) {
  struct Opts {
    std::string url;
    double seconds = 10.0;
    int latency_ms = 0;
    int open_timeout_ms = 5000;
    bool color = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "camera-probe",
      "Open a camera (udp:PORT, udp://HOST:PORT, rtsp://HOST[:PORT]/PATH, v4l2:/dev/videoN, file:PATH, gst:PIPELINE) "
      "for a bounded time and print the frame rate, arrival spacing, frame age at read and the source's counters.");
  sub->add_option("URL", o->url, "camera URL, e.g. udp:5600 (BlueOS's RTP H.264 stream)")->required();
  sub->add_option("--seconds", o->seconds, "how long to read (default 10)")->check(kFinite)->check(CLI::Range(0.1, 86400.0));
  sub->add_option("--jitterbuffer-ms", o->latency_ms, "rtpjitterbuffer / rtspsrc latency in ms (default 0)")
      ->check(CLI::Range(0, 10000));
  sub->add_option("--open-timeout-ms", o->open_timeout_ms, "how long to wait for the open (default 5000)")
      ->check(CLI::Range(0, 600000));
  sub->add_flag("--bgr", o->color, "ask the GStreamer pipeline for BGR and convert to grey (default: GRAY8)");
  sub->callback([o] {
    video::CameraUrl url;
    try {
      url = video::parse_camera_url(o->url);
    } catch (const std::invalid_argument& e) {
      throw CommandError(e.what(), 2);
    }
    video::CameraSourceOptions options;
    options.latency_ms_jitterbuffer = o->latency_ms;
    options.open_timeout_ms = o->open_timeout_ms;
    options.grayscale = !o->color;
    const std::string pipeline = video::camera_pipeline(url, options);
    if (!pipeline.empty()) std::printf("pipeline: %s\n", pipeline.c_str());
    const Time start = steady_ns();
    std::unique_ptr<video::CameraSource> source;
    try {
      source = std::make_unique<video::CameraSource>(url, options, steady_ns);
    } catch (const std::runtime_error& e) {
      throw CommandError(e.what(), 1);
    }
    if (!source->last_error().empty()) std::printf("%s\n", source->last_error().c_str());
    const auto* stop = install_interrupt_handler();
    const Time end = start + from_seconds(o->seconds);
    std::vector<double> spacing_ms, age_ms, pts_minus_arrival_ms;
    Time first_arrival = -1, last_arrival = -1, next_report = start + kNanosecondsPerSecond;
    std::uint64_t frames = 0, frames_this_second = 0;
    int width = 0, height = 0;
    double first_pts = NAN;
    while (!stop->load() && steady_ns() < end && !source->ended()) {
      const Time now = steady_ns();
      if (now >= next_report) {
        std::printf("%6.1f s: %llu frames/s\n", to_seconds(now - start), static_cast<unsigned long long>(frames_this_second));
        frames_this_second = 0;
        next_report += kNanosecondsPerSecond;
      }
      const int wait_ms = static_cast<int>(std::clamp<Time>((std::min(end, next_report) - now) / 1'000'000, 1, 200));
      const auto f = source->read(wait_ms);
      if (!f) continue;
      age_ms.push_back(1e-6 * static_cast<double>(steady_ns() - f->arrival_stamp));
      if (last_arrival >= 0) spacing_ms.push_back(1e-6 * static_cast<double>(f->arrival_stamp - last_arrival));
      if (first_arrival < 0) first_arrival = f->arrival_stamp;
      if (std::isfinite(f->stream_pts_s)) {
        if (!std::isfinite(first_pts)) first_pts = f->stream_pts_s;
        // How the stream's clock drifts against arrival: (pts - pts0) - (arrival - arrival0).
        pts_minus_arrival_ms.push_back(1e3 * (f->stream_pts_s - first_pts) -
                                       1e-6 * static_cast<double>(f->arrival_stamp - first_arrival));
      }
      last_arrival = f->arrival_stamp;
      width = f->image.width;
      height = f->image.height;
      ++frames;
      ++frames_this_second;
    }
    const video::CameraStats s = source->stats();
    std::printf("backend: %s\n", source->backend().empty() ? "(not opened)" : source->backend().c_str());
    std::printf("frames read: %llu (%dx%d)", static_cast<unsigned long long>(frames), width, height);
    if (frames > 1)
      std::printf(", %.2f frames/s", 1e9 * static_cast<double>(frames - 1) / static_cast<double>(last_arrival - first_arrival));
    std::printf("\n");
    if (!spacing_ms.empty())
      std::printf("arrival spacing: median %.1f ms, p95 %.1f ms, max %.1f ms\n", percentile(spacing_ms, 0.5),
                  percentile(spacing_ms, 0.95), percentile(spacing_ms, 1.0));
    if (!age_ms.empty())
      std::printf("age at read (arrival -> handed out): median %.2f ms, max %.2f ms\n", percentile(age_ms, 0.5),
                  percentile(age_ms, 1.0));
    if (!pts_minus_arrival_ms.empty())
      std::printf("stream pts - arrival (relative to the first frame): median %.1f ms, min %.1f, max %.1f\n",
                  percentile(pts_minus_arrival_ms, 0.5), percentile(pts_minus_arrival_ms, 0.0),
                  percentile(pts_minus_arrival_ms, 1.0));
    else
      std::printf("stream pts: none given by the backend\n");
    std::printf("counters: frames %llu, empty_reads %llu, timeouts %llu, dropped_overwritten %llu, reopens %llu, failures %llu%s\n",
                static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.empty_reads),
                static_cast<unsigned long long>(s.timeouts), static_cast<unsigned long long>(s.dropped_overwritten),
                static_cast<unsigned long long>(s.reopens), static_cast<unsigned long long>(s.failures),
                source->ended() ? ", ended" : "");
    if (!source->last_error().empty()) std::printf("last: %s\n", source->last_error().c_str());
    std::printf("latency: the end-to-end delay (capture -> arrival) needs the sender's clock; measure it once with a "
                "clock in view and configure it for the runtime (docs/video.md)\n");
    if (frames == 0) throw CommandError(url.text + ": no frame in " + std::to_string(o->seconds) + " s", 1);
  });
}

}  // namespace netpen::app
