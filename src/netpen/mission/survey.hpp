#pragma once
// The scripted mapping survey (`netpen survey`), standing in for a pilot flying the vehicle around
// the net by hand. It descends at the launch point to the first survey depth and, after 5 s of
// settling, holds still there for 10 s (a stationary span for the map builder's gyro-bias prior, at
// depth rather than at the surface); then for each configured stand-off it plans the planner's own
// loop inspection at the survey depths and speed, adds a sinusoidal yaw sweep so that tags are seen
// from several angles, and flies it with the scenario's controller on the TRUE state (a person
// watching the vehicle steers from what they see). What it records is only what the vehicle's
// sensors saw: detections, IMU, depth, the DVL (when the scenario enables it; converted to the rig
// frame) and the camera calibration.
#include <atomic>
#include <filesystem>
#include <optional>
#include <vector>

#include "netpen/mapping/recording.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/rosbridge/run_log.hpp"

namespace netpen::mission {

struct SurveyOptions {
  std::optional<std::uint64_t> seed;
  std::filesystem::path image_dir;  // non-empty and survey.record_images: PNGs written here
  bool show_progress = true;
  // Non-empty and mcap.enabled: the survey as a ROS 2 MCAP log (rosbridge/run_log.hpp). A survey
  // has no estimate: /tf map -> base_link and /netpen/truth are the truth the pilot flies on.
  std::filesystem::path mcap_path;
  rosbridge::McapLogOptions mcap;
  const std::atomic<bool>* stop_requested = nullptr;
};

struct SurveyResult {
  mapping::SurveyRecording recording;
  // Evaluation only (never part of the recording): the true X_WB at each frame's capture stamp.
  std::vector<Pose3> truth_X_WB;
  double sim_time_s = 0.0;
  long frames_with_detections = 0;
  bool interrupted = false;
};

SurveyResult run_survey(const Scenario& scenario, const SurveyOptions& options);

// Evaluation only: `truth_frames.csv` beside a recording (`netpen survey` writes it, `netpen map
// --compare-scenario` and bench/sweep_localization read it), the true X_WB at each frame's capture:
// frame,capture_ns,x_m,y_m,z_m,qx,qy,qz,qw. Not part of the recording format; the map builder never
// reads it. Writing is atomic; reading throws std::runtime_error "file:line: what" for a malformed
// row, a frame index out of sequence or a non-unit quaternion.
void write_truth_frames(const std::filesystem::path& path, const SurveyResult& survey);
std::vector<Pose3> read_truth_frames(const std::filesystem::path& path);

}  // namespace netpen::mission
