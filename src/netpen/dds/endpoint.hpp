#pragma once
// Writers and readers of raw CDR on one topic (RawWriter, RawReader), and the typed Publisher<T> and
// Subscriber<T> over any ros2msg type. Names follow rmw_cyclonedds (names.hpp): the ROS topic
// "/tf" is "rt/tf", the type tf2_msgs/msg/TFMessage is "tf2_msgs::msg::dds_::TFMessage_".
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "netpen/dds/participant.hpp"
#include "netpen/ros2msg/cdr.hpp"

struct ddsi_sertype;

namespace netpen::dds {

class RawWriter {
 public:
  // ros_topic "/a/b", ros_type "pkg/msg/Type". Throws std::invalid_argument (bad name) or DdsError.
  RawWriter(Participant& participant, std::string_view ros_topic, std::string_view ros_type, const TopicQos& qos);
  ~RawWriter();
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;

  // Sends `cdr` (encapsulation header included) as one sample. Throws DdsError when Cyclone refuses
  // (a reliable writer whose history is full for longer than 100 ms reports a timeout).
  void write(std::span<const std::uint8_t> cdr);
  // Waits until every sample written so far is acknowledged by the reliable subscribers matched now, or
  // `timeout` passes; true if they all were.
  bool wait_for_acks(std::chrono::milliseconds timeout);
  // Matched subscriptions now.
  int matched() const;
  // Waits (polling every 10 ms) until at least `n` subscriptions are matched or `timeout` passes.
  bool wait_for_matched(int n, std::chrono::milliseconds timeout) const;
  const std::string& topic() const { return topic_; }

 private:
  dds_entity_t topic_entity_ = 0, writer_ = 0;
  const ddsi_sertype* type_ = nullptr;
  std::string topic_;
};

// What a reader has taken: samples with data, the ones its decoder rejected and the last reason.
struct ReaderStats {
  long long received = 0;  // samples with data taken
  long long malformed = 0;  // of those, the ones that did not decode
  std::string last_error;   // "CDR byte N: what", of the last malformed one
};

class RawReader {
 public:
  RawReader(Participant& participant, std::string_view ros_topic, std::string_view ros_type, const TopicQos& qos);
  ~RawReader();
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;

  // Takes up to `max` samples, calling fn(bytes) for each that carries data (the bytes are valid only
  // during the call). Returns how many fn saw.
  std::size_t take(std::size_t max, const std::function<void(std::span<const std::uint8_t>)>& fn);
  // Waits until data is available or `timeout` passes; true if data is available.
  bool wait(std::chrono::milliseconds timeout);
  int matched() const;
  bool wait_for_matched(int n, std::chrono::milliseconds timeout) const;
  const std::string& topic() const { return topic_; }

 private:
  dds_entity_t topic_entity_ = 0, reader_ = 0, condition_ = 0, waitset_ = 0;
  std::string topic_;
};

// Publishes messages of one ros2msg type, encoded by ros2msg::encode into a reused buffer.
template <class T>
class Publisher {
 public:
  Publisher(Participant& participant, std::string_view ros_topic, const TopicQos& qos = ros_default_qos())
      : writer_(participant, ros_topic, T::kTypeName, qos) {}
  void publish(const T& msg) {
    ros2msg::encode(msg, buf_);
    writer_.write(buf_);
  }
  RawWriter& raw() { return writer_; }

 private:
  RawWriter writer_;
  std::vector<std::uint8_t> buf_;
};

// Subscribes to one ros2msg type. take() decodes every sample with ros2msg::decode; a sample that does
// not decode (a malformed or foreign payload) is counted in stats() and dropped, never delivered.
template <class T>
class Subscriber {
 public:
  Subscriber(Participant& participant, std::string_view ros_topic, const TopicQos& qos = ros_default_qos())
      : reader_(participant, ros_topic, T::kTypeName, qos) {}

  // Appends up to `max` decoded messages to `out`; returns how many were appended.
  std::size_t take(std::vector<T>& out, std::size_t max) {
    std::size_t good = 0;
    reader_.take(max, [&](std::span<const std::uint8_t> bytes) {
      ++stats_.received;
      T msg{};
      const ros2msg::CdrStatus st = ros2msg::decode(bytes, msg);
      if (!st) {
        ++stats_.malformed;
        stats_.last_error = st.message();
        return;
      }
      out.push_back(std::move(msg));
      ++good;
    });
    return good;
  }
  bool wait(std::chrono::milliseconds timeout) { return reader_.wait(timeout); }
  const ReaderStats& stats() const { return stats_; }
  RawReader& raw() { return reader_; }

 private:
  RawReader reader_;
  ReaderStats stats_;
};

}  // namespace netpen::dds
