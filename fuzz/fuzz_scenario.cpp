// Fuzz target: a whole scenario (mission::parse_scenario) from text in memory, as if it were
// config/scenarios/fuzz.yaml, so that its onboard:, world: and map: paths reach the real profiles,
// worlds and maps of config/. Accepted: a Scenario or an io::ConfigError; anything else aborts.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include "common.hpp"
#include "netpen/mission/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path path = std::filesystem::path(NETPEN_CONFIG_DIR) / "scenarios" / "fuzz.yaml";
  try {
    (void)netpen::mission::parse_scenario(text, path);
  } catch (const netpen::io::ConfigError& e) {
    // The message names the scenario, or a file it points at (a profile, a world, a map: an absolute
    // path, as every path of the scenario is resolved against its folder), then says what is wrong.
    const std::string_view m = e.what();
    netpen::fuzz::note_rejection(m);
    if (m.empty() || m.front() != '/' || m.find(": ") == std::string_view::npos) {
      netpen::fuzz::finding("message does not name a file", m);
    }
  } catch (const YAML::Exception& e) {
    netpen::fuzz::finding("yaml-cpp exception escaped (no file:line)", e.what());
  }
  return 0;
}
