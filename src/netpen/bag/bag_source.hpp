#pragma once
// BagSource: one interface over the recorded-data formats netpen reads as input, a ROS 1 bag (format
// 2.0, Ros1BagReader) and a ROS 2 MCAP bag (rosbag2's `mcap` storage, mcap::McapReader). It lists the
// topics and hands out the messages of chosen topics in log-time order as {topic, type, log_time_ns,
// bytes}; typed_decode.hpp turns them into netpen's own types.
//
// open_bag() picks the format by the file's first bytes, not its name. Reading is lenient: damage is
// reported in problems() ("FILE: offset N: what is wrong") and what can be read is read; only a file
// that is neither format, or is unreadable from its first record, throws BagError.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/bag/ros1_bag_reader.hpp"
#include "netpen/core/time.hpp"

namespace netpen::bag {

// How a topic's messages are serialized.
enum class Encoding {
  kRos1,   // ROS 1 serialization (a ROS 1 bag)
  kCdr,    // ROS 2 CDR with a ros2msg schema (an MCAP bag)
  kOther,  // anything else (an MCAP channel in another encoding): listed, never decoded
};

struct TopicInfo {
  std::string topic;
  std::string type;      // as the bag names it: "sensor_msgs/Image" (ROS 1), "sensor_msgs/msg/Image" (ROS 2)
  Encoding encoding = Encoding::kOther;
  std::string encoding_name;  // "ros1"; or the MCAP message encoding / schema encoding, "cdr / ros2msg"
  std::string md5sum;         // ROS 1 only
  std::uint64_t count = 0;
  Time first_ns = 0, last_ns = 0;  // log times of the first and last message; 0 with none
};

struct BagMessage {
  const TopicInfo* topic = nullptr;
  Time log_time_ns = 0;
  std::span<const std::uint8_t> bytes;  // valid during the visit only
};

class BagSource {
 public:
  using Visitor = std::function<void(const BagMessage&)>;
  virtual ~BagSource() = default;

  virtual const std::string& path() const = 0;
  virtual std::string format() const = 0;  // "ROS 1 bag 2.0 (indexed)", "MCAP, profile ros2", ...
  // One line per compression in use, e.g. "lz4: 3 chunks, 1.2 MB -> 4.0 MB".
  virtual std::vector<std::string> compression() const = 0;
  // Every topic, sorted by name.
  virtual const std::vector<TopicInfo>& topics() const = 0;
  // Every message of `topics` (names; each must be in the bag, else BagError listing what the bag holds),
  // in log-time order (ties in file order).
  virtual void read(const std::vector<std::string>& topics, const Visitor& visit) = 0;
  // Problems found so far, each "FILE: offset N: what is wrong".
  virtual std::vector<std::string> problems() const = 0;

  // The named topic; BagError "FILE: topic T is not in the bag; it holds: ..." if absent.
  const TopicInfo& topic(const std::string& name) const;
};

// Throws BagError (not a bag, unreadable) or mcap::McapError (an MCAP file unreadable from its header).
std::unique_ptr<BagSource> open_bag(const std::filesystem::path& path);
// A ROS 1 bag held in memory, `name` standing for its path in messages (fuzz_ros1_bag). Throws BagError.
std::unique_ptr<BagSource> ros1_bag_from_bytes(std::vector<std::uint8_t> bytes, std::string name,
                                               const Ros1ReadOptions& options = {});

}  // namespace netpen::bag
