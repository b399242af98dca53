#pragma once
// `--ros2` and its options (docs/dds.md), for the commands that publish over DDS.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <optional>
#include <string>

#include "netpen/dds/participant.hpp"
#include "netpen/rosbridge/dds_sink.hpp"

namespace netpen::app {

struct Ros2Cli {
  bool enabled = false;
  std::optional<long long> domain_id;
  std::string config_file;
  rosbridge::Ros2Options options;
};

// `paced`: the command runs a simulation whose pace can be set (--ros2-pace).
inline void add_ros2_options(CLI::App* sub, Ros2Cli& o, bool paced = true) {
  sub->add_flag("--ros2", o.enabled,
                "publish ROS 2 topics over DDS while running (Cyclone DDS, rmw_cyclonedds conventions; docs/dds.md). "
                "Without CYCLONEDDS_URI or --dds-config, DDS stays on loopback (config/dds/cyclonedds-loopback.xml)");
  sub->add_option("--ros-domain-id", o.domain_id, "ROS domain id 0..232 (default: $ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232));
  sub->add_option("--dds-config", o.config_file, "Cyclone DDS XML configuration for --ros2 (overrides CYCLONEDDS_URI)")
      ->check(CLI::ExistingFile);
  sub->add_option("--ros2-image-hz", o.options.topics.image_hz, "camera images per simulated second on DDS; 0 = none")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  if (!paced) return;
  sub->add_option("--ros2-pace", o.options.pace, "simulated seconds per wall second while publishing; 0 = as fast as possible")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

// The options with the domain id and configuration resolved (dds::choose_domain_id, choose_config).
inline rosbridge::Ros2Options resolve_ros2(const Ros2Cli& o) {
  rosbridge::Ros2Options r = o.options;
  r.enabled = o.enabled;
  if (!o.enabled) return r;
  r.participant.domain_id = dds::choose_domain_id(o.domain_id, std::getenv("ROS_DOMAIN_ID"));
  r.participant.config = dds::choose_config(o.config_file, std::getenv("CYCLONEDDS_URI"),
                                            std::string(NETPEN_CONFIG_DIR) + "/dds/cyclonedds-loopback.xml");
  return r;
}

}  // namespace netpen::app
