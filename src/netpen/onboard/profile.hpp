#pragma once
// OnboardProfile: everything the vehicle BELIEVES, loaded from one onboard profile file
// (config/onboard/NAME.yaml). It is the whole configuration of onboard::NavigationStack and of the
// offline map builder, and it never reads the simulated world: the net polygon the mission plans
// on is the design polygon a crew has, the tag sizes are the printed ones, the reference tag's pose
// is the surveyed one, the vehicle and camera are the nominal model and the calibration.
//
// Profile keys (paths are relative to the profile file; docs/onboard.md documents every key):
//   name                   optional, defaults to the file stem
//   vehicle: path          model::load_vehicle_params   (nominal: allocator, controller limiter)
//   camera: path           vision::load_camera_file     (the calibration, cameras[0])
//   installation: path     io::Installation: the frame tree as the crew measured it. The camera is
//                          mounted at its `camera0` (the localizer's rig is the body B itself), the
//                          EKF's IMU, depth and DVL mounts are its `imu`, `depth`, `dvl`; the
//                          estimator file must leave its own mount keys out
//   controller: path       control::load_controller     (the default; `--controller` overrides)
//   estimator: path        estimation::load_ekf_params
//   localizer: path|map    mapping::load/parse_localizer_params
//   map_builder: path|map  mapping::load/parse_map_builder_params
//   map_setup:             optional: {tag_size_m, tag_sizes_m: {id: m}, reference_tag: {id, position_m,
//                          rpy_deg | rotation: [9 numbers, R_WT row-major, exact to the bit]},
//                          net_tag_ids: [...], net_tag_offset_m}: installation facts for the map
//   map: path              optional default tag map
//   vehicle_link: path     optional: the vehicle link file `netpen vehicle` reads (vehicle/link_config.hpp:
//                          what netpen believes about the autopilot); only the path is read here
//   detector: map          vision::parse_tag_detector_params
//   net: map               io::parse_net_spec: the design net (NED, the map frame)
//   tank: map              optional io::parse_tank_spec: walls the geofence keeps clear of (absent at sea)
//   mission: map           planning::parse_mission_params
//   stack: map             optional onboard::parse_stack_params (the stack's own glue)
//   health: map            optional onboard::parse_health_params (watchdogs, thruster health monitor)
// Throws io::ConfigError "file:line: key: message" on any invalid, missing or unknown key.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "netpen/core/geometry.hpp"
#include "netpen/estimation/ekf_params.hpp"
#include "netpen/io/installation.hpp"
#include "netpen/mapping/localizer.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/model/vehicle_params.hpp"
#include "netpen/onboard/inspection_stage.hpp"
#include "netpen/onboard/sensor_health.hpp"
#include "netpen/planning/mission_params.hpp"
#include "netpen/vision/camera_model.hpp"
#include "netpen/vision/tag_detector.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::onboard {

// The stack's own tunables: the glue between the components (`stack:` section).
// How the controller's output reaches the thrusters (`stack.actuation`).
//  - kAllocator: the output is a body wrench in N and N*m; the stack's allocator inverts the nominal
//    T200 table (with deadband cancellation) into per-thruster commands.
//  - kArduSubRc: the paper's path (issue 15): the output is read as RC stick offsets in us, sent as
//    RC overrides (RC5 forward = 1500 + X, RC6 lateral = 1500 + Y, RC3 throttle = 1500 - Z since Z
//    is down and RC3 up, RC4 yaw = 1500 + N), each clamped to +-rc_full_stick_us; ArduSub's MANUAL
//    mixer (no deadband compensation) makes the motor outputs. The stack then has no belief of the
//    motor commands, so its thruster-health monitor must be off (checked at load).
enum class ActuationPath { kAllocator, kArduSubRc };

