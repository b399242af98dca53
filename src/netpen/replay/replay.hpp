#pragma once
// replay: runs the onboard stack on a recorded sensor log, with no simulator. It is a runner, as the
// SIL runner is: it reads the log, drives onboard::NavigationStack with the same calls in the same
// order as the run that recorded it, and writes the stack's outputs. The `replay` target links
// `onboard`, never `sim` (the build enforces it).
//
// A sensor log is a folder (`netpen run --record-sensors` writes OUT/sensors/):
//   recording.yaml, frames.csv, detections.csv, imu.csv, depth.csv, dvl.csv, cameras/
//                  the stack's inputs: a mapping::SurveyRecording (mapping/recording.hpp)
//   replay.yaml    how the stack was driven: tick_period_ns, end_ns, interrupted, and the
//                  scenario, controller and map the run used (the scenario only for its
//                  `onboard:` profile and `mission:` override)
//   map.yaml       the tag map the stack localized against
// Per tick t = 0, dt, 2 dt, ... < end_ns: every IMU, then depth, then DVL sample stamped <= t; every
// detection frame captured <= t (localized at once, delivered at its delivery stamp); then
// NavigationStack::tick(t). A log written from a real vehicle has the same layout; its tick period
// is the period its runtime ticked the stack at.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "netpen/mapping/recording.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/rosbridge/run_log.hpp"

namespace netpen::replay {

struct ReplayLog {
  std::filesystem::path dir;
  mapping::SurveyRecording recording;
  Time tick_period = 0;
  Time end = 0;
  bool interrupted = false;
  std::filesystem::path scenario_path;    // may be empty (a log from a vehicle names a profile instead)
  std::filesystem::path profile_path;     // alternative to scenario_path
  std::filesystem::path controller_path;  // may be empty: the profile's controller
  std::filesystem::path map_path;         // resolved against dir
};

// Reads DIR (see above). Throws std::runtime_error / io::ConfigError "file:line: key: what".
ReplayLog read_replay_log(const std::filesystem::path& dir);

struct ReplayOptions {
  std::filesystem::path out_dir;  // empty: write nothing
  bool show_progress = false;
  // out_dir/run.mcap (rosbridge/run_log.hpp) when out_dir is set and mcap.enabled; the scene
  // (installation frames, net, map) gives its /tf_static and markers. No images: a log holds none.
  rosbridge::McapLogOptions mcap;
  rosbridge::McapScene mcap_scene;
};

struct ReplayResult {
  nlohmann::json summary;   // stack counters, final FSM state, replayed time
  std::string onboard_csv;  // onboard/step_log.hpp rows: what out_dir/onboard.csv holds
  std::int64_t control_steps = 0;
};

// Drives `stack` through the log. The stack must be freshly constructed from the profile and map
// the log was recorded with for the outputs to repeat the run's.
ReplayResult run_replay(const ReplayLog& log, onboard::NavigationStack& stack, const ReplayOptions& options = {});

}  // namespace netpen::replay
