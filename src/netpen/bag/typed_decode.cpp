#include "netpen/bag/typed_decode.hpp"

#include <cmath>
#include <map>

#include "netpen/bag/ros1_msgs.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace netpen::bag {

namespace {

namespace r1 = ros1;
namespace r2 = ros2msg;

Time stamp_of(const r1::std_msgs::Header& h) { return h.stamp.to_ns(); }
Time stamp_of(const r2::std_msgs::Header& h) { return std::int64_t{h.stamp.sec} * kNanosecondsPerSecond + h.stamp.nanosec; }

// Decodes m as the ROS 1 type R1 or the ROS 2 type R2, whichever the bag holds.
template <class R1, class R2, class F1, class F2>
bool decode_as(const BagMessage& m, std::string& error, F1&& from_ros1, F2&& from_ros2) {
  const TopicInfo& t = *m.topic;
  if (t.encoding == Encoding::kRos1) {
    if (t.type != R1::kTypeName) {
      error = "topic " + t.topic + " is " + t.type + ", not " + std::string(R1::kTypeName);
      return false;
    }
    static const std::string md5 = r1::md5sum<R1>();
    if (t.md5sum != md5) {
      error = "topic " + t.topic + ": " + t.type + " with md5sum " + t.md5sum + " is not the definition netpen decodes (md5sum " +
              md5 + ")";
      return false;
    }
    R1 msg;
    const r1::DecodeStatus st = r1::decode(m.bytes, msg);
    if (!st) {
      error = "topic " + t.topic + ": " + st.message();
      return false;
    }
    from_ros1(msg);
    return true;
  }
  if (t.encoding == Encoding::kCdr) {
    if (t.type != R2::kTypeName) {
      error = "topic " + t.topic + " is " + t.type + ", not " + std::string(R2::kTypeName);
      return false;
    }
    R2 msg;
    const r2::CdrStatus st = r2::decode(m.bytes, msg);
    if (!st) {
      error = "topic " + t.topic + ": " + st.message();
      return false;
    }
    from_ros2(msg);
    return true;
  }
  error = "topic " + t.topic + ": encoding " + t.encoding_name + " is not ROS 1 or ROS 2 (cdr / ros2msg); not decoded";
  return false;
}

template <class Array>
void fill_tags(std::vector<TagObservation>& tags, const Array& detections) {
  for (const auto& d : detections) {
    TagObservation o;
    o.id = d.id;
    o.hamming = d.hamming;
    if constexpr (requires(const typename Array::value_type& x) { x.decision_margin; }) o.decision_margin = d.decision_margin;
    for (int k = 0; k < 4; ++k) o.corners_px[static_cast<std::size_t>(k)] = {d.corners[static_cast<std::size_t>(3 - k)].x, d.corners[static_cast<std::size_t>(3 - k)].y};
    o.corners_undistorted_px = o.corners_px;
    tags.push_back(o);
  }
}

struct KindName {
  MessageKind kind;
  std::string_view ros1, ros2;
};
constexpr KindName kKinds[] = {
    {MessageKind::kImage, r1::sensor_msgs::Image::kTypeName, r2::sensor_msgs::Image::kTypeName},
    {MessageKind::kCompressedImage, r1::sensor_msgs::CompressedImage::kTypeName, r2::sensor_msgs::CompressedImage::kTypeName},
    {MessageKind::kCameraInfo, r1::sensor_msgs::CameraInfo::kTypeName, r2::sensor_msgs::CameraInfo::kTypeName},
    {MessageKind::kImu, r1::sensor_msgs::Imu::kTypeName, r2::sensor_msgs::Imu::kTypeName},
    {MessageKind::kFluidPressure, r1::sensor_msgs::FluidPressure::kTypeName, r2::sensor_msgs::FluidPressure::kTypeName},
    {MessageKind::kTagDetections, r1::apriltag_msgs::ApriltagArrayStamped::kTypeName,
     r2::apriltag_msgs::AprilTagDetectionArray::kTypeName},
    {MessageKind::kOdometry, r1::nav_msgs::Odometry::kTypeName, r2::nav_msgs::Odometry::kTypeName},
};

}  // namespace

