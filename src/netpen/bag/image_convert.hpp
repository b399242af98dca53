#pragma once
// Bag (or DDS) camera messages as what the vision front end takes: an image (sensor_msgs/Image or
// CompressedImage, bag::BagImage) as 8-bit grey, and a sensor_msgs/CameraInfo (bag::BagCameraInfo)
// as a vision::CameraModel. `netpen detect BAG`, `netpen replay --bag` and `netpen ros2-localize`
// read images through these, so they accept the same encodings:
//   raw: mono8, 8UC1 (as is); bgr8, rgb8, bgra8, rgba8 (OpenCV's cvtColor to grey);
//   compressed: whatever cv::imdecode reads (JPEG, PNG, ...), decoded as grey.
// Anything else (16UC1, bayer_*, yuv422, ...) is GreyStatus::kUnsupportedEncoding; an image whose
// bytes do not match its size and step, or that does not decode, is kBad. Never throws for bad input.
#include <string>

#include <opencv2/core.hpp>

#include "netpen/bag/typed_decode.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::bag {

enum class GreyStatus { kOk, kUnsupportedEncoding, kBad };

// The encodings read, for messages: "mono8, 8UC1, bgr8, rgb8, bgra8, rgba8, and CompressedImage".
const char* grey_encodings();

// `out` = the image as CV_8UC1 (its own pixels); on anything but kOk `out` is empty and `why` says why.
GreyStatus to_grey(const BagImage& image, cv::Mat& out, std::string& why);

// The calibration of a CameraInfo: K's fx, fy, cx, cy, the size, and D as plumb_bob /
// rational_polynomial (netpen's plumb-bob model reads up to 8 coefficients), equidistant, or none
// (empty model, "none", or all-zero D). R and P are not used (netpen undistorts itself). The camera
// is unmounted (X_GC = identity); onboard::replace_camera mounts it. Throws std::invalid_argument
// naming what is wrong (an unknown distortion model, a zero size, a non-finite or non-positive focal length).
vision::CameraModel camera_from_info(const BagCameraInfo& info);

}  // namespace netpen::bag
