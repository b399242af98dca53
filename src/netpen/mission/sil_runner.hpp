#pragma once
// SilRunner: the software-in-the-loop closed loop. A deterministic multi-rate scheduler on an
// integer nanosecond clock, stepping at the plant rate:
//   plant (RK4)          plant.rate_hz, 1 kHz default
//   IMU / depth / DVL    sensors.* rates (200 / 50 / 10 Hz)
//   camera               camera_sim.rate_hz (20 Hz); rendered and detected at capture, delivered to
//                        the onboard stack at capture + latency + processing delay
//   EKF                  on every sensor message (the IMU rate)
//   mission + control    rates.control_hz (50 Hz)
// The onboard components (detector, localizer, EKF, mission FSM, controller, allocator) receive only
// sensor messages. Truth is used only by the simulator and by the metrics, which live here.
// Wall-clock timing is measured for the report only; it never feeds back into the simulation, so a
// run with the same scenario and seed is byte-identical apart from the `timing` object.
#include <atomic>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/mapping/tag_map.hpp"
#include "netpen/mission/scenario.hpp"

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
  const std::atomic<bool>* stop_requested = nullptr;  // Ctrl-C: finish early, marked interrupted
};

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

}  // namespace netpen::mission
