#pragma once
// Scenario loading. A scenario (config/scenarios/NAME.yaml) names one onboard profile (what the
// vehicle believes: onboard::OnboardProfile, config/onboard/) and one simulated world (what is true:
// sim::SimWorld, config/worlds/), and adds what only a simulated run has:
//   name, description, seed, duration_s
//   onboard: path          onboard::load_onboard_profile
//   world: path            sim::load_sim_world
//   mission: map           optional: replaces the profile's mission section (the task flown)
//   map: path              optional default tag map (else the profile's)
//   initial_state:         the TRUE start pose (this module)
//   evaluation:            detection dropouts, metric options (this module)
//   survey:                the scripted mapping pass (this module)
//   faults:                optional list of injected faults (sim::parse_fault_list, docs/faults.md)
// The two halves are loaded from different files and never share an object: the simulator builds
// its plant, sensors and renderer from `sim`, the onboard stack only from `onboard`.
//
// Subcommands that need only a few sections use open_scenario() and parse what they need;
// `netpen run` uses the full loader, which also rejects unknown top-level keys.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "netpen/io/config_paths.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/onboard/profile.hpp"
#include "netpen/sim/faults.hpp"
#include "netpen/sim/sim_world.hpp"

namespace netpen::mission {

struct ScenarioDocument {
  std::filesystem::path path;
  io::YamlNode root;
  std::string name;
};

// Resolves NAME to config/scenarios/NAME.yaml (or takes a path) and parses the YAML.
inline ScenarioDocument open_scenario(const std::string& name_or_path) {
  const std::filesystem::path path = io::resolve_config(name_or_path, "scenarios");
  io::YamlNode root = io::YamlNode::load_file(path);
  const std::string name = root.get_string("name", path.stem().string());
  return {path, root, name};
}

// `initial_state:` the true pose the vehicle starts from (at the surface, usually).
struct InitialState {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

// `evaluation:` options that shape a run without touching the onboard stack.
struct EvaluationOptions {
  // Windows [start_s, start_s + duration_s) in which every camera detection is removed (dropout).
  std::vector<std::pair<double, double>> detection_dropouts_s;
  // The mission section's metrics count only these FSM states (default FollowNet).
  bool include_turns_in_metrics = false;
};

// `survey:` the scripted mapping pass (`netpen survey`): laps of the net at each stand-off and
// depth with a sinusoidal yaw sweep. The survey pilot stands in for a person and steers from truth;
// the recording holds only sensor data.
struct SurveyParams {
  std::vector<double> standoffs_m{0.5};
  std::vector<double> depths_m{0.3};
  double speed_m_s = 0.1;
  double yaw_sweep_deg = 20.0;
  double yaw_sweep_period_s = 12.0;
  bool record_images = false;
};

struct Scenario {
  std::filesystem::path path;
  std::string name;
  std::string description;
  std::uint64_t seed = 1;
  double duration_s = 60.0;

  onboard::OnboardProfile onboard;  // belief: the only configuration the onboard stack is given
  sim::SimWorld sim;                // truth: the simulator's plant, sensors, camera and world

  std::optional<std::filesystem::path> map_path;  // default tag map (scenario's, else the profile's)
  InitialState initial;
  EvaluationOptions evaluation;
  SurveyParams survey;
  std::vector<sim::FaultSpec> faults;  // injected into the simulated world (docs/faults.md)
};

// Loads and validates a whole scenario (every section, unknown top-level keys rejected).
// Throws io::ConfigError "file:line: key: message".
Scenario load_scenario(const std::string& name_or_path);
// The same for scenario text already in memory (the fuzz target's entry point): `path` names it in
// messages and anchors its relative paths (onboard:, world:, map:), which are still read from disk.
Scenario parse_scenario(const std::string& yaml_text, const std::filesystem::path& path);

}  // namespace netpen::mission
