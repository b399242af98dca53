// netpen run: one closed-loop mission in the SIL simulator.
#include <cmath>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "netpen/control/load.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mission/metrics.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/sil_runner.hpp"
#include "netpen/mission/sim_environment.hpp"
#include "netpen/mission/survey.hpp"
#include "mcap_options.hpp"
#include "ros2_options.hpp"
#include "run_support.hpp"
#include "signals.hpp"

namespace netpen::app {
namespace {

// "SPEED_M_S@DIRECTION_DEG", both finite, speed in [0, 5], direction any (wrapped to [0, 360)).
Eigen::Vector2d parse_current_mean(const std::string& text) {
  const auto at = text.find('@');
  auto fail = [&](const std::string& why) -> Eigen::Vector2d {
    throw CommandError("--current-mean '" + text + "': " + why + " (expected SPEED_M_S@DIRECTION_DEG, e.g. 0.3@45)", 2);
  };
  if (at == std::string::npos) return fail("no '@'");
  double v[2];
  const std::string parts[2] = {text.substr(0, at), text.substr(at + 1)};
  for (int i = 0; i < 2; ++i) {
    std::size_t used = 0;
    try {
      v[i] = std::stod(parts[i], &used);
    } catch (const std::exception&) {
      return fail("'" + parts[i] + "' is not a number");
    }
    if (used != parts[i].size() || !std::isfinite(v[i])) return fail("'" + parts[i] + "' is not a finite number");
  }
  if (v[0] < 0.0 || v[0] > 5.0) return fail("the speed must be in [0, 5] m/s");
  return {v[0], std::fmod(std::fmod(v[1], 360.0) + 360.0, 360.0)};
}

}  // namespace

void register_run(CLI::App& app) {
  struct Opts {
    std::string scenario;
    std::string controller;
    std::string map;
    std::optional<std::uint64_t> seed;
    std::optional<double> duration;
    std::string out;
    bool no_plots = false;
    bool truth_state = false;
    bool true_map = false;
    bool record_sensors = false;
    std::vector<std::string> faults;
    std::vector<int> failed_thrusters;
    std::string current_mean;
    std::string perturbations;
    std::optional<std::uint64_t> world_seed;
    int threads = 0;
    std::string actuation;
    std::optional<double> control_hz;
    std::string autopilot = "ardusub";
    bool inspect = false;
    rosbridge::McapLogOptions mcap;
    Ros2Cli ros2;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("run", "Run one closed-loop mission in the software-in-the-loop simulator.");
  sub->add_option("--scenario", o->scenario, "scenario name (config/scenarios/NAME.yaml) or file")->required();
  sub->add_option("--controller", o->controller, "nfc | pid | nfc-dob | stsmc | nfc-consistent | FILE (default: the scenario's)");
  sub->add_option("--map", o->map,
                  "tag map (poses.yaml) from `netpen map`; default: the scenario's map, else a survey and map are made "
                  "first and saved in OUT/");
  sub->add_option("--seed", o->seed, "random seed (default: the scenario's)");
  sub->add_option("--duration", o->duration, "simulated time limit in s (default: the scenario's)")->check(kFinite)
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", o->out, "output folder (default: results/run-SCENARIO)");
  sub->add_flag("--no-plots", o->no_plots, "skip the PNG plots");
  sub->add_flag("--truth-state", o->truth_state,
                "evaluation only: feed the TRUE state to the mission and controller instead of the EKF estimate");
  sub->add_flag("--true-map", o->true_map,
                "evaluation only: localize against the world's TRUE tag poses instead of a built map (isolates the map's "
                "error from the rest of the stack)")
      ->excludes(sub->get_option("--map"));
  sub->add_flag("--inspect", o->inspect,
                "turn the profile's net inspection on (inspection.enabled): OUT/findings.json, coverage.json, "
                "findings.geojson, crops/ and the summary's inspection objects (docs/inspection.md)");
  sub->add_flag("--record-sensors", o->record_sensors,
                "also record the onboard stack's inputs to OUT/sensors/ for `netpen replay` (it reproduces OUT/onboard.csv)");
  sub->add_option("--fault", o->faults,
                  "inject a fault into the simulated world, NAME@START_S[+DURATION_S][,KEY=VALUE]... (repeatable; "
                  "e.g. no_tags@20+10, thruster_dead@30,thruster=2; docs/faults.md lists them)")
      ->allow_extra_args(false);
  sub->add_option("--thruster-failed", o->failed_thrusters,
                  "the operator declares thruster N (1..6, M1..M6) failed: the onboard allocator works without it "
                  "from the start (repeatable; for ESCs without telemetry)")
      ->check(CLI::Range(1, 6))
      ->allow_extra_args(false);
  sub->add_option("--current-mean", o->current_mean,
                  "simulated world: replace the world's mean current by SPEED_M_S@DIRECTION_DEG (toward; 0 = north, "
                  "90 = east), keeping its variability; e.g. 0.3@45 (netpen campaign --draw-current uses it)");
  sub->add_option("--perturbations", o->perturbations, kPerturbationsHelp);
  sub->add_option("--threads", o->threads,
                  "camera pipeline: 2 detects each frame on a second thread beside the plant and the next render, with "
                  "the same results as 1 (0, the default: the cores this process may use, at most 2; one thread regardless with "
                  "--inspect or --record-sensors)")
      ->check(CLI::Range(0, 2));
  sub->add_option("--world-seed", o->world_seed,
                  "simulated world: draw the true world (perturbations) of this seed instead of the run's, e.g. the "
                  "seed whose survey built --map (default: the run's seed)")
      ->needs(sub->get_option("--map"));
  sub->add_option("--actuation", o->actuation,
                  "allocator: the controller's output is a wrench in N and N m, allocated by the stack; ardusub-rc: it "
                  "is read as RC stick offsets in us through ArduSub's MANUAL mixer (the paper's PID path; "
                  "docs/control.md). Default: the profile's stack.actuation")
      ->check(CLI::IsMember({"allocator", "ardusub-rc"}));
  sub->add_option("--control-hz", o->control_hz, "the stack's control rate in Hz (default: the profile's stack.control_hz)")
      ->check(kFinite)
      ->check(CLI::PositiveNumber);
  sub->add_option("--autopilot", o->autopilot,
                  "the firmware the ardusub-rc path flies through (config/worlds/autopilots/NAME.yaml or a file)")
      ->capture_default_str();
  add_mcap_options(sub, o->mcap);
  add_ros2_options(sub, o->ros2);
  sub->callback([o] {
    std::optional<Eigen::Vector2d> current_mean;
    if (!o->current_mean.empty()) current_mean = parse_current_mean(o->current_mean);
    // Fault specs first: a typo must not cost the survey.
    std::vector<sim::FaultSpec> faults;
    for (const std::string& f : o->faults) faults.push_back(sim::parse_fault_spec(f));
    std::optional<onboard::ActuationPath> actuation;
    if (!o->actuation.empty()) actuation = parse_actuation_path(o->actuation);
    mission::Scenario sc = mission::load_scenario(o->scenario);
    apply_perturbation_option(sc, o->perturbations);
    if (o->inspect) sc.onboard.inspection.enabled = true;
    try {
      sc = mission::with_actuation(std::move(sc), actuation, o->control_hz);
    } catch (const std::invalid_argument& e) {
      throw CommandError(std::string("--control-hz: ") + e.what(), 2);
    }
    sim::FaultSchedule(faults).validate(sc.sim.world);
    const std::filesystem::path out =
        o->out.empty() ? std::filesystem::path("results") / ("run-" + sc.name) : std::filesystem::path(o->out);
    std::filesystem::create_directories(out);
    std::filesystem::path map_path;
    const mapping::TagMap map =
        o->true_map ? mission::true_tag_map(mission::true_world(sc, o->world_seed.value_or(o->seed.value_or(sc.seed))).world)
                    : obtain_map(sc, o->map, out, o->seed, &map_path);
    mission::RunOptions ro;
    if (!o->controller.empty()) ro.controller_path = control::resolve_controller(o->controller);
    ro.seed = o->seed;
    ro.duration_s = o->duration;
    ro.out_dir = out;
    ro.write_plots = !o->no_plots;
    ro.truth_state_feedback = o->truth_state;
    ro.map_is_truth = o->true_map;
    ro.map_path = map_path;
    ro.record_sensors = o->record_sensors;
    ro.autopilot = o->autopilot;
    ro.mcap = o->mcap;
    ro.faults = faults;
    ro.failed_thrusters = o->failed_thrusters;
    ro.current_mean = current_mean;
    ro.world_seed = o->world_seed;
    ro.threads = o->threads;
    ro.ros2 = resolve_ros2(o->ros2);
    if (ro.ros2.enabled) {
      std::printf("ros2: publishing on DDS domain %u (%s)\n", ro.ros2.participant.domain_id,
                  ro.ros2.participant.config.empty() ? "CYCLONEDDS_URI" : ro.ros2.participant.config.c_str());
    }
    ro.stop_requested = install_interrupt_handler();
    const mission::RunResult r = mission::run_mission(sc, map, ro);
    print_run_summary(r.summary);
    std::printf("outputs: %s/{summary.json,log.csv,onboard.csv,truth.tum,estimate.tum%s,plots/%s}\n", out.c_str(),
                o->mcap.enabled ? ",run.mcap" : "", o->record_sensors ? ",sensors/" : "");
    if (r.interrupted) throw CommandError("interrupted: partial results written to " + out.string(), 130);
  });
}

}  // namespace netpen::app
