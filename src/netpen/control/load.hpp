#pragma once
// Controller configuration: YAML under config/controllers/, parsed strictly with io::YamlNode.
//
//   type: nfc | nfc_dob | pid | stsmc       selects the law; the remaining keys are per type
//   saturation: allocator | none            (optional, default allocator) whether the limiter passed
//                                           to load_controller applies; `none` is for analysis only
// See config/controllers/*.yaml for the documented keys, and docs/control.md.
//
// Every error is an io::ConfigError "file:line: key: message" (non-finite numbers, unknown keys,
// singular nominal mass matrix, gains for which the closed loop is not stable, ...).
#include <filesystem>
#include <memory>
#include <string>

#include "netpen/control/controller.hpp"
#include "netpen/control/nfc.hpp"
#include "netpen/control/nfc_dob.hpp"
#include "netpen/control/pid.hpp"
#include "netpen/control/stsmc.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/model/vehicle_params.hpp"

namespace netpen::control {

// Maps the CLI's --controller value to a file: "nfc" -> nfc-paper.yaml, "pid" -> pid-paper.yaml,
// any other bare name -> config/controllers/<name>.yaml, an existing path is kept.
std::filesystem::path resolve_controller(const std::string& name_or_path);

// The limiter for a vehicle: its thrust allocator (geometry, T200 table, allocation policy).
WrenchLimiter make_limiter(const model::VehicleParams& vehicle);

// Builds the controller described by the file. `limiter` is what the thrusters can deliver
// (control::make_limiter from the vehicle's allocator); ignored when the file says saturation: none.
std::unique_ptr<Controller> load_controller(const std::filesystem::path& path, const WrenchLimiter& limiter);
// Same, limited by the vehicle's allocator: load_controller(path, make_limiter(vehicle)).
std::unique_ptr<Controller> load_controller(const std::filesystem::path& path, const model::VehicleParams& vehicle);
// Same from an already-open node (a scenario's inline `controller:` section).
std::unique_ptr<Controller> parse_controller(const io::YamlNode& node, const WrenchLimiter& limiter);

// Section parsers (each calls expect_done on its own map).
model::Rov4DofParams parse_nominal_model(const io::YamlNode& node);
NfcParams parse_nfc_params(const io::YamlNode& root);
NfcDobParams parse_nfc_dob_params(const io::YamlNode& root);
PidParams parse_pid_params(const io::YamlNode& root);
StsmcParams parse_stsmc_params(const io::YamlNode& root);

}  // namespace netpen::control
