// Fuzz target: the YAML config loader (io::YamlNode) and a typed config parser on it, the EKF's
// (estimation::parse_ekf_params), from text in memory. Accepted: a parsed EkfParams or an
// io::ConfigError naming the file; anything else aborts.
#include <cstddef>
#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "common.hpp"
#include "netpen/estimation/ekf_params.hpp"
#include "netpen/io/yaml_node.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string source = "fuzz/ekf.yaml";
  try {
    const netpen::io::YamlNode root = netpen::io::YamlNode::parse_string(text, source);
    (void)netpen::estimation::parse_ekf_params(root);
  } catch (const netpen::io::ConfigError& e) {
    netpen::fuzz::check_names_source(e.what(), source);
  } catch (const YAML::Exception& e) {
    netpen::fuzz::finding("yaml-cpp exception escaped (no file:line)", e.what());
  }
  return 0;
}
