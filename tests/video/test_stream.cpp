// The camera stream end to end: RtpH264Sender -> RTP H.264 over UDP on loopback -> CameraSource
// ("udp:PORT", OpenCV's GStreamer backend). Runs inside a network namespace of its own
// (in_netns.sh). 40 frames of an AprilTag (tag36h11, moving and turning, anti-aliased) at 640x480 and
// 20 Hz; each frame carries its index in six black/white blocks. Checked: the frames arrive, the tag
// corners detected in the received frames match those detected in the sent frames, the latency
// send -> arrival (reported), and the stream's loss: bounded timeouts, never a hang.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag36h11.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "netpen/video/camera_source.hpp"
#include "netpen/video/rtp_sender.hpp"
#include "netpen/vision/tag_detector.hpp"

namespace netpen::video {
namespace {

constexpr int kWidth = 640, kHeight = 480, kFrames = 40, kCodeBits = 6;
constexpr int kPort = 5600;

Time steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

cv::Mat tag_bits(int id) {
  apriltag_family_t* tf = tag36h11_create();
  image_u8_t* im = apriltag_to_image(tf, id);
  cv::Mat m = cv::Mat(im->height, im->width, CV_8UC1, im->buf, im->stride).clone();
  image_u8_destroy(im);
  tag36h11_destroy(tf);
  return m;
}

// Frame k: tag 7 (10x10 cells with its white border) about 170 px wide, moved and turned a little per
// frame, drawn at 4x and area-averaged down (sub-pixel edges); the index k in blocks along the bottom.
ImageU8 render_frame(const cv::Mat& bits, int k) {
  constexpr int kSs = 4;
  cv::Mat big(kHeight * kSs, kWidth * kSs, CV_8UC1, cv::Scalar(150));
  cv::Mat tag;
  cv::resize(bits, tag, cv::Size(bits.cols * 68, bits.rows * 68), 0, 0, cv::INTER_NEAREST);
  const double angle_deg = 4.0 + 0.7 * k;
  const cv::Point2f centre(static_cast<float>((200 + 4.3 * k) * kSs), static_cast<float>((190 + 2.1 * k) * kSs));
  cv::Mat A = cv::getRotationMatrix2D(cv::Point2f(0.5f * tag.cols, 0.5f * tag.rows), angle_deg, 1.0);
  A.at<double>(0, 2) += centre.x - 0.5 * tag.cols;
  A.at<double>(1, 2) += centre.y - 0.5 * tag.rows;
  cv::warpAffine(tag, big, A, big.size(), cv::INTER_NEAREST, cv::BORDER_TRANSPARENT);
  cv::Mat small;
  cv::resize(big, small, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
  for (int b = 0; b < kCodeBits; ++b)
    cv::rectangle(small, cv::Rect(40 + 60 * b, 420, 40, 40), cv::Scalar((k >> b) & 1 ? 255 : 0), cv::FILLED);
  ImageU8 out{kWidth, kHeight, std::vector<std::uint8_t>(small.datastart, small.dataend)};
  return out;
}

int decode_index(const ImageU8& im) {
  int k = 0;
  for (int b = 0; b < kCodeBits; ++b) {
    double sum = 0;
    for (int y = 430; y < 450; ++y)
      for (int x = 50 + 60 * b; x < 70 + 60 * b; ++x) sum += im.pixels[static_cast<std::size_t>(y) * im.width + x];
    if (sum / 400.0 > 128) k |= 1 << b;
  }
  return k;
}

std::optional<TagObservation> detect_tag(const vision::TagDetector& detector, const ImageU8& im) {
  const auto tags = detector.detect(im);
  if (tags.size() != 1 || tags[0].id != 7) return std::nullopt;
  return tags[0];
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

TEST(RtpStream, FramesTagCornersLatencyAndLoss) {
  const cv::Mat bits = tag_bits(7);
  std::vector<ImageU8> sent_images;
  for (int k = 0; k < kFrames; ++k) sent_images.push_back(render_frame(bits, k));
  const vision::TagDetector detector;
  std::vector<TagObservation> sent_tags;
  for (int k = 0; k < kFrames; ++k) {
    const auto t = detect_tag(detector, sent_images[k]);
    ASSERT_TRUE(t.has_value()) << "the sent frame " << k << " has no tag: the renderer is wrong";
    ASSERT_EQ(decode_index(sent_images[k]), k);
    sent_tags.push_back(*t);
  }

  // The receiver first, as on a vehicle where netpen may start before the camera: the constructor
  // returns after open_timeout_ms with the open pending (OpenCV's GStreamer open waits for a frame).
  CameraSourceOptions copt;
  copt.open_timeout_ms = 200;
  copt.stop_timeout_ms = 500;
  const auto t_construct = std::chrono::steady_clock::now();
  CameraSource source(parse_camera_url("udp:" + std::to_string(kPort)), copt, steady_ns);
  EXPECT_LT(std::chrono::steady_clock::now() - t_construct, std::chrono::milliseconds(1500));
  EXPECT_FALSE(source.opened());
  EXPECT_NE(source.last_error().find("waiting for the stream"), std::string::npos) << source.last_error();
  EXPECT_FALSE(source.read(100).has_value());
  EXPECT_EQ(source.stats().timeouts, 1u);

  RtpSenderOptions sopt;
  sopt.port = kPort;
  std::vector<Time> send_stamp(kFrames, 0);
  std::uint64_t sender_failures = 0;
  std::thread sender_thread([&] {
    RtpH264Sender sender(sopt);
    // Wrong sizes are refused and counted, and do not disturb the stream.
    ImageU8 wrong{320, 240, std::vector<std::uint8_t>(320 * 240, 0)};
    sender.send(wrong);
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < kFrames; ++k) {
      std::this_thread::sleep_until(start + std::chrono::milliseconds(50 * k));
      send_stamp[k] = steady_ns();
      sender.send(sent_images[k]);
    }
    sender_failures = sender.failures();
  });  // the sender is destroyed when the thread ends: the stream stops

  std::map<int, CapturedFrame> received;  // by decoded index
  std::vector<std::uint64_t> indices;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    auto f = source.read(200);
    if (!f) {
      if (received.count(kFrames - 1) || (!received.empty() && source.stats().timeouts > 8)) break;
      continue;
    }
    ASSERT_EQ(f->image.width, kWidth);
    ASSERT_EQ(f->image.height, kHeight);
    indices.push_back(f->index);
    const int k = decode_index(f->image);
    ASSERT_GE(k, 0);
    ASSERT_LT(k, kFrames);
    received.emplace(k, std::move(*f));
  }
  sender_thread.join();
  EXPECT_EQ(sender_failures, 1u);
  EXPECT_TRUE(source.opened());
  EXPECT_EQ(source.backend(), "GSTREAMER");

  ASSERT_FALSE(received.empty());
  const int first = received.begin()->first;
  // The receiver was listening and frame 0 is a key frame, but frame 0 may be overwritten by frame 1
  // before the first read (both decode right after the open): that is counted, checked below.
  EXPECT_LE(first, 2);
  EXPECT_GE(static_cast<int>(received.size()), 30) << "of " << kFrames - first << " after the first key frame";
  for (std::size_t i = 1; i < indices.size(); ++i) EXPECT_GT(indices[i], indices[i - 1]);

  double max_corner_error_px = 0;
  int detected = 0;
  std::vector<double> latency_ms;
  double previous_pts = -1;
  int with_pts = 0;
  for (const auto& [k, frame] : received) {
    latency_ms.push_back(1e-6 * static_cast<double>(frame.arrival_stamp - send_stamp[k]));
    if (std::isfinite(frame.stream_pts_s)) {
      EXPECT_GT(frame.stream_pts_s, previous_pts);
      previous_pts = frame.stream_pts_s;
      ++with_pts;
    }
    const auto t = detect_tag(detector, frame.image);
    if (!t) continue;
    ++detected;
    for (int c = 0; c < 4; ++c)
      max_corner_error_px = std::max(max_corner_error_px, (t->corners_px[c] - sent_tags[k].corners_px[c]).norm());
  }
  EXPECT_EQ(detected, static_cast<int>(received.size()));
  EXPECT_LE(max_corner_error_px, 1.0);
  const double latency_median_ms = median(latency_ms);
  const double latency_max_ms = *std::max_element(latency_ms.begin(), latency_ms.end());
  const CameraStats s = source.stats();
  const CapturedFrame& a = received.begin()->second;
  const CapturedFrame& b = received.rbegin()->second;
  std::printf("rtp stream: %d frames with a stream pts; pts span %.3f s over arrival span %.3f s\n", with_pts,
              b.stream_pts_s - a.stream_pts_s, 1e-9 * static_cast<double>(b.arrival_stamp - a.arrival_stamp));
  std::printf("rtp stream: %zu of %d frames received (first %d), tag in %d, max corner error %.3f px, latency "
              "send->arrival median %.1f ms, max %.1f ms; stats: frames %llu dropped_overwritten %llu timeouts %llu\n",
              received.size(), kFrames, first, detected, max_corner_error_px, latency_median_ms, latency_max_ms,
              static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.dropped_overwritten),
              static_cast<unsigned long long>(s.timeouts));
  RecordProperty("frames_received", static_cast<int>(received.size()));
  RecordProperty("latency_median_us", static_cast<int>(latency_median_ms * 1000));
  RecordProperty("max_corner_error_millipx", static_cast<int>(max_corner_error_px * 1000));
  // A plausibility bound, not a benchmark: a loaded 2-core machine still decodes 640x480 in far less.
  EXPECT_LT(latency_median_ms, 200.0);
  EXPECT_EQ(s.frames, received.size() + s.dropped_overwritten);

