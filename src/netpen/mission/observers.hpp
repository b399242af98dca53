#pragma once
// Observers of a SIL run: everything that watches the closed loop without taking part in it. The
// SIL runner (sil_runner.hpp) is the simulator + the onboard stack + these:
//   RunMetrics         the summary's figures: truth against reference and estimate (paper metrics),
//                      clearance, contacts, effort, per-frame localizer error, component counters
//   RunLogWriter       log.csv (one row per control step), truth.tum and estimate.tum (ENU/FLU)
//   SampleRecorder     LogSample per control step, kept in memory for the plots and the experiment
//   OnboardLogWriter   onboard.csv: the stack's own outputs (onboard/step_log.hpp), what a replay
//                      of the run's sensor log must reproduce byte for byte
//   SensorLogRecorder  the stack's inputs (IMU, depth, DVL, detection frames) as a recording that
//                      `netpen replay` runs the stack on, with no simulator
//   ProgressObserver   the terminal progress bar
// Observers see truth (they are evaluation); nothing they hold flows back into the stack.
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/io/progress.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/mission/metrics.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/sim/plant.hpp"
#include "netpen/sim/world.hpp"

namespace netpen::mission {

class SimEnvironment;

// One logged control step, kept in memory for figures (the experiment overlays controllers).
struct LogSample {
  double t_s = 0.0;
  Vector4d eta_true = Vector4d::Zero();
  Vector4d eta_est = Vector4d::Zero();
  Vector4d eta_ref = Vector4d::Zero();
  double err_x_m = 0.0, err_y_m = 0.0, err_z_m = 0.0, err_yaw_rad = 0.0;
  bool measured = false;  // counted in the path-frame metrics (FollowNet)
  int fsm_state = 0;
  ThrusterCommands commands{};
  // Evaluation of the estimate fed to the mission and controller (NaN while it is invalid):
  // position error (estimate - truth, W), body-velocity error (B), and the estimate's position
  // covariance (W), for the EKF studies (NEES, error curves).
  Eigen::Vector3d pos_err_W_m = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d vel_err_B_m_s = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Matrix3d pos_cov_W_m2 = Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// A camera frame as the stack received it.
struct FrameEvent {
  const DetectionFrame& frame;                    // after the scenario's injected dropouts
  const std::optional<RigPoseMeasurement>& pose;  // the front end's pose (delivered later)
  const Pose3& X_WB_true;                         // truth at capture (evaluation)
  bool dropped_by_scenario = false;
  const ImageFrame* image = nullptr;              // the rendered image (for the MCAP log)
};

// One control step: the stack's decision and the truth around it.
struct ControlEvent {
  const onboard::ControlStep& step;
  const sim::TruthState& truth;
  const SimEnvironment& env;
  int tags_in_view = 0;  // in the newest frame delivered to the stack (delivery stamp <= now)
  bool measured = false; // counted in the path-frame metrics
  PathFrameError error;  // truth against the reference, path frame (NaN without a reference)
  double net_distance_m = 0.0;  // true distance to the net curtain
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void on_imu(const ImuSample&) {}
  virtual void on_depth(const DepthSample&) {}
  virtual void on_dvl(const DvlSample&) {}
  virtual void on_frame(const FrameEvent&) {}
  virtual void on_control(const ControlEvent&) {}
  // A run event at sim time t: an injected fault's start or end, a finding of the stack's fault
  // detection ("onboard: ...").
  virtual void on_event(Time /*t*/, const std::string& /*text*/) {}
  // The run ended at sim time t (interrupted or not); write files, fill the summary.
  virtual void on_end(Time /*t*/, bool /*interrupted*/) {}
};

class RunMetrics final : public RunObserver {
 public:
  RunMetrics(const Scenario& sc, double control_dt_s) : sc_(sc), dt_s_(control_dt_s) {}
  void on_frame(const FrameEvent& e) override;
  void on_control(const ControlEvent& e) override;
  // Writes the figures into the summary (the caller adds the identity and component counters).
  void summarize(nlohmann::json& s) const;
  bool feedback_is_truth = false;  // localization error is not measured against itself

 private:
  const Scenario& sc_;
  double dt_s_;
  ErrorStats err_x_, err_z_, err_yaw_, err_y_;  // truth against the reference (netpen's score)
  ErrorStats est_x_, est_z_, est_yaw_, est_y_;  // the onboard estimate against the reference (the paper's)
  ErrorStats loc_pos_, loc_yaw_, loc_vel_, frame_pos_, frame_yaw_;
  EffortMeter effort_;
  double min_net_distance_m_ = std::numeric_limits<double>::infinity();
  long frames_ = 0, frames_with_detections_ = 0, frames_dropped_ = 0, tags_detected_ = 0;
  long contact_steps_ = 0;
  std::map<std::string, long> contacts_by_surface_;
  double inspected_m_ = 0.0;
  nlohmann::json transitions_ = nlohmann::json::array();
};

class RunLogWriter final : public RunObserver {
 public:
  // Throws std::runtime_error when a file cannot be written.
  explicit RunLogWriter(const std::filesystem::path& dir);
  ~RunLogWriter() override;
  void on_control(const ControlEvent& e) override;
  void on_end(Time t, bool interrupted) override;

 private:
  struct Files;
  std::unique_ptr<Files> f_;
};

class SampleRecorder final : public RunObserver {
 public:
  void on_control(const ControlEvent& e) override;
  std::vector<LogSample> samples;
};

class OnboardLogWriter final : public RunObserver {
 public:
  explicit OnboardLogWriter(std::filesystem::path path) : path_(std::move(path)) {}
  void on_control(const ControlEvent& e) override;
  void on_end(Time t, bool interrupted) override;  // writes the file atomically

 private:
  std::filesystem::path path_;
  std::string text_;
};

// Records the stack's inputs; on_end writes DIR/ (mapping recording + replay.yaml + map.yaml).
class SensorLogRecorder final : public RunObserver {
 public:
  struct Setup {
    std::filesystem::path dir;
    Time tick_period = 0;                  // the runner's loop period (the plant step)
    std::filesystem::path scenario_path;   // the scenario whose onboard profile the stack ran
    std::filesystem::path controller_path; // the controller file the stack ran
    std::filesystem::path map_path;        // the map file the stack ran (copied as map.yaml), or
    const mapping::TagMap* map = nullptr;  // the map itself when it has no file (saved as map.yaml)
    std::vector<vision::CameraModel> cameras;
  };
  explicit SensorLogRecorder(Setup setup);
  void on_imu(const ImuSample& m) override { rec_.imu.push_back(m); }
  void on_depth(const DepthSample& m) override { rec_.depth.push_back(m); }
  void on_dvl(const DvlSample& m) override { rec_.dvl.push_back(m); }
  void on_frame(const FrameEvent& e) override { rec_.frames.push_back(e.frame); }
  void on_end(Time t, bool interrupted) override;

 private:
  Setup setup_;
  mapping::SurveyRecording rec_;
};

class ProgressObserver final : public RunObserver {
 public:
  ProgressObserver(const std::string& label, double duration_s) : bar_(label, duration_s) {}
  void on_control(const ControlEvent& e) override;
  void on_end(Time t, bool interrupted) override;

 private:
  io::ProgressBar bar_;
  Time next_ = 0;
};

}  // namespace netpen::mission
