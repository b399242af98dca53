// Fuzz target: the ROS 1 bag reader behind BagSource (bag::ros1_bag_from_bytes, open_bag's ROS 1 path)
// and the typed decoders behind `netpen map --bag`, `replay --bag` and the TagSLAM reader. Accepted: a
// BagError naming the file, or a source whose problems each name the file; every message of every topic
// is then visited in time order and handed to the decoder of its type, which must return, never throw.
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "netpen/bag/bag_source.hpp"
#include "netpen/bag/typed_decode.hpp"

namespace {

using namespace netpen::bag;

void decode(const BagMessage& m) {
  std::string error;
  switch (kind_of(*m.topic)) {
    case MessageKind::kImage:
    case MessageKind::kCompressedImage: {
      BagImage out;
      (void)decode_image(m, out, error);
      break;
    }
    case MessageKind::kCameraInfo: {
      BagCameraInfo out;
      (void)decode_camera_info(m, out, error);
      break;
    }
    case MessageKind::kImu: {
      netpen::ImuSample out;
      (void)decode_imu(m, out, error);
      break;
    }
    case MessageKind::kFluidPressure: {
      netpen::DepthSample out;
      (void)decode_depth(m, PressureToDepth{}, out, error);
      break;
    }
    case MessageKind::kOdometry: {
      BagOdometry out;
      if (decode_odometry(m, out, error) && !(std::abs(out.q_frame_child.norm() - 1.0) < 1e-6)) {
        netpen::fuzz::finding("odometry accepted with a non-unit quaternion", "");
      }
      break;
    }
    case MessageKind::kTagDetections: {
      netpen::DetectionFrame out;
      (void)decode_detections(m, out, error);
      break;
    }
    case MessageKind::kUnknown:
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string name = "fuzz.bag";
  Ros1ReadOptions options;
  options.max_chunk_bytes = std::uint64_t{1} << 24;  // 16 MiB: a fuzz input may claim any size
  try {
    // The BagSource every reader of netpen's goes through (open_bag's ROS 1 path, from memory).
    const std::unique_ptr<BagSource> bag =
        ros1_bag_from_bytes(std::vector<std::uint8_t>(data, data + size), name, options);
    std::vector<std::string> names;
    std::uint64_t listed = 0;
    for (const TopicInfo& t : bag->topics()) {
      names.push_back(t.topic);
      listed += t.count;
    }
    (void)bag->format();
    (void)bag->compression();
    std::int64_t last = INT64_MIN;
    std::uint64_t visited = 0;
    bag->read(names, [&](const BagMessage& m) {
      ++visited;
      if (m.topic == nullptr) netpen::fuzz::finding("message without topic", "");
      if (m.log_time_ns < last) netpen::fuzz::finding("messages out of time order", "");
      last = m.log_time_ns;
      decode(m);
    });
    if (visited > listed) netpen::fuzz::finding("more messages visited than the topics list", "");
    for (const std::string& p : bag->problems()) netpen::fuzz::check_names_source(p, name);
  } catch (const BagError& e) {
    netpen::fuzz::check_names_source(e.what(), name);
  }
  return 0;
}
