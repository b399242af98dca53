// CameraSource on sources that need no network: a file written here, GStreamer's videotestsrc, and
// pipelines that cannot open. The RTP round trip is in test_stream.cpp (in a network namespace).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "netpen/video/camera_source.hpp"
#include "netpen/video/gst_diagnosis.hpp"
#include "netpen/video/rtp_sender.hpp"

namespace netpen::video {
namespace {

namespace fs = std::filesystem;

// A clock that counts: 1000, 2000, ... ns, so every stamp shows which call made it.
struct CountingClock {
  std::shared_ptr<std::atomic<Time>> t = std::make_shared<std::atomic<Time>>(0);
  Time operator()() const { return t->fetch_add(1000) + 1000; }
};

fs::path temp_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("netpen_video_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Frame k: uniform grey 10 + 20 k, so the decoded frame tells its index despite MJPEG's loss.
cv::Mat numbered_frame(int k) { return cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(10 + 20 * k)); }

TEST(CameraSourceFile, GivesEveryFrameInOrderThenEnds) {
  const fs::path dir = temp_dir("file");
  const fs::path path = dir / "clip.avi";
  constexpr int kFrames = 12;
  {
    cv::VideoWriter w(path.string(), cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(160, 120), true);
    ASSERT_TRUE(w.isOpened());
    for (int k = 0; k < kFrames; ++k) w.write(numbered_frame(k));
  }
  CountingClock clock;
  CameraSource source(parse_camera_url("file:" + path.string()), CameraSourceOptions{}, clock);
  EXPECT_TRUE(source.opened());
  EXPECT_EQ(source.pipeline(), "");
  std::vector<CapturedFrame> got;
  for (int i = 0; i < 100 && !source.ended(); ++i) {
    // The reader is slow on purpose: a file is paced by the reader, so nothing is overwritten.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (auto f = source.read(1000)) got.push_back(std::move(*f));
  }
  ASSERT_TRUE(source.ended());
  ASSERT_EQ(got.size(), static_cast<std::size_t>(kFrames));
  for (int k = 0; k < kFrames; ++k) {
    EXPECT_EQ(got[k].index, static_cast<std::uint64_t>(k));
    EXPECT_EQ(got[k].image.width, 160);
    EXPECT_EQ(got[k].image.height, 120);
    double mean = 0;
    for (const std::uint8_t p : got[k].image.pixels) mean += p;
    mean /= static_cast<double>(got[k].image.pixels.size());
    EXPECT_NEAR(mean, 10 + 20 * k, 2.0) << "frame " << k;
    // The file's own time stamps: 10 fps.
    ASSERT_TRUE(std::isfinite(got[k].stream_pts_s)) << k;
    EXPECT_NEAR(got[k].stream_pts_s, 0.1 * k, 1e-6) << k;
    if (k > 0) {
      EXPECT_GT(got[k].arrival_stamp, got[k - 1].arrival_stamp);
    }
  }
  const CameraStats s = source.stats();
  EXPECT_EQ(s.frames, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(s.dropped_overwritten, 0u);
  EXPECT_EQ(s.failures, 0u);
  // Once ended, read() returns at once and does not count a timeout.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(source.read(2000).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(500));
  EXPECT_EQ(source.stats().timeouts, s.timeouts);
  EXPECT_NE(source.last_error().find("end of file after 12 frames"), std::string::npos) << source.last_error();
  fs::remove_all(dir);
}

TEST(CameraSourceFile, ImageSequence) {
  const fs::path dir = temp_dir("images");
  for (int k = 0; k < 3; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "img_%03d.png", k);
    cv::Mat m(48, 64, CV_8UC1, cv::Scalar(50 * (k + 1)));
    ASSERT_TRUE(cv::imwrite((dir / name).string(), m));
  }
  CameraSource source(parse_camera_url((dir / "img_%03d.png").string()), CameraSourceOptions{}, CountingClock{});
  std::vector<int> means;
  for (int i = 0; i < 20 && !source.ended(); ++i)
    if (auto f = source.read(1000)) means.push_back(f->image.pixels[0]);
  EXPECT_TRUE(source.ended());
  EXPECT_EQ(means, (std::vector<int>{50, 100, 150}));
  fs::remove_all(dir);
}

TEST(CameraSourceFile, MissingFileThrowsNamingIt) {
  try {
    CameraSource source(parse_camera_url("file:/nonexistent/dive.mp4"), CameraSourceOptions{}, CountingClock{});
    FAIL() << "opened a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("file:/nonexistent/dive.mp4: cannot open /nonexistent/dive.mp4: no such file"),
              std::string::npos)
        << e.what();
  }
}

TEST(CameraSourceV4l2, MissingDeviceThrows) {
  try {
    CameraSource source(parse_camera_url("v4l2:/dev/video_netpen_none"), CameraSourceOptions{}, CountingClock{});
    FAIL() << "opened a missing device";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open the V4L2 device /dev/video_netpen_none (no such device)"),
              std::string::npos)
        << e.what();
  }
}

