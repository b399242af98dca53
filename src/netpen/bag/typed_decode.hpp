#pragma once
// Typed decoding of bag messages (BagMessage, from BagSource) into netpen's own types (core/msgs.hpp)
// and into plain image / calibration records, whichever format the bag is:
//
//   ROS 1 (md5sum checked)                  ROS 2 (cdr / ros2msg)                       -> netpen
//   sensor_msgs/Image, CompressedImage      sensor_msgs/msg/Image, CompressedImage      -> BagImage
//   sensor_msgs/CameraInfo                  sensor_msgs/msg/CameraInfo                  -> BagCameraInfo
//   sensor_msgs/Imu                         sensor_msgs/msg/Imu                         -> ImuSample
//   sensor_msgs/FluidPressure               sensor_msgs/msg/FluidPressure               -> DepthSample
//   apriltag_msgs/ApriltagArrayStamped      apriltag_msgs/msg/AprilTagDetectionArray    -> DetectionFrame
//   nav_msgs/Odometry                       nav_msgs/msg/Odometry                       -> BagOdometry
//
// Stamps: the message header's stamp (capture time), nanoseconds as recorded; DetectionFrame's
// delivery_stamp is the bag's log time. Vectors stay in the message's own frame (header.frame_id): no
// ROS (FLU) to netpen (FRD) rotation is applied here; that is the installation's IMU mount.
// Tag corners are put in netpen's order (core/tag_geometry.hpp): netpen corner k = message corner
// 3 - k (both apriltag_msgs packages keep libapriltag's order), pixel coordinates unchanged;
// corners_undistorted_px is a copy of corners_px until the caller, who has the camera model, undistorts.
//
// Each decode returns false with `error` saying what is wrong: a type it does not decode, an unknown
// ROS 1 md5sum (another definition under the same name), a non-ROS 2 MCAP encoding, malformed bytes.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netpen/bag/bag_source.hpp"
#include "netpen/core/msgs.hpp"

namespace netpen::bag {

enum class MessageKind { kImage, kCompressedImage, kCameraInfo, kImu, kFluidPressure, kTagDetections, kOdometry, kUnknown };

// What a topic's type decodes to; kUnknown for a type netpen does not read (or the wrong encoding).
MessageKind kind_of(const TopicInfo& topic);
const char* to_string(MessageKind kind);
// The type names netpen decodes, for messages ("sensor_msgs/Image or sensor_msgs/msg/Image, ...").
std::string decodable_types();

struct BagImage {
  Time stamp = 0;
  std::string frame_id;
  bool compressed = false;
  // Raw (sensor_msgs/Image): encoding ("mono8", "bgr8", ...), size and row step in bytes.
  std::string encoding;
  std::uint32_t width = 0, height = 0, step = 0;
  bool is_bigendian = false;
  // Compressed (sensor_msgs/CompressedImage): format ("jpeg", "png", "bgr8; jpeg compressed bgr8", ...).
  std::string format;
  std::vector<std::uint8_t> data;
};

struct BagCameraInfo {
  Time stamp = 0;
  std::string frame_id;
  std::uint32_t width = 0, height = 0;
  std::string distortion_model;  // "plumb_bob", "rational_polynomial", "equidistant", ...
  std::vector<double> d;
  std::array<double, 9> k{};   // row-major 3x3
  std::array<double, 9> r{};
  std::array<double, 12> p{};  // row-major 3x4
};

// nav_msgs/Odometry: the pose of child_frame_id in frame_id (X_frame_child: orientation as a unit
// quaternion, position m) with its covariance (row-major 6 x 6, [x y z rx ry rz], as the message).
struct BagOdometry {
  Time stamp = 0;
  std::string frame_id, child_frame_id;
  Eigen::Quaterniond q_frame_child = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_frame_child_m = Eigen::Vector3d::Zero();
  std::array<double, 36> pose_covariance{};
};

// Depth from absolute pressure: depth_m = (p - surface_pressure_pa) / (water_density * g).
struct PressureToDepth {
  double surface_pressure_pa = 101325.0;
  double water_density_kg_m3 = 1025.0;  // sea water; 997 for fresh water
  double gravity_m_s2 = 9.80665;
};

bool decode_image(const BagMessage& m, BagImage& out, std::string& error);
bool decode_camera_info(const BagMessage& m, BagCameraInfo& out, std::string& error);
bool decode_imu(const BagMessage& m, ImuSample& out, std::string& error);
bool decode_depth(const BagMessage& m, const PressureToDepth& conversion, DepthSample& out, std::string& error);
// Fails on a non-finite pose or an orientation whose norm is not within 1e-3 of 1 (normalised when it is).
bool decode_odometry(const BagMessage& m, BagOdometry& out, std::string& error);
// camera_index is left 0: the caller knows which camera a topic is.
bool decode_detections(const BagMessage& m, DetectionFrame& out, std::string& error);

}  // namespace netpen::bag

namespace netpen::bag {

// A detections source for the map builder: every message of `topics` (each apriltag_msgs detections)
// as DetectionFrames in log-time order, camera_index = the topic's position in `topics`. A message
// that does not decode is skipped and its error appended to `skipped` ("TOPIC @ LOG_TIME_NS: what").
// Throws BagError for a topic the bag does not hold or one that is not tag detections.
std::vector<DetectionFrame> read_detection_frames(BagSource& bag, const std::vector<std::string>& topics,
                                                  std::vector<std::string>& skipped);

}  // namespace netpen::bag
