#pragma once
// RtpH264Sender: grey images out as an RTP H.264 stream over UDP, as BlueOS sends its camera (port
// 5600, payload type 96). The simulated vehicle streams its rendered camera with it; CameraSource
// with "udp:PORT" reads it back. One cv::VideoWriter on OpenCV's GStreamer backend:
//   appsrc ! videoconvert ! x264enc tune=zerolatency speed-preset=ultrafast bitrate=KBPS key-int-max=N
//          ! rtph264pay config-interval=1 pt=96 ! udpsink host=HOST port=PORT sync=false
// The writer is opened with isColor=false: appsrc then carries GRAY8, which videoconvert turns into
// I420 for x264enc. config-interval=1 repeats SPS/PPS with every key frame, so a receiver that joins
// late decodes from the next key frame (every key_int frames).
#include <cstdint>
#include <memory>
#include <string>

#include "netpen/core/msgs.hpp"

namespace cv {
class VideoWriter;
}

namespace netpen::video {

struct RtpSenderOptions {
  std::string host = "127.0.0.1";  // destination (unicast or multicast address)
  int port = 5600;                 // 1..65535
  int width = 640, height = 480;   // every image sent must have this size
  double fps = 20;                 // the stream's nominal rate (caps on appsrc); frames are sent when send() is called
  int bitrate_kbps = 4000;         // x264enc bitrate
  int key_int = 20;                // x264enc key-int-max: frames between key frames
};

// The pipeline string for `options` (what RtpH264Sender opens).
std::string rtp_sender_pipeline(const RtpSenderOptions& options);

class RtpH264Sender {
 public:
  // Throws std::invalid_argument for bad options, std::runtime_error "pipeline failed: PIPELINE: HINT"
  // when OpenCV cannot open the writer.
  explicit RtpH264Sender(const RtpSenderOptions& options);
  ~RtpH264Sender();
  RtpH264Sender(const RtpH264Sender&) = delete;
  RtpH264Sender& operator=(const RtpH264Sender&) = delete;

  // Encodes and sends one image; false (counted in failures) if its size differs from the options'
  // or its pixel buffer does not match its size. cv::VideoWriter::write reports nothing, so a
  // failure inside GStreamer after the open is not seen here (udpsink drops silently with no
  // receiver, as UDP does).
  bool send(const ImageU8& image);
  std::uint64_t frames_sent() const { return frames_sent_; }
  std::uint64_t failures() const { return failures_; }
  std::string pipeline() const { return pipeline_; }

 private:
  RtpSenderOptions options_;
  std::string pipeline_;
  std::unique_ptr<cv::VideoWriter> writer_;
  std::uint64_t frames_sent_ = 0;
  std::uint64_t failures_ = 0;
};

}  // namespace netpen::video
