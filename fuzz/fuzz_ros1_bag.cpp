// Fuzz target: the ROS 1 bag reader (bag::Ros1BagReader::from_bytes) and the typed decoders behind
// `netpen map --bag`, `replay --bag` and the TagSLAM reader. Accepted: a BagError naming the file, or a
// reader whose problems each name the file; every message of every connection is then visited in time
// order and handed to the decoder of its type, which must return true or false, never throw.
#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common.hpp"
#include "netpen/bag/ros1_bag_reader.hpp"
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
    Ros1BagReader r = Ros1BagReader::from_bytes(std::vector<std::uint8_t>(data, data + size), name, options);
    // The BagSource view of each connection, as bag_source.cpp builds it.
    std::vector<TopicInfo> topics;
    topics.reserve(r.connections().size());
    for (const auto& [id, c] : r.connections()) {
      TopicInfo t;
      t.topic = c.topic;
      t.type = c.type;
      t.encoding = Encoding::kRos1;
      t.encoding_name = "ros1";
      t.md5sum = c.md5sum;
      topics.push_back(t);
    }
    (void)r.connection_stats();
    std::int64_t last = INT64_MIN;
    std::size_t visited = 0;
    r.read_messages({}, [&](const Ros1Message& m) {
      ++visited;
      if (m.connection == nullptr) netpen::fuzz::finding("message without connection", "");
      if (m.time_ns < last) netpen::fuzz::finding("messages out of time order", "");
      last = m.time_ns;
      std::size_t k = 0;
      for (const auto& [id, c] : r.connections()) {
        if (&c == m.connection) break;
        ++k;
      }
      if (k == topics.size()) netpen::fuzz::finding("message of a connection the reader does not list", "");
      BagMessage bm;
      bm.topic = &topics[k];
      bm.log_time_ns = m.time_ns;
      bm.bytes = m.data;
      decode(bm);
    });
    if (visited > r.message_count()) netpen::fuzz::finding("more messages visited than indexed", "");
    for (const std::string& p : r.problems()) netpen::fuzz::check_names_source(p, name);
  } catch (const BagError& e) {
    netpen::fuzz::check_names_source(e.what(), name);
  }
  return 0;
}