  // Stream loss: the sender is gone. Every read waits its 200 ms and counts a timeout; nothing hangs,
  // and a silent UDP stream does not end the source (the sender may come back).
  for (int i = 0; i < 3; ++i) {
    const std::uint64_t before = source.stats().timeouts;
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(source.read(200).has_value());
    const double waited_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(waited_ms, 190.0);
    EXPECT_LT(waited_ms, 1000.0);
    EXPECT_EQ(source.stats().timeouts, before + 1);
    EXPECT_FALSE(source.ended());
  }
}

// The sender comes back after a pause: the same source delivers again (the decoder resumes at the
// next key frame, which config-interval=1 precedes with SPS/PPS). And the destructor of a source on a
// silent stream returns within its stop_timeout_ms.
TEST(RtpStream, ResumesWhenTheSenderReturnsAndDestructsBounded) {
  const cv::Mat bits = tag_bits(7);
  const ImageU8 image = render_frame(bits, 5);
  RtpSenderOptions sopt;
  sopt.port = kPort + 1;
  sopt.key_int = 5;
  const auto burst = [&](int n) {
    RtpH264Sender sender(sopt);
    for (int i = 0; i < n; ++i) {
      sender.send(image);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  };
  CameraSourceOptions copt;
  copt.open_timeout_ms = 0;
  copt.stop_timeout_ms = 300;
  auto source = std::make_unique<CameraSource>(parse_camera_url("udp://127.0.0.1:" + std::to_string(sopt.port)), copt,
                                               steady_ns);
  const auto count_frames = [&](int reads) {
    int n = 0;
    for (int i = 0; i < reads; ++i)
      if (source->read(100)) ++n;
    return n;
  };
  std::thread first([&] { burst(10); });
  const int n1 = count_frames(15);
  first.join();
  EXPECT_GE(n1, 5);
  EXPECT_EQ(count_frames(3), 0);  // silent
  std::thread second([&] { burst(10); });
  const int n2 = count_frames(15);
  second.join();
  EXPECT_GE(n2, 3) << "the source did not resume";
  std::printf("resume: %d frames, silence, then %d frames; timeouts %llu\n", n1, n2,
              static_cast<unsigned long long>(source->stats().timeouts));
  const auto t0 = std::chrono::steady_clock::now();
  source.reset();  // the capture thread waits in OpenCV for a packet that never comes
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1500));
}

}  // namespace
}  // namespace netpen::video
