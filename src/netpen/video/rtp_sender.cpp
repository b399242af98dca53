#include "netpen/video/rtp_sender.hpp"

#include <cctype>
#include <cmath>
#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "netpen/video/gst_diagnosis.hpp"

namespace netpen::video {

std::string rtp_sender_pipeline(const RtpSenderOptions& o) {
  return "appsrc ! videoconvert ! x264enc tune=zerolatency speed-preset=ultrafast bitrate=" +
         std::to_string(o.bitrate_kbps) + " key-int-max=" + std::to_string(o.key_int) +
         " ! rtph264pay config-interval=1 pt=96 ! udpsink host=" + o.host + " port=" + std::to_string(o.port) +
         " sync=false";
}

RtpH264Sender::RtpH264Sender(const RtpSenderOptions& options) : options_(options) {
  const auto check = [&](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("RTP sender: " + what);
  };
  check(!options.host.empty(), "host: empty");
  for (const char c : options.host)
    check(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == ':' || c == '_',
          "host: unexpected character '" + std::string(1, c) + "' in '" + options.host + "'");
  check(options.port >= 1 && options.port <= 65535, "port must be in 1..65535, got " + std::to_string(options.port));
  check(options.width >= 2 && options.height >= 2 && options.width % 2 == 0 && options.height % 2 == 0,
        "width and height must be even and >= 2 (I420), got " + std::to_string(options.width) + "x" +
            std::to_string(options.height));
  check(std::isfinite(options.fps) && options.fps > 0 && options.fps <= 1000, "fps must be in (0, 1000]");
  check(options.bitrate_kbps >= 1 && options.bitrate_kbps <= 2048000, "bitrate_kbps must be in 1..2048000");
  check(options.key_int >= 1, "key_int must be >= 1");
  pipeline_ = rtp_sender_pipeline(options);
  writer_ = std::make_unique<cv::VideoWriter>();
  bool ok = false;
  std::string opencv_error;
  try {
    ok = writer_->open(pipeline_, cv::CAP_GSTREAMER, 0, options.fps, cv::Size(options.width, options.height), false);
  } catch (const cv::Exception& e) {
    opencv_error = std::string(" (OpenCV: ") + e.what() + ")";
  }
  if (!ok)
    throw std::runtime_error("RTP sender: pipeline failed: " + pipeline_ + ": " + detail::diagnose_pipeline(pipeline_) +
                             opencv_error);
}

RtpH264Sender::~RtpH264Sender() = default;  // VideoWriter's destructor sends end-of-stream and stops the pipeline

bool RtpH264Sender::send(const ImageU8& image) {
  if (image.width != options_.width || image.height != options_.height ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height)) {
    ++failures_;
    return false;
  }
  // VideoWriter::write takes a const InputArray: the pixels are not modified.
  const cv::Mat mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.pixels.data()));
  try {
    writer_->write(mat);
  } catch (const cv::Exception&) {
    ++failures_;
    return false;
  }
  ++frames_sent_;
  return true;
}

}  // namespace netpen::video
