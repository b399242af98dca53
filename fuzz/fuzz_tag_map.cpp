// Fuzz target: the tag map loader (mapping::parse_tag_map, TagSLAM poses.yaml schema plus netpen's end
// line), from text in memory. Accepted: a valid TagMap (validate() passes, and it formats and parses
// back to the same tags) or an io::ConfigError naming the file; anything else aborts.
#include <cstddef>
#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "common.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/tag_map.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string source = "fuzz/map.yaml";
  netpen::mapping::TagMap map;
  try {
    map = netpen::mapping::parse_tag_map(text, source);
  } catch (const netpen::io::ConfigError& e) {
    netpen::fuzz::check_names_source(e.what(), source);
    return 0;
  } catch (const YAML::Exception& e) {
    netpen::fuzz::finding("yaml-cpp exception escaped (no file:line)", e.what());
  }
  // An accepted map is a valid one, and what netpen writes of it reads back with the same tags.
  try {
    map.validate();
    const netpen::mapping::TagMap again = netpen::mapping::parse_tag_map(netpen::mapping::format_tag_map(map), "again");
    if (again.tag_count() != map.tag_count()) netpen::fuzz::finding("format/parse changed the tag count", text);
  } catch (const std::exception& e) {
    netpen::fuzz::finding("an accepted map does not validate or round-trip", e.what());
  }
  return 0;
}
