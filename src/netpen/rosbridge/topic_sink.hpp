#pragma once
// Where the ROS 2 messages of a run go: RosRunLog (run_log.hpp) encodes each message once, with
// ros2msg's CDR encoder, and hands the bytes to a TopicSink: McapTopicSink writes them to run.mcap,
// DdsTopicSink (dds_sink.hpp) publishes them over DDS. A sink sees each topic's description with
// every message; it registers the topic (an MCAP channel, a DDS writer) on first use.
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>

#include "netpen/core/time.hpp"
#include "netpen/mcap/writer.hpp"

namespace netpen::rosbridge {

struct Topic {
  std::string_view name;     // the ROS topic, "/tf"
  std::string_view type;     // the ROS type, "tf2_msgs/msg/TFMessage"
  std::string (*schema)();   // its ros2msg schema text (ros2msg::schema_text<Msg>)
  bool latched = false;      // static content (tf_static, markers, path): TRANSIENT_LOCAL on DDS
};

class TopicSink {
 public:
  virtual ~TopicSink() = default;
  // One message: `cdr` is the CDR encoding (encapsulation header included), `t` its stamp.
  virtual void write(const Topic& topic, std::span<const std::uint8_t> cdr, Time t) = 0;
};

// An MCAP file of ROS 2 messages (profile ros2: ros2msg schemas, cdr messages). The file is a hidden
// temporary until close() renames it into place (mcap/writer.hpp).
class McapTopicSink final : public TopicSink {
 public:
  McapTopicSink(const std::filesystem::path& path, const mcap::WriterOptions& options) : writer_(path, options) {}
  void write(const Topic& topic, std::span<const std::uint8_t> cdr, Time t) override;
  void close() { writer_.close(); }
  const mcap::McapWriter& writer() const { return writer_; }

 private:
  mcap::McapWriter writer_;
  std::map<std::string, std::uint16_t, std::less<>> schemas_, channels_;
};

}  // namespace netpen::rosbridge
