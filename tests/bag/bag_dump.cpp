// bag_dump BAG TOPIC...: every message of the topics, decoded by netpen (bag::BagSource and
// typed_decode), one JSON object a line; then a line {"problems": [...]}. compare_rosbag.py compares it
// with what python3-rosbag reads. Doubles are printed shortest-round-trip (exact).
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/bag/typed_decode.hpp"
#include "netpen/bag/md5.hpp"

using nlohmann::json;
namespace bag = netpen::bag;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bag_dump BAG TOPIC...\n");
    return 2;
  }
  try {
    const auto b = bag::open_bag(argv[1]);
    const std::vector<std::string> topics(argv + 2, argv + argc);
    b->read(topics, [&](const bag::BagMessage& m) {
      json j{{"topic", m.topic->topic}, {"t_ns", m.log_time_ns}};
      std::string error;
      bool ok = false;
      switch (bag::kind_of(*m.topic)) {
        case bag::MessageKind::kTagDetections: {
          netpen::DetectionFrame f;
          if ((ok = bag::decode_detections(m, f, error))) {
            j["stamp_ns"] = f.capture_stamp;
            json tags = json::array();
            for (const auto& t : f.tags) {
              json c = json::array();
              for (const auto& p : t.corners_px) c.push_back({p.x(), p.y()});
              tags.push_back({{"id", t.id}, {"hamming", t.hamming}, {"corners", c}});
            }
            j["tags"] = tags;
          }
          break;
        }
        case bag::MessageKind::kImage:
        case bag::MessageKind::kCompressedImage: {
          bag::BagImage im;
          if ((ok = bag::decode_image(m, im, error))) {
            j["stamp_ns"] = im.stamp;
            j["frame_id"] = im.frame_id;
            j["width"] = im.width, j["height"] = im.height, j["step"] = im.step, j["encoding"] = im.encoding;
            j["format"] = im.format;
            j["data_md5"] = bag::md5_hex(std::string_view(reinterpret_cast<const char*>(im.data.data()), im.data.size()));
          }
          break;
        }
        case bag::MessageKind::kCameraInfo: {
          bag::BagCameraInfo c;
          if ((ok = bag::decode_camera_info(m, c, error))) {
            j["stamp_ns"] = c.stamp;
            j["width"] = c.width, j["height"] = c.height, j["distortion_model"] = c.distortion_model;
            j["D"] = c.d, j["K"] = c.k, j["R"] = c.r, j["P"] = c.p;
          }
          break;
        }
        case bag::MessageKind::kImu: {
          netpen::ImuSample s;
          if ((ok = bag::decode_imu(m, s, error))) {
            j["stamp_ns"] = s.stamp;
            j["gyro"] = {s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z()};
            j["accel"] = {s.accel_m_s2.x(), s.accel_m_s2.y(), s.accel_m_s2.z()};
          }
          break;
        }
        case bag::MessageKind::kFluidPressure: {
          netpen::DepthSample s;
          const bag::PressureToDepth conv;
          if ((ok = bag::decode_depth(m, conv, s, error))) {
            j["stamp_ns"] = s.stamp;
            j["depth_m"] = s.depth_m;
          }
          break;
        }
        case bag::MessageKind::kOdometry: {
          bag::BagOdometry o;
          if ((ok = bag::decode_odometry(m, o, error))) {
            j["stamp_ns"] = o.stamp;
            j["frame_id"] = o.frame_id;
            j["child_frame_id"] = o.child_frame_id;
            j["position"] = {o.p_frame_child_m.x(), o.p_frame_child_m.y(), o.p_frame_child_m.z()};
            j["orientation"] = {o.q_frame_child.x(), o.q_frame_child.y(), o.q_frame_child.z(), o.q_frame_child.w()};
            j["pose_covariance"] = o.pose_covariance;
          }
          break;
        }
        case bag::MessageKind::kUnknown:
          error = "not a type netpen decodes: " + m.topic->type;
          break;
      }
      if (!ok) j["error"] = error;
      std::printf("%s\n", j.dump().c_str());
    });
    std::printf("%s\n", json{{"problems", b->problems()}}.dump().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bag_dump: %s\n", e.what());
    return 1;
  }
  return 0;
}