struct StackParams {
  // Mission FSM + controller + allocation rate (Hz). The navigator runs them on the first tick at
  // or after each 1/control_hz instant.
  double control_hz = 50.0;
  ActuationPath actuation = ActuationPath::kAllocator;
  double rc_full_stick_us = 400.0;  // kArduSubRc: full stick, +-us around 1500
  // The localizer's gravity hint is the accelerometer's specific force through a first-order
  // low-pass with this time constant (s), so that vehicle accelerations and IMU noise do not tilt
  // it (mapping/localizer.hpp asks for a low-passed reading). 0 = the raw latest sample.
  double gravity_hint_time_constant_s = 0.5;
  // The FSM's saturation guard reads the recent fraction of control steps with any thruster
  // command at or beyond saturation_level: an exponential moving average with this memory (s).
  double saturation_time_constant_s = 1.0;
  double saturation_level = 0.999;
  // Detection frames waiting for their delivery stamp; when full, the oldest is dropped (counted).
  int max_pending_frames = 64;
};

// Facts of the installation that the map needs and the sensors cannot measure (`map_setup:`).
struct MapSetup {
  double tag_size_m = 0.0;                          // every tag's printed edge unless listed; 0 = unset
  std::vector<std::pair<int, double>> tag_sizes_m;  // id -> printed black-square edge (m)
  struct ReferenceTag {
    int id = -1;
    Pose3 X_WT = Pose3::Identity();  // surveyed pose (NED map frame)
  };
  std::optional<ReferenceTag> reference_tag;
  std::vector<int> net_tag_ids;  // tags the crew mounted on the net (the map builder's net prior)
  double net_tag_offset_m = 0.0; // their centres in front of the net panel
};

struct OnboardProfile {
  std::filesystem::path path;
  std::string name;

  std::filesystem::path vehicle_path;
  model::VehicleParams vehicle;              // nominal model: allocation and the controller's limiter
  std::filesystem::path camera_path;
  std::vector<vision::CameraModel> cameras;  // calibration, mounted at installation camera<i>
  std::filesystem::path installation_path;
  io::Installation installation;             // the frame tree believed (X_BF per frame)
  std::filesystem::path controller_path;
  std::filesystem::path estimator_path;
  estimation::EkfParams ekf;
  vision::TagDetectorParams detector;
  mapping::LocalizerParams localizer;
  mapping::MapBuilderParams map_builder;     // tag sizes and reference tag already applied from map_setup
  MapSetup map_setup;
  std::optional<std::filesystem::path> map_path;
  std::optional<std::filesystem::path> vehicle_link_path;  // `vehicle_link:` (netpen vehicle), when given

  NetSpec net;                               // the design net the mission plans on
  std::optional<TankSpec> tank;              // the geofence's walls; absent at sea
  planning::MissionParams mission;
  StackParams stack;
  HealthParams health;                       // `health:` the stack's fault detection (sensor_health.hpp)
  InspectionSettings inspection;             // `inspection:` the net inspection (inspection_stage.hpp), off by default
};

StackParams parse_stack_params(const io::YamlNode& node);

// NAME resolves to config/onboard/NAME.yaml; a path is taken as it is.
OnboardProfile load_onboard_profile(const std::string& name_or_path);
// From an already-open YAML map (a profile file's root).
OnboardProfile parse_onboard_profile(const io::YamlNode& root, const std::filesystem::path& path);

// The profile with another installation file (`--installation`): the cameras and the EKF's IMU, depth
// and DVL are re-mounted where FILE puts them (a mount stated in a camera file is replaced). Throws
// io::ConfigError "file:line: key: what" for an unusable file or a frame the profile needs missing.
void replace_installation(OnboardProfile& profile, const std::filesystem::path& file);

// Camera `index`'s calibration replaced by `calibration` (e.g. from a CameraInfo message), mounted at
// the installation's camera<index>. Throws std::invalid_argument when `calibration` states a mount that
// contradicts the installation, std::out_of_range for a camera the profile does not have.
void replace_camera(OnboardProfile& profile, const vision::CameraModel& calibration, int index = 0);

}  // namespace netpen::onboard
