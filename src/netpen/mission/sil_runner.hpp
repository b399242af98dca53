#pragma once
// run_mission: one closed-loop SIL mission = the simulator (SimEnvironment: truth plant, sensors,
// camera renderer) + the onboard stack (onboard::NavigationStack, configured only from the
// scenario's onboard profile and the tag map) + observers (observers.hpp: metrics, logs, plots,
// progress, the sensor log for `netpen replay`). A deterministic multi-rate loop on an integer
// nanosecond clock, stepping at the plant rate:
//   plant (RK4)          sim.plant.rate_hz, 1 kHz default
//   IMU / depth / DVL    sim.sensors.* rates (200 / 50 / 10 Hz) -> stack.add_imu/depth/dvl
//   camera               sim.camera_sim.rate_hz (20 Hz): rendered at capture, detected by the
//                        stack's front end, delivered at capture + latency + processing delay
//   ESC telemetry        sim.sensors.esc.rate_hz when enabled -> stack.add_esc
//   stack.tick(t)        every plant step: due poses -> EKF; mission + control at stack.control_hz
// Injected faults (sim/faults.hpp) act on the world and the streams above only, never on the stack.
// Truth reaches only the simulator and the observers. Wall-clock timing is measured for the report
// only; a run with the same scenario, seed and map is byte-identical apart from the `timing` object.
#include <atomic>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/mapping/tag_map.hpp"
#include "netpen/mission/observers.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/rosbridge/dds_sink.hpp"
#include "netpen/rosbridge/run_log.hpp"

namespace netpen::mission {

struct RunOptions {
  std::filesystem::path controller_path;  // empty: the scenario's controller
  std::optional<std::uint64_t> seed;      // empty: the scenario's seed
  std::optional<double> duration_s;       // empty: the scenario's duration
  std::filesystem::path out_dir;          // empty: write nothing
  bool write_plots = true;
  bool show_progress = true;
  // Evaluation only (the control studies of issue 7): the controller and mission see the true state
  // instead of the estimate. Reported in the summary as state_source = "truth".
  bool truth_state_feedback = false;
  // Evaluation only: Gaussian noise added to the truth fed back (position m, yaw rad, velocity m/s,
  // yaw rate rad/s); used with truth_state_feedback to emulate estimator noise.
  Eigen::Vector4d truth_noise_sigma = Eigen::Vector4d::Zero();
  // Evaluation only: the tag map passed in is the world's true one (netpen run --true-map), not a
  // built map. Reported in the summary as map_source = "truth".
  bool map_is_truth = false;
  // Evaluation only: override the steady current (m/s, in W) on top of the scenario's model.
  std::optional<Eigen::Vector3d> extra_current_W_m_s;
  // Truth: the world's mean current replaced by {speed m/s, direction deg (0 toward north, 90 toward
  // east)}, its Gauss-Markov variability kept (netpen run --current-mean; a campaign's drawn current).
  std::optional<Eigen::Vector2d> current_mean;
  // Truth: the seed whose true world (perturbation draw, true_world()) the run flies in; default the
  // run's seed. Runs that share one surveyed map share its world: the survey's seed.
  std::optional<std::uint64_t> world_seed;
  // The map's file (for the sensor log's copy; empty: the map is saved from memory).
  std::filesystem::path map_path;
  // Also record the stack's inputs to out_dir/sensors/ for `netpen replay` (and write
  // out_dir/onboard.csv, the stack's outputs the replay reproduces).
  bool record_sensors = false;
  // The firmware the stack's RC overrides go through when its profile has stack.actuation:
  // ardusub_rc (sim::load_ardusub_params: a name under config/worlds/autopilots/ or a path).
  std::string autopilot = "ardusub";
  // OUT/run.mcap (rosbridge/run_log.hpp): on by default when out_dir is set.
  rosbridge::McapLogOptions mcap;
  // `--ros2`: publish the run over DDS while it runs (mission/dds_observer.hpp, docs/dds.md).
  rosbridge::Ros2Options ros2;
  const std::atomic<bool>* stop_requested = nullptr;  // Ctrl-C: finish early, marked interrupted
  // Injected faults (netpen run --fault SPEC), after the scenario's `faults:` (docs/faults.md).
  std::vector<sim::FaultSpec> faults;
  // The operator's declaration (netpen run --thruster-failed N, 1-based): the onboard stack starts
  // with these thrusters out of service. Onboard input, unlike `faults`: the plant is untouched.
  std::vector<int> failed_thrusters;
  // Each event (fault start/end, the stack's findings) as a stdout line "[t s] event: TEXT".
  bool print_events = true;
  // The camera pipeline: with 2 (0: the cores this process may use, at most 2) each frame's detection runs on a
  // second thread beside the plant and the next render, with the same results as with 1
  // (docs/simulator.md). One thread regardless with inspection on or record_sensors.
  int threads = 0;
};

// RunOptions::threads resolved: 0 -> the cores this process may run on (its affinity), at most 2; else as given.
int resolved_threads(int threads);

struct RunResult {
  nlohmann::json summary;  // what summary.json holds (with the `timing` object)
  std::vector<LogSample> samples;
  bool interrupted = false;
};

// Runs one closed-loop mission. `map` is the tag map the localizer uses (built by `netpen map`).
// Throws io::ConfigError / std::runtime_error for unusable inputs (before the loop starts).
RunResult run_mission(const Scenario& scenario, const mapping::TagMap& map, const RunOptions& options);

// Writes summary.json (atomically) with a stable key order and number format.
void write_summary(const std::filesystem::path& path, const nlohmann::json& summary);

// The scenario with its onboard stack's actuation path and/or control rate replaced (`netpen run
// --actuation/--control-hz`, `netpen experiment`). The ardusub_rc path switches the stack's
// thruster-health monitor off (it has no motor-command belief on that path; onboard/profile.hpp).
// Throws std::invalid_argument for a control rate that is not finite, not > 0, or above the world's
// plant rate.
Scenario with_actuation(Scenario sc, std::optional<onboard::ActuationPath> actuation, std::optional<double> control_hz);

}  // namespace netpen::mission
