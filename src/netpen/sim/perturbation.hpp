#pragma once
// The honest twin (issue 15): per-seed draws of how this run's TRUE world differs from the design
// world in its file. A world file's optional `perturbations:` section gives, per effect, the
// distribution of its error; draw_true_world() returns the design world with one draw applied. The
// onboard stack never sees any of it: it keeps its nominal calibration and models.
//
//   perturbations:
//     enabled: bool        default true (false: the design world is the truth, as before)
//     sensing: map         SensingPerturbationSpec   (perturbation_sensing.hpp: camera, tags, IMU, depth)
//     actuation: map       ActuationPerturbationSpec (perturbation_actuation.hpp: thrusters, battery, plant)
//
// Determinism: each effect draws from its own named stream (PerturbationRng::stream), a function of
// the run seed and the stream name alone, so adding an effect never shifts another's draw.
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "netpen/sim/perturbation_actuation.hpp"
#include "netpen/sim/perturbation_sensing.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::sim {

struct SimWorld;

// Which effects a run applies (an ablation flies them one at a time): every effect has a dotted
// name ("camera.intrinsics", "thrusters.scale"); a selection names effects or groups ("camera"
// selects every "camera.*").
class PerturbationSelection {
 public:
  static PerturbationSelection all() { return PerturbationSelection(true, {}); }
  static PerturbationSelection none() { return PerturbationSelection(false, {}); }
  // "all", "none", or a comma-separated list of names or groups. Throws std::invalid_argument on an
  // empty item; names are not checked here (unknown_items() does).
  static PerturbationSelection parse(const std::string& text);
  bool enabled(std::string_view effect) const;
  std::string describe() const;  // "all", "none" or the list
  bool is_none() const { return !all_ && names_.empty(); }
  // The items that are neither an effect (known_effect_names()) nor a group of effects: typos a
  // run would otherwise silently ignore.
  std::vector<std::string> unknown_items() const;

 private:
  PerturbationSelection(bool all, std::vector<std::string> names) : all_(all), names_(std::move(names)) {}
  bool all_;
  std::vector<std::string> names_;
};

struct PerturbationSpec {
  bool enabled = false;  // false when the world file has no `perturbations:` section
  PerturbationSelection selection = PerturbationSelection::all();  // set by a run's options
  SensingPerturbationSpec sensing;
  ActuationPerturbationSpec actuation;
};

// Throws io::ConfigError "file:line: key: message".
PerturbationSpec parse_perturbation_spec(const io::YamlNode& node);

// A reproducible random source for one run's draws.
class PerturbationRng {
 public:
  explicit PerturbationRng(std::uint64_t run_seed) : seed_(run_seed) {}
  // An independent engine for one named effect ("camera.intrinsics", "thrusters", ...).
  std::mt19937_64 stream(std::string_view name) const;

 private:
  std::uint64_t seed_;
};

// What one draw chose, as named scalars in SI units ("camera.fx_px_error", "thruster3.scale"),
// in the order drawn. summary.json reports it as its `perturbation` object.
struct PerturbationDraw {
  std::vector<std::pair<std::string, double>> values;
  void add(std::string name, double value) { values.emplace_back(std::move(name), value); }
  // The first value drawn under this name; nullopt if none was.
  std::optional<double> find(std::string_view name) const {
    for (const auto& [n, v] : values)
      if (n == name) return v;
    return std::nullopt;
  }
};

// The design world with one draw of design.perturbations applied (the design world itself when
// the section is absent or disabled). `draw` (optional) receives what was drawn.
// Every effect's dotted name: the sensing half's, then the actuation half's.
std::vector<std::string> known_effect_names();

SimWorld draw_true_world(const SimWorld& design, std::uint64_t perturbation_seed, PerturbationDraw* draw = nullptr);

}  // namespace netpen::sim
