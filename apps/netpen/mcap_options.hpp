#pragma once
// The run.mcap options `netpen run`, `survey` and `replay` share (rosbridge/run_log.hpp).
#include <CLI/CLI.hpp>

#include "netpen/rosbridge/run_log.hpp"

namespace netpen::app {

inline void add_mcap_options(CLI::App* sub, rosbridge::McapLogOptions& o) {
  sub->add_flag("--no-mcap", [&o](std::int64_t) { o.enabled = false; },
                "do not write OUT/run.mcap (the ROS 2 MCAP log Foxglove opens; docs/mcap.md)");
  sub->add_option("--mcap-image-hz", o.image_hz, "camera images in run.mcap per second of simulated time; 0 = none")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--mcap-diagnostics-hz", o.diagnostics_hz, "/diagnostics rate in run.mcap; 0 = none")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option_function<std::string>(
         "--mcap-compression", [&o](const std::string& c) { o.compression = mcap::parse_compression(c); },
         "run.mcap's chunk compression: zstd (default), lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  sub->add_option("--mcap-zstd-level", o.zstd_level, "zstd level of run.mcap's chunks, 1..19; 0 = uncompressed")
      ->check(CLI::Range(0, 19))
      ->capture_default_str();
}

}  // namespace netpen::app
