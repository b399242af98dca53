#pragma once
// DdsTopicSink: RosRunLog's messages published over DDS (dds/endpoint.hpp), one writer per topic made
// on first use with rmw's names and ROS 2's QoS: the default profile (reliable, volatile, keep last
// 10), or for a latched topic (/tf_static, /netpen/markers, /netpen/path) reliable, transient local,
// keep last 1, so a subscriber that starts late still gets it. A write Cyclone refuses (a reliable
// subscriber that does not keep up for 100 ms) is counted and the run goes on.
#include <map>
#include <memory>
#include <string>

#include "netpen/dds/endpoint.hpp"
#include "netpen/rosbridge/run_log.hpp"
#include "netpen/rosbridge/topic_sink.hpp"

namespace netpen::rosbridge {

// `--ros2` of `netpen run` (docs/dds.md).
struct Ros2Options {
  bool enabled = false;
  dds::ParticipantOptions participant;  // domain id and Cyclone configuration (dds::choose_config)
  RunTopicOptions topics{5.0, 1.0};      // images at 5 Hz, diagnostics at 1 Hz
  // Simulated seconds per wall-clock second while publishing: 1 = real time, as a ROS 2 system
  // expects of a sensor stream; 0 = as fast as the simulation runs.
  double pace = 1.0;
  // At the end, how long to wait for reliable subscribers to acknowledge what was sent.
  double linger_s = 1.0;
};
// Throws std::invalid_argument naming the bad option.
void validate(const Ros2Options& options);

class DdsTopicSink final : public TopicSink {
 public:
  explicit DdsTopicSink(dds::Participant& participant) : participant_(participant) {}
  void write(const Topic& topic, std::span<const std::uint8_t> cdr, Time t) override;

  struct Stats {
    long long written = 0;
    long long failed = 0;
    std::string last_error;
  };
  const Stats& stats() const { return stats_; }
  // The writer of a ROS topic, once something was written to it (nullptr before).
  dds::RawWriter* writer(std::string_view ros_topic);
  // Waits up to `timeout` in all for every writer's samples to be acknowledged; true if they were.
  bool wait_for_acks(std::chrono::milliseconds timeout);
  std::size_t topics() const { return writers_.size(); }

 private:
  dds::Participant& participant_;
  std::map<std::string, std::unique_ptr<dds::RawWriter>, std::less<>> writers_;
  Stats stats_;
};

// A RosRunLog that publishes over DDS: the participant, the sink and the log, made together from the
// options (`netpen run --ros2` through mission::DdsRunObserver, `netpen vehicle --ros2`).
class DdsRunLog {
 public:
  // Throws std::invalid_argument (options) or dds::DdsError (Cyclone refused the participant).
  DdsRunLog(const Ros2Options& options, McapScene scene);
  RosRunLog& log() { return *log_; }
  const DdsTopicSink& sink() const { return *sink_; }
  // Waits up to the options' linger_s for reliable subscribers to acknowledge what was sent.
  void finish();

 private:
  double linger_s_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<DdsTopicSink> sink_;
  std::unique_ptr<RosRunLog> log_;
};

}  // namespace netpen::rosbridge
