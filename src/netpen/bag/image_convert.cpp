#include "netpen/bag/image_convert.hpp"

#include <algorithm>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace netpen::bag {

const char* grey_encodings() { return "mono8, 8UC1, bgr8, rgb8, bgra8, rgba8, and CompressedImage"; }

GreyStatus to_grey(const BagImage& im, cv::Mat& out, std::string& why) {
  out.release();
  if (im.compressed) {
    try {
      out = cv::imdecode(im.data, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception& e) {
      why = std::string("cv::imdecode: ") + e.what();
      out.release();
      return GreyStatus::kBad;
    }
    if (out.empty()) {
      why = "compressed image (format '" + im.format + "') does not decode";
      return GreyStatus::kBad;
    }
    return GreyStatus::kOk;
  }
  struct Enc {
    const char* name;
    int type, code;  // code -1: already grey
  };
  static constexpr Enc kEnc[] = {{"mono8", CV_8UC1, -1},
                                 {"8UC1", CV_8UC1, -1},
                                 {"bgr8", CV_8UC3, cv::COLOR_BGR2GRAY},
                                 {"rgb8", CV_8UC3, cv::COLOR_RGB2GRAY},
                                 {"bgra8", CV_8UC4, cv::COLOR_BGRA2GRAY},
                                 {"rgba8", CV_8UC4, cv::COLOR_RGBA2GRAY}};
  for (const Enc& e : kEnc) {
    if (im.encoding != e.name) continue;
    const std::uint64_t row = std::uint64_t{im.width} * static_cast<std::uint64_t>(CV_ELEM_SIZE(e.type));
    if (im.width == 0 || im.height == 0) {
      why = "image is " + std::to_string(im.width) + "x" + std::to_string(im.height);
      return GreyStatus::kBad;
    }
    if (im.step < row) {
      why = "row step " + std::to_string(im.step) + " is shorter than a row of " + std::to_string(im.width) + " " +
            e.name + " pixels";
      return GreyStatus::kBad;
    }
    // The last row needs only its pixels, not a whole step.
    const std::uint64_t need = std::uint64_t{im.step} * (im.height - 1) + row;
    if (im.data.size() < need) {
      why = std::to_string(im.data.size()) + " bytes of data, " + std::to_string(im.width) + "x" +
            std::to_string(im.height) + " " + e.name + " with step " + std::to_string(im.step) + " needs " +
            std::to_string(need);
      return GreyStatus::kBad;
    }
    const cv::Mat view(static_cast<int>(im.height), static_cast<int>(im.width), e.type,
                       const_cast<std::uint8_t*>(im.data.data()), im.step);
    if (e.code < 0) {
      out = view.clone();
    } else {
      cv::cvtColor(view, out, e.code);
    }
    return GreyStatus::kOk;
  }
  why = "image encoding '" + im.encoding + "' is not read (netpen reads " + grey_encodings() + ")";
  return GreyStatus::kUnsupportedEncoding;
}

vision::CameraModel camera_from_info(const BagCameraInfo& info) {
  vision::CameraIntrinsics in;
  in.width_px = static_cast<int>(info.width);
  in.height_px = static_cast<int>(info.height);
  in.fx = info.k[0], in.fy = info.k[4], in.cx = info.k[2], in.cy = info.k[5];
  const std::string& dm = info.distortion_model;
  const bool all_zero = std::all_of(info.d.begin(), info.d.end(), [](double d) { return d == 0.0; });
  if (dm.empty() || dm == "none" || (all_zero && dm != "equidistant")) {
    in.model = vision::DistortionModel::kNone;
  } else if (dm == "plumb_bob" || dm == "rational_polynomial") {
    in.model = vision::DistortionModel::kPlumbBob;
    in.distortion = info.d;
  } else if (dm == "equidistant") {
    in.model = vision::DistortionModel::kEquidistant;
    in.distortion = info.d;
  } else {
    throw std::invalid_argument("distortion model '" + dm +
                                "' is not one netpen reads (plumb_bob, rational_polynomial, equidistant, none)");
  }
  return vision::CameraModel(in);  // throws std::invalid_argument for a bad size or focal length
}

}  // namespace netpen::bag
