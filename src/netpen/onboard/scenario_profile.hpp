#pragma once
// The onboard profile a scenario file names (its `onboard:` key), with the scenario's `mission:`
// section, when it has one, replacing the profile's. Reads nothing else of the scenario: not the
// world, so a replay or a vehicle runtime can take a scenario's onboard side without the simulator.
#include <filesystem>

#include "netpen/onboard/profile.hpp"

namespace netpen::onboard {

// Throws io::ConfigError "file:line: key: what is wrong".
OnboardProfile load_scenario_profile(const std::filesystem::path& scenario_path);

}  // namespace netpen::onboard
