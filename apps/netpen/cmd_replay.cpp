// netpen replay: the onboard stack on a recorded sensor log, with no simulator. This file uses the
// replay and onboard modules only (the `netpen` binary links the simulator for its other commands).
#include <cstdio>

#include "commands.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/onboard/scenario_profile.hpp"
#include "mcap_options.hpp"
#include "netpen/replay/replay.hpp"

namespace netpen::app {

void register_replay(CLI::App& app) {
  struct Opts {
    std::string log;
    std::string profile;
    std::string scenario;
    std::string controller;
    std::string map;
    std::string out;
    bool quiet = false;
    rosbridge::McapLogOptions mcap;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "replay",
      "Run the onboard stack on a recorded sensor log (`netpen run --record-sensors` writes OUT/sensors/), with no "
      "simulator. Writes onboard.csv (the stack's outputs, one row per control step), estimate.tum and summary.json.");
  sub->add_option("LOG", o->log, "sensor log folder")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--profile", o->profile, "onboard profile (config/onboard/NAME.yaml or FILE); default: the log's");
  sub->add_option("--scenario", o->scenario,
                  "take the onboard profile a scenario names (with its mission override); default: the log's")
      ->excludes(sub->get_option("--profile"));
  sub->add_option("--controller", o->controller, "controller file; default: the log's, else the profile's");
  sub->add_option("--map", o->map, "tag map (poses.yaml); default: the log's map.yaml");
  sub->add_option("--out", o->out, "output folder (default: LOG/replay)");
  sub->add_flag("--quiet", o->quiet, "no progress bar");
  add_mcap_options(sub, o->mcap);
  sub->callback([o] {
    const replay::ReplayLog log = replay::read_replay_log(o->log);
    onboard::OnboardProfile profile;
    if (!o->profile.empty()) {
      profile = onboard::load_onboard_profile(o->profile);
    } else if (!o->scenario.empty()) {
      profile = onboard::load_scenario_profile(o->scenario);
    } else if (!log.profile_path.empty()) {
      profile = onboard::load_onboard_profile(log.profile_path.string());
    } else if (!log.scenario_path.empty()) {
      profile = onboard::load_scenario_profile(log.scenario_path);
    } else {
      throw CommandError(o->log + "/replay.yaml names no profile or scenario: give --profile FILE");
    }
    const std::filesystem::path controller =
        !o->controller.empty() ? std::filesystem::path(o->controller) : log.controller_path;
    const std::filesystem::path map_path = o->map.empty() ? log.map_path : std::filesystem::path(o->map);
    const mapping::TagMap map = mapping::load_tag_map(map_path);
    onboard::NavigationStack stack(profile, map, onboard::make_controller(profile, controller));
    replay::ReplayOptions ro;
    ro.out_dir = o->out.empty() ? std::filesystem::path(o->log) / "replay" : std::filesystem::path(o->out);
    ro.show_progress = !o->quiet;
    ro.mcap = o->mcap;
    ro.mcap_scene = {rosbridge::installation_frames(profile.installation), &profile.net, &map, {}};
    const replay::ReplayResult r = replay::run_replay(log, stack, ro);
    std::printf("replayed %.1f s: %lld control steps, FSM %s; localizer %ld/%ld frames\n",
                r.summary["replayed_time_s"].get<double>(), static_cast<long long>(r.control_steps),
                r.summary["fsm_final_state"].get<std::string>().c_str(),
                r.summary["localizer"]["frames_localized"].get<long>(), r.summary["localizer"]["frames"].get<long>());
    std::printf("outputs: %s/{onboard.csv,estimate.tum,summary.json%s}\n", ro.out_dir.c_str(),
                o->mcap.enabled ? ",run.mcap" : "");
  });
}

}  // namespace netpen::app
