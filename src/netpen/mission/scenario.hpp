#pragma once
// Scenario loading. A scenario YAML (config/scenarios/NAME.yaml) composes every section a run
// needs; each section is parsed by its own module's parser:
//   name, description, seed, duration_s
//   vehicle: path            model::load_vehicle_params
//   camera: path             vision::load_camera_file
//   controller: path         control (default; --controller overrides)
//   estimator: path          estimation::load_ekf_params
//   world:                   sim::parse_world_spec   (its `net:` via io::parse_net_spec)
//   current:, disturbances:  sim
//   sensors:                 sim (imu, depth, dvl)
//   camera_sim:              sim::parse_camera_sim_params
//   detector:                vision::parse_tag_detector_params
//   localizer:               mapping
//   mission:                 planning::parse_mission_params
//   rates:, initial_state:   mission (this module)
//
// Subcommands that need only a few sections (render, plan) use open_scenario() and parse what they
// need; `netpen run` uses the full loader, which also rejects unknown top-level keys.
#include <filesystem>
#include <string>

#include "netpen/io/config_paths.hpp"
#include "netpen/io/yaml_node.hpp"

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

}  // namespace netpen::mission
