#pragma once
// A DDS domain participant (RAII over Cyclone DDS's C API), and the ROS 2 QoS profiles netpen uses.
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include <dds/dds.h>

namespace netpen::dds {

// A Cyclone DDS call that failed: what was asked and Cyclone's return code text.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws DdsError("WHAT: <cyclone's text>") when `rc` < 0; returns rc otherwise.
dds_return_t check(dds_return_t rc, const std::string& what);

// The QoS of one topic, as rmw sets it from a ROS 2 profile (the history depth is KEEP_LAST).
struct TopicQos {
  bool reliable = true;
  bool transient_local = false;
  std::int32_t depth = 10;
};
// ROS 2's default profile (rmw_qos_profile_default): reliable, volatile, keep last 10.
inline TopicQos ros_default_qos() { return {}; }
// What tf2_ros's static broadcaster uses on /tf_static: reliable, transient local, keep last 1
// (a late subscriber still gets the last sample).
inline TopicQos ros_latched_qos() { return {true, true, 1}; }

struct ParticipantOptions {
  std::uint32_t domain_id = 0;  // ROS_DOMAIN_ID: 0..232 (the RTPS port formula's limit for ROS 2)
  // Cyclone DDS configuration: XML text or a comma-separated list of file:// URIs, as CYCLONEDDS_URI
  // takes. Empty: Cyclone's own lookup (the CYCLONEDDS_URI environment variable, else its defaults,
  // which announce the participant by multicast on every interface).
  std::string config;
};

class Participant {
 public:
  // Throws std::invalid_argument for a domain id over 232, DdsError when Cyclone refuses (a bad
  // configuration is reported by Cyclone on stderr and here as "cannot create domain").
  // The first Participant of a domain id in a process configures the domain and deletes it when it is
  // destroyed (with every other participant on it); later ones join it and ignore their `config`.
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const { return participant_; }
  std::uint32_t domain_id() const { return domain_id_; }

 private:
  dds_entity_t domain_ = 0;  // 0 when this participant joined a domain another one created
  dds_entity_t participant_ = 0;
  std::uint32_t domain_id_ = 0;
};

// The configuration a `--ros2` command uses (docs/dds.md): `file` (--dds-config) when given; else none
// (Cyclone reads CYCLONEDDS_URI) when `env_uri` (that variable) is set and not empty; else netpen's
// loopback-only `loopback_file`. A file is returned as a file:// URI of its absolute path; throws
// std::invalid_argument when it does not exist.
std::string choose_config(const std::string& file, const char* env_uri, const std::string& loopback_file);

// The ROS domain id: `option` (--ros-domain-id) when given, else the ROS_DOMAIN_ID value `env` when set
// and not empty, else 0. Throws std::invalid_argument for a value that is not an integer 0..232.
std::uint32_t choose_domain_id(const std::optional<long long>& option, const char* env);

// A dds_qos_t for `q` (reliable with 100 ms max blocking, durability, KEEP_LAST depth). Owned by the
// caller (dds_delete_qos).
dds_qos_t* make_qos(const TopicQos& q);

}  // namespace netpen::dds