TEST(CameraSourceGst, PipelineWithAMissingElementThrowsNamingIt) {
  const std::string url = "gst:videotestsrc ! netpen_no_such_element ! videoconvert ! appsink";
  try {
    CameraSource source(parse_camera_url(url), CameraSourceOptions{}, CountingClock{});
    FAIL() << "opened";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(url + ": pipeline failed: videotestsrc ! netpen_no_such_element", 0), 0u) << what;
    EXPECT_NE(what.find("GStreamer has no element 'netpen_no_such_element'"), std::string::npos) << what;
  }
}

TEST(CameraSourceGst, LiveSourceKeepsTheNewestFrameAndCountsTheRest) {
  // 100 frames at 50 fps, then end of stream; with reopen_interval_ms = 0 the source then ends.
  const std::string url =
      "gst:videotestsrc is-live=true num-buffers=100 pattern=ball ! video/x-raw,width=160,height=120,framerate=50/1 ! "
      "videoconvert ! video/x-raw,format=GRAY8 ! appsink drop=true max-buffers=1 sync=false";
  CameraSourceOptions o;
  o.reopen_interval_ms = 0;
  CountingClock clock;
  CameraSource source(parse_camera_url(url), o, clock);
  EXPECT_EQ(source.backend(), "GSTREAMER");
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // about 20 frames come and go unread
  std::uint64_t handed = 0;
  std::uint64_t last_index = 0;
  Time last_stamp = 0;
  for (int i = 0; i < 200 && !source.ended(); ++i) {
    auto f = source.read(500);
    if (!f) continue;
    if (handed > 0) {
      EXPECT_GT(f->index, last_index);
      EXPECT_GT(f->arrival_stamp, last_stamp);
    }
    EXPECT_EQ(f->image.width, 160);
    EXPECT_EQ(f->image.pixels.size(), 160u * 120u);
    last_index = f->index;
    last_stamp = f->arrival_stamp;
    ++handed;
  }
  ASSERT_TRUE(source.ended());
  const CameraStats s = source.stats();
  // Every decoded frame was either handed out or overwritten: nothing is lost without a count.
  EXPECT_EQ(s.frames, handed + s.dropped_overwritten);
  EXPECT_GE(s.dropped_overwritten, 10u);
  EXPECT_GE(s.frames, 90u);  // videotestsrc's 100 (appsink may drop one while the reader is slow)
  EXPECT_EQ(s.failures, 1u);  // the end of stream, which ended the live source
  // The clock was called once per decoded frame, on the capture thread.
  EXPECT_EQ(clock.t->load(), static_cast<Time>(1000 * (s.frames)));
}

TEST(CameraSourceGst, LiveSourceIsReopenedAfterEndOfStream) {
  const std::string url =
      "gst:videotestsrc is-live=true num-buffers=5 ! video/x-raw,width=64,height=48,framerate=50/1 ! videoconvert ! "
      "video/x-raw,format=GRAY8 ! appsink";
  CameraSourceOptions o;
  o.reopen_interval_ms = 50;
  CameraSource source(parse_camera_url(url), o, CountingClock{});
  std::uint64_t handed = 0;
  for (int i = 0; i < 100 && source.stats().reopens < 2; ++i)
    if (source.read(100)) ++handed;
  const CameraStats s = source.stats();
  EXPECT_GE(s.reopens, 2u);
  EXPECT_GE(s.failures, 2u);
  EXPECT_GE(s.frames, 10u);  // 5 per open
  EXPECT_FALSE(source.ended());
  EXPECT_NE(source.last_error().find("grab failed"), std::string::npos) << source.last_error();
}

TEST(CameraSourceOptionsCheck, BadOptionsAreRejected) {
  CameraSourceOptions o;
  o.open_timeout_ms = -1;
  EXPECT_THROW(CameraSource(parse_camera_url("file:x.avi"), o, CountingClock{}), std::invalid_argument);
  EXPECT_THROW(CameraSource(parse_camera_url("file:x.avi"), CameraSourceOptions{}, CameraSource::Clock{}),
               std::invalid_argument);
}

TEST(GstDiagnosis, ElementNamesOfAPipeline) {
  EXPECT_EQ(detail::pipeline_elements("udpsrc port=5600 caps=\"application/x-rtp,a=b ! c\" ! rtph264depay ! "
                                      "video/x-raw,format=GRAY8 ! tee name=t t. ! queue ! appsink"),
            (std::vector<std::string>{"udpsrc", "rtph264depay", "tee", "queue", "appsink"}));
  EXPECT_EQ(detail::package_of_element("avdec_h264"), "gstreamer1.0-libav");
  EXPECT_EQ(detail::package_of_element("x264enc"), "gstreamer1.0-plugins-ugly");
}

TEST(RtpSender, RejectsBadOptionsAndWrongSizes) {
  RtpSenderOptions bad;
  bad.width = 641;
  EXPECT_THROW(RtpH264Sender{bad}, std::invalid_argument);
  bad = RtpSenderOptions{};
  bad.port = 0;
  EXPECT_THROW(RtpH264Sender{bad}, std::invalid_argument);
  bad = RtpSenderOptions{};
  bad.host = "127.0.0.1 ! fakesink";
  EXPECT_THROW(RtpH264Sender{bad}, std::invalid_argument);
  // Sending (and the wrong-size checks of an open sender) are in test_stream.cpp, in a network
  // namespace of its own: tests here touch no network at all.
}

}  // namespace
}  // namespace netpen::video
