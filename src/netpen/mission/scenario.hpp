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
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "netpen/estimation/ekf_params.hpp"
#include "netpen/io/config_paths.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/localizer.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/model/vehicle_params.hpp"
#include "netpen/planning/mission_params.hpp"
#include "netpen/sim/disturbances.hpp"
#include "netpen/sim/ocean_current.hpp"
#include "netpen/sim/plant.hpp"
#include "netpen/sim/sensors/camera_sim_params.hpp"
#include "netpen/sim/sensors/nav_sensors.hpp"
#include "netpen/sim/world.hpp"
#include "netpen/vision/camera_model.hpp"
#include "netpen/vision/tag_detector.hpp"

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

// `rates:` (Hz). The plant rate comes from `plant:`; camera from `camera_sim:`; IMU, depth, DVL
// from `sensors:`. Only the control rate and the logging decimation are the runner's own.
struct RunnerRates {
  double control_hz = 50.0;
};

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

  std::filesystem::path vehicle_path;
  model::VehicleParams vehicle;
  std::filesystem::path camera_path;
  std::vector<vision::CameraModel> cameras;  // cameras[0] is the one rendered and used
  std::filesystem::path controller_path;  // default controller; --controller overrides
  std::filesystem::path estimator_path;
  estimation::EkfParams ekf;
  std::optional<std::filesystem::path> map_path;  // default tag map (relative to the scenario)

  sim::WorldSpec world;
  sim::PlantParams plant;
  sim::OceanCurrentParams current;
  sim::DisturbanceParams disturbances;
  sim::SensorParams sensors;
  sim::CameraSimParams camera_sim;
  vision::TagDetectorParams detector;
  mapping::LocalizerParams localizer;
  mapping::MapBuilderParams map_builder;
  planning::MissionParams mission;
  RunnerRates rates;
  InitialState initial;
  EvaluationOptions evaluation;
  SurveyParams survey;
};

// Loads and validates a whole scenario (every section, unknown top-level keys rejected).
// Throws io::ConfigError "file:line: key: message".
Scenario load_scenario(const std::string& name_or_path);

}  // namespace netpen::mission