MessageKind kind_of(const TopicInfo& t) {
  for (const KindName& k : kKinds) {
    if ((t.encoding == Encoding::kRos1 && t.type == k.ros1) || (t.encoding == Encoding::kCdr && t.type == k.ros2)) return k.kind;
  }
  return MessageKind::kUnknown;
}

const char* to_string(MessageKind kind) {
  switch (kind) {
    case MessageKind::kImage: return "image";
    case MessageKind::kCompressedImage: return "compressed image";
    case MessageKind::kCameraInfo: return "camera info";
    case MessageKind::kImu: return "IMU";
    case MessageKind::kFluidPressure: return "pressure";
    case MessageKind::kTagDetections: return "tag detections";
    case MessageKind::kOdometry: return "odometry";
    case MessageKind::kUnknown: break;
  }
  return "not decoded";
}

std::string decodable_types() {
  std::string s;
  for (const KindName& k : kKinds) s += (s.empty() ? "" : ", ") + std::string(k.ros1) + " / " + std::string(k.ros2);
  return s;
}

bool decode_image(const BagMessage& m, BagImage& out, std::string& error) {
  out = {};
  const MessageKind kind = kind_of(*m.topic);
  if (kind == MessageKind::kCompressedImage) {
    out.compressed = true;
    return decode_as<r1::sensor_msgs::CompressedImage, r2::sensor_msgs::CompressedImage>(
        m, error,
        [&](r1::sensor_msgs::CompressedImage& c) {
          out.stamp = stamp_of(c.header), out.frame_id = c.header.frame_id, out.format = c.format, out.data = std::move(c.data);
        },
        [&](r2::sensor_msgs::CompressedImage& c) {
          out.stamp = stamp_of(c.header), out.frame_id = c.header.frame_id, out.format = c.format, out.data = std::move(c.data);
        });
  }
  auto raw = [&out](auto& i) {
    out.stamp = stamp_of(i.header);
    out.frame_id = i.header.frame_id;
    out.encoding = i.encoding;
    out.width = i.width, out.height = i.height, out.step = i.step;
    out.is_bigendian = i.is_bigendian != 0;
    out.data = std::move(i.data);
  };
  if (!decode_as<r1::sensor_msgs::Image, r2::sensor_msgs::Image>(m, error, raw, raw)) return false;
  if (std::uint64_t{out.step} * out.height > out.data.size()) {
    error = "topic " + m.topic->topic + ": image of " + std::to_string(out.height) + " rows of " + std::to_string(out.step) +
            " bytes holds only " + std::to_string(out.data.size()) + " bytes";
    return false;
  }
  return true;
}

bool decode_camera_info(const BagMessage& m, BagCameraInfo& out, std::string& error) {
  out = {};
  return decode_as<r1::sensor_msgs::CameraInfo, r2::sensor_msgs::CameraInfo>(
      m, error,
      [&](const r1::sensor_msgs::CameraInfo& c) {
        out = {stamp_of(c.header), c.header.frame_id, c.width, c.height, c.distortion_model, c.D, c.K, c.R, c.P};
      },
      [&](const r2::sensor_msgs::CameraInfo& c) {
        out = {stamp_of(c.header), c.header.frame_id, c.width, c.height, c.distortion_model, c.d, c.k, c.r, c.p};
      });
}

bool decode_imu(const BagMessage& m, ImuSample& out, std::string& error) {
  auto take = [&out](const auto& i) {
    out.stamp = stamp_of(i.header);
    out.gyro_rad_s = {i.angular_velocity.x, i.angular_velocity.y, i.angular_velocity.z};
    out.accel_m_s2 = {i.linear_acceleration.x, i.linear_acceleration.y, i.linear_acceleration.z};
  };
  if (!decode_as<r1::sensor_msgs::Imu, r2::sensor_msgs::Imu>(m, error, take, take)) return false;
  if (!out.gyro_rad_s.allFinite() || !out.accel_m_s2.allFinite()) {
    error = "topic " + m.topic->topic + ": IMU sample with a non-finite rate or acceleration";
    return false;
  }
  return true;
}

