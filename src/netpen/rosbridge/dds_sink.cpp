#include "netpen/rosbridge/dds_sink.hpp"

#include <cmath>
#include <stdexcept>

namespace netpen::rosbridge {

void validate(const Ros2Options& o) {
  validate(o.topics);
  if (!std::isfinite(o.pace) || o.pace < 0) throw std::invalid_argument("ros2 pace must be >= 0 (0 = as fast as possible)");
  if (!std::isfinite(o.linger_s) || o.linger_s < 0) throw std::invalid_argument("ros2 linger_s must be >= 0");
}

void DdsTopicSink::write(const Topic& topic, std::span<const std::uint8_t> cdr, Time /*t: the stamp is in the header*/) {
  auto it = writers_.find(topic.name);
  if (it == writers_.end()) {
    const dds::TopicQos qos = topic.latched ? dds::ros_latched_qos() : dds::ros_default_qos();
    it = writers_.emplace(std::string(topic.name), std::make_unique<dds::RawWriter>(participant_, topic.name, topic.type, qos)).first;
  }
  try {
    it->second->write(cdr);
    ++stats_.written;
  } catch (const dds::DdsError& e) {
    ++stats_.failed;
    stats_.last_error = e.what();
  }
}

dds::RawWriter* DdsTopicSink::writer(std::string_view ros_topic) {
  const auto it = writers_.find(ros_topic);
  return it == writers_.end() ? nullptr : it->second.get();
}

}  // namespace netpen::rosbridge

namespace netpen::rosbridge {

bool DdsTopicSink::wait_for_acks(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  bool all = true;
  for (auto& [name, w] : writers_) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    all = w->wait_for_acks(std::max(left, std::chrono::milliseconds(0))) && all;
  }
  return all;
}

}  // namespace netpen::rosbridge

namespace netpen::rosbridge {

DdsRunLog::DdsRunLog(const Ros2Options& options, McapScene scene) : linger_s_(options.linger_s) {
  validate(options);
  participant_ = std::make_unique<dds::Participant>(options.participant);
  sink_ = std::make_unique<DdsTopicSink>(*participant_);
  log_ = std::make_unique<RosRunLog>(std::move(scene), options.topics, *sink_);
}

void DdsRunLog::finish() { sink_->wait_for_acks(std::chrono::milliseconds(static_cast<long long>(linger_s_ * 1000.0))); }

}  // namespace netpen::rosbridge
