#include "netpen/dds/participant.hpp"

#include <charconv>
#include <filesystem>

namespace netpen::dds {

dds_return_t check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw DdsError(what + ": " + dds_strretcode(rc));
  return rc;
}

Participant::Participant(const ParticipantOptions& o) : domain_id_(o.domain_id) {
  if (o.domain_id > 232) throw std::invalid_argument("DDS domain id " + std::to_string(o.domain_id) + " is over 232");
  // dds_create_domain with an empty configuration would mean Cyclone's defaults, not CYCLONEDDS_URI;
  // without a configuration, dds_create_participant creates the domain from the environment.
  const dds_entity_t domain = o.config.empty() ? DDS_RETCODE_PRECONDITION_NOT_MET : dds_create_domain(o.domain_id, o.config.c_str());
  if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) {  // NOT_MET: the domain exists in this process
    check(domain, "cannot create DDS domain " + std::to_string(o.domain_id) + " (see Cyclone's message above)");
  }
  domain_ = domain > 0 ? domain : 0;
  participant_ = dds_create_participant(o.domain_id, nullptr, nullptr);
  if (participant_ < 0) {
    const dds_return_t rc = participant_;
    if (domain_ > 0) dds_delete(domain_);
    check(rc, "cannot create a DDS participant on domain " + std::to_string(o.domain_id));
  }
}

Participant::~Participant() {
  if (domain_ > 0) {
    dds_delete(domain_);  // its participants (this one included) and their readers and writers
  } else if (participant_ > 0) {
    dds_delete(participant_);
  }
}

std::string choose_config(const std::string& file, const char* env_uri, const std::string& loopback_file) {
  const auto uri = [](const std::string& f, const char* what) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(f, ec)) throw std::invalid_argument(f + ": " + what + ": no such file");
    return "file://" + std::filesystem::absolute(f).lexically_normal().string();
  };
  if (!file.empty()) return uri(file, "DDS configuration (--dds-config)");
  if (env_uri != nullptr && *env_uri != '\0') return "";
  return uri(loopback_file, "netpen's loopback DDS configuration");
}

std::uint32_t choose_domain_id(const std::optional<long long>& option, const char* env) {
  long long id = 0;
  std::string from = "--ros-domain-id";
  if (option) {
    id = *option;
  } else if (env != nullptr && *env != '\0') {
    from = "ROS_DOMAIN_ID";
    const std::string_view s(env);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), id);
    if (ec != std::errc() || end != s.data() + s.size()) {
      throw std::invalid_argument("ROS_DOMAIN_ID=\"" + std::string(s) + "\" is not an integer 0..232");
    }
  }
  if (id < 0 || id > 232) throw std::invalid_argument(from + " " + std::to_string(id) + " is not in 0..232");
  return static_cast<std::uint32_t>(id);
}

dds_qos_t* make_qos(const TopicQos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_durability(qos, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.depth);
  return qos;
}

}  // namespace netpen::dds