bool decode_depth(const BagMessage& m, const PressureToDepth& c, DepthSample& out, std::string& error) {
  double pa = 0;
  auto take = [&](const auto& p) {
    out.stamp = stamp_of(p.header);
    pa = p.fluid_pressure;
  };
  if (!decode_as<r1::sensor_msgs::FluidPressure, r2::sensor_msgs::FluidPressure>(m, error, take, take)) return false;
  if (!std::isfinite(pa) || pa < 0) {
    error = "topic " + m.topic->topic + ": fluid_pressure " + std::to_string(pa) + " Pa is not a pressure";
    return false;
  }
  out.depth_m = (pa - c.surface_pressure_pa) / (c.water_density_kg_m3 * c.gravity_m_s2);
  return true;
}

bool decode_odometry(const BagMessage& m, BagOdometry& out, std::string& error) {
  out = {};
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  auto take = [&](const auto& o) {
    out.stamp = stamp_of(o.header);
    out.frame_id = o.header.frame_id;
    out.child_frame_id = o.child_frame_id;
    const auto& P = o.pose.pose;
    q = Eigen::Quaterniond(P.orientation.w, P.orientation.x, P.orientation.y, P.orientation.z);
    out.p_frame_child_m = {P.position.x, P.position.y, P.position.z};
    out.pose_covariance = o.pose.covariance;
  };
  if (!decode_as<r1::nav_msgs::Odometry, r2::nav_msgs::Odometry>(m, error, take, take)) return false;
  if (!q.coeffs().allFinite() || !out.p_frame_child_m.allFinite()) {
    error = "topic " + m.topic->topic + ": odometry with a non-finite pose";
    return false;
  }
  if (!(std::abs(q.norm() - 1.0) <= 1e-3)) {
    error = "topic " + m.topic->topic + ": odometry orientation of norm " + std::to_string(q.norm()) +
            " is not a unit quaternion";
    return false;
  }
  out.q_frame_child = q.normalized();
  return true;
}

bool decode_detections(const BagMessage& m, DetectionFrame& out, std::string& error) {
  out = {};
  out.delivery_stamp = m.log_time_ns;
  if (!decode_as<r1::apriltag_msgs::ApriltagArrayStamped, r2::apriltag_msgs::AprilTagDetectionArray>(
          m, error,
          [&](const r1::apriltag_msgs::ApriltagArrayStamped& a) {
            out.capture_stamp = stamp_of(a.header);
            fill_tags(out.tags, a.apriltags);
          },
          [&](const r2::apriltag_msgs::AprilTagDetectionArray& a) {
            out.capture_stamp = stamp_of(a.header);
            fill_tags(out.tags, a.detections);
          }))
    return false;
  for (const TagObservation& t : out.tags) {
    for (const auto& c : t.corners_px) {
      if (!c.allFinite()) {
        error = "topic " + m.topic->topic + ": tag " + std::to_string(t.id) + " has a non-finite corner";
        return false;
      }
    }
  }
  return true;
}

}  // namespace netpen::bag

namespace netpen::bag {

std::vector<DetectionFrame> read_detection_frames(BagSource& bag, const std::vector<std::string>& topics,
                                                  std::vector<std::string>& skipped) {
  std::map<std::string, int> camera;
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const TopicInfo& t = bag.topic(topics[i]);
    if (kind_of(t) != MessageKind::kTagDetections)
      throw BagError(bag.path() + ": topic " + t.topic + " is " + t.type + " (" + t.encoding_name +
                     "), not apriltag_msgs/ApriltagArrayStamped or apriltag_msgs/msg/AprilTagDetectionArray");
    camera[topics[i]] = static_cast<int>(i);
  }
  std::vector<DetectionFrame> frames;
  bag.read(topics, [&](const BagMessage& m) {
    DetectionFrame f;
    std::string error;
    if (!decode_detections(m, f, error)) {
      skipped.push_back(m.topic->topic + " @ " + std::to_string(m.log_time_ns) + ": " + error);
      return;
    }
    f.camera_index = camera.at(m.topic->topic);
    frames.push_back(std::move(f));
  });
  return frames;
}

}  // namespace netpen::bag
