#pragma once
// Each subcommand of `netpen` registers itself on the root CLI11 app. Subcommands stay thin:
// parse options, load configs, call the library, report. Errors are thrown as exceptions and
// reported once by main() with a non-zero exit.
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace netpen::app {

// Thrown by a subcommand to exit with a specific status after printing `what()`.
class CommandError : public std::runtime_error {
 public:
  explicit CommandError(const std::string& what, int exit_code = 1) : std::runtime_error(what), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// For every floating-point option (each element of a list option): CLI11's Range and
// PositiveNumber let "nan" through (every comparison with NaN is false), and "inf" passes any
// one-sided bound. Put it first in the chain: `->check(kFinite)->check(CLI::Range(...))`.
inline const CLI::Validator kFinite(
    [](std::string& text) -> std::string {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (end == text.c_str()) return {};  // not a number: the option's own conversion reports it
      if (!std::isfinite(v)) return "must be a finite number, got '" + text + "'";
      return {};
    },
    "FINITE", "finite");

void register_plant(CLI::App& app);       // open-loop plant from thruster commands
void register_render(CLI::App& app);      // render the simulated camera view
void register_detect(CLI::App& app);      // AprilTag front end on images / video
void register_inspect(CLI::App& app);     // net inspector (damage, fouling) on images / video / bags
void register_survey(CLI::App& app);      // scripted mapping survey recording
void register_map(CLI::App& app);         // build the tag map from a recording
void register_plan(CLI::App& app);        // inspection path and reference
void register_run(CLI::App& app);         // one closed-loop mission
void register_experiment(CLI::App& app);  // paper reproduction experiments
void register_ekf_study(CLI::App& app);   // EKF closed-loop acceptance study
void register_replay(CLI::App& app);      // the onboard stack on a recorded sensor log
void register_mavlink_inspect(CLI::App& app);  // decoded MAVLink messages from an endpoint
void register_score_flight(CLI::App& app);  // a two-process flight scored from its two logs
void register_camera_probe(CLI::App& app);     // frame rate and counters of a camera URL
void register_vehicle(CLI::App& app);          // the onboard stack on a live ArduSub vehicle
void register_dvl_inspect(CLI::App& app);      // decoded reports of a Water Linked DVL over TCP
void register_sim_vehicle(CLI::App& app);      // the simulated vehicle behind an ArduSub-like MAVLink endpoint
void register_campaign(CLI::App& app);
void register_report(CLI::App& app);           // the inspection report (HTML) of a run folder         // many runs (sets x seeds), resumable, aggregated
void register_tagslam_compare(CLI::App& app);  // TagSLAM regression cases vs TagSLAM's results
// netpen map --tagslam-project (cmd_tagslam.cpp)
void run_tagslam_project(const std::string& dir, const std::string& bag, const std::string& config, const std::string& out);
void register_bag_info(CLI::App& app);         // topics, types, counts of a ROS 1 or ROS 2 MCAP bag
void register_ros2_localize(CLI::App& app);     // the vision front end + localizer + EKF as a ROS 2 node over DDS

}  // namespace netpen::app
