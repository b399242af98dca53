#include "netpen/mission/sil_runner.hpp"

#include <time.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <array>
#include <deque>
#include <map>
#include <random>
#include <stdexcept>

#include "netpen/control/load.hpp"
#include "netpen/core/angles.hpp"
#include "netpen/core/frames.hpp"
#include "netpen/estimation/ekf.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/csv.hpp"
#include "netpen/io/progress.hpp"
#include "netpen/mapping/localizer.hpp"
#include "netpen/mission/metrics.hpp"
#include "netpen/mission/report.hpp"
#include "netpen/mission/sim_environment.hpp"
#include "netpen/model/thruster_allocation.hpp"
#include "netpen/planning/mission.hpp"
#include "netpen/sim/disturbances.hpp"
#include "netpen/sim/ocean_current.hpp"
#include "netpen/sim/plant.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/nav_sensors.hpp"
#include "netpen/vision/tag_detector.hpp"

namespace netpen::mission {

void write_summary(const std::filesystem::path& path, const nlohmann::json& summary) {
  io::write_file_atomic(path, summary.dump(2) + "\n");
}

namespace {

using Clock = std::chrono::steady_clock;

// The process's CPU time (every thread, so OpenCV's workers count too). On a shared machine it
// measures the stack's own cost, where wall time also counts whatever else the cores are doing.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Time spent per component, for the report only. A CPU-time clock is a system call (about 4 us
// on these virtual machines, against 50 ns for the vDSO steady clock), so reading it around every
// 1 kHz plant step and 200 Hz IMU sample cost more than the EKF it measured. Only the per-frame
// components (render, detect, localize: about 1 ms each at 20 Hz) and the one-off set-up (world,
// renderer tables, onboard stack, output files) read the CPU clock; the fine
// ones record wall time only, and their CPU share is in `rest_cpu`, the process CPU time not
// spent in a CPU-timed component.
enum class Component { kSetup, kSensors, kEkf, kRender, kDetect, kLocalize, kMission, kControl, kPlant, kCount };

class ComponentTimer {
 public:
  class Scope {
   public:
    Scope(ComponentTimer& t, Component c) : t_(t), c_(c), start_(Clock::now()) {
      if (with_cpu(c_)) cpu_start_ = process_cpu_s();
    }
    ~Scope() {
      Totals& tot = t_.totals_[static_cast<std::size_t>(c_)];
      tot.wall_s += std::chrono::duration<double>(Clock::now() - start_).count();
      if (with_cpu(c_)) tot.cpu_s += process_cpu_s() - cpu_start_;
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    ComponentTimer& t_;
    Component c_;
    Clock::time_point start_;
    double cpu_start_ = 0.0;
  };

  // A span that no scope can enclose (the set-up declares the objects the loop uses).
  void add(Component c, double wall_s, double cpu_s) {
    Totals& tot = totals_[static_cast<std::size_t>(c)];
    tot.wall_s += wall_s;
    tot.cpu_s += cpu_s;
  }

  static bool with_cpu(Component c) {
    return c == Component::kSetup || c == Component::kRender || c == Component::kDetect || c == Component::kLocalize;
  }
  static const char* name(Component c) {
    static constexpr const char* kNames[] = {"setup",    "sensors", "ekf",     "render", "detect",
                                             "localize", "mission", "control", "plant"};
    return kNames[static_cast<std::size_t>(c)];
  }

  nlohmann::json to_json(double sim_time_s, double process_cpu_total_s) const {
    nlohmann::json j = nlohmann::json::object();
    const double per = sim_time_s > 0 ? 1e3 / sim_time_s : 0.0;
    double timed_cpu_s = 0.0;
    for (std::size_t i = 0; i < totals_.size(); ++i) {
      const auto c = static_cast<Component>(i);
      const Totals& v = totals_[i];
      nlohmann::json& e = j[name(c)];
      e = {{"wall_s", v.wall_s}, {"ms_per_sim_s", per * v.wall_s}};
      if (with_cpu(c)) {
        e["cpu_s"] = v.cpu_s;
        e["cpu_ms_per_sim_s"] = per * v.cpu_s;
        timed_cpu_s += v.cpu_s;
      }
    }
    const double rest_s = process_cpu_total_s - timed_cpu_s;
    j["rest_cpu"] = {{"cpu_s", rest_s}, {"cpu_ms_per_sim_s", per * rest_s}};
    return j;
  }

 private:
  struct Totals {
    double wall_s = 0.0, cpu_s = 0.0;
  };
  std::array<Totals, static_cast<std::size_t>(Component::kCount)> totals_{};
};

struct PendingFrame {
  Time delivery = 0;
  DetectionFrame frame;
  Pose3 T_W_B_true_at_capture;  // evaluation only: never passed to the onboard stack
};

NavState nav_from_truth(const sim::TruthState& truth, const Eigen::Vector4d& sigma, std::mt19937_64& rng) {
  NavState s;
  s.stamp = truth.stamp;
  s.valid = true;
  s.p_WB_m = truth.p_WB_m;
  s.q_WB = truth.q_WB;
  s.v_B_m_s = truth.v_B_m_s;
  s.w_B_rad_s = truth.w_B_rad_s;
  if (sigma.maxCoeff() > 0.0) {
    std::normal_distribution<double> n(0.0, 1.0);
    for (int i = 0; i < 3; ++i) s.p_WB_m(i) += sigma(0) * n(rng);
    s.q_WB = s.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(sigma(1) * n(rng), Eigen::Vector3d::UnitZ()));
    for (int i = 0; i < 3; ++i) s.v_B_m_s(i) += sigma(2) * n(rng);
    s.w_B_rad_s.z() += sigma(3) * n(rng);
  }
  s.covariance = Eigen::Matrix<double, 12, 12>::Identity() * 1e-6;
  return s;
}

void write_tum_line(std::FILE* f, double t_s, const Pose3& T_ned_frd) {
  const Pose3 T = body_pose_ned_to_enu(T_ned_frd);
  const Eigen::Quaterniond q(T.linear());
  // std::to_chars(fixed, p) is printf's %.pf, byte for byte, without printf's per-call parsing.
  char line[256];
  char* out = line;
  const std::array<double, 8> v{t_s, T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(),
                                q.w()};
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) *out++ = ' ';
    out = std::to_chars(out, line + sizeof line - 2, v[i], std::chars_format::fixed, i < 4 ? 6 : 9).ptr;
  }
  *out++ = '\n';
  std::fwrite(line, 1, static_cast<std::size_t>(out - line), f);
}

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

FilePtr open_or_throw(const std::filesystem::path& p) {
  FilePtr f(std::fopen(p.c_str(), "w"));
  if (!f) throw std::runtime_error(p.string() + ": cannot write");
  return f;
}

bool in_dropout(const EvaluationOptions& e, Time capture) {
  const double t = to_seconds(capture);
  for (const auto& [start, dur] : e.detection_dropouts_s) {
    if (t >= start && t < start + dur) return true;
  }
  return false;
}

}  // namespace

RunResult run_mission(const Scenario& sc, const mapping::TagMap& map, const RunOptions& opt) {
  const std::uint64_t seed = opt.seed.value_or(sc.seed);
  const double duration_s = opt.duration_s.value_or(sc.duration_s);
  const std::filesystem::path controller_path = opt.controller_path.empty() ? sc.onboard.controller_path : opt.controller_path;
  const auto wall_start = Clock::now();
  const double cpu_start_s = process_cpu_s();

  // ---------------- simulator (truth) ----------------
  SimEnvironment env(sc, seed);
  sim::Plant& plant = env.plant;
  const vision::CameraModel& camera = env.camera;
  const sim::CameraSimParams& camera_params = env.camera_params;
  std::mt19937_64 truth_noise_rng(derive_seed(seed, SeedStream::kTruthNoise));

  // ---------------- onboard stack ----------------
  vision::TagDetector detector(sc.onboard.detector);
  mapping::Localizer localizer(map, sc.onboard.cameras, sc.onboard.localizer);
  estimation::Ekf ekf(sc.onboard.ekf);
  planning::Mission fsm(planning::NetBoundary::from_net_spec(sc.onboard.net), sc.onboard.mission, sc.onboard.tank);
  const model::ThrustAllocator allocator(sc.onboard.vehicle.geometry, sc.onboard.vehicle.t200, sc.onboard.vehicle.allocation);
  std::unique_ptr<control::Controller> controller =
      control::load_controller(controller_path, control::WrenchLimiter::from_allocator(allocator));
  sim::RateGate control_gate(sc.onboard.stack.control_hz);
  const double control_dt_s = 1.0 / sc.onboard.stack.control_hz;

  // ---------------- outputs ----------------
  const bool write = !opt.out_dir.empty();
  std::unique_ptr<io::CsvWriter> log;
  FilePtr truth_tum, est_tum;
  if (write) {
    std::filesystem::create_directories(opt.out_dir);
    log = std::make_unique<io::CsvWriter>(
        opt.out_dir / "log.csv",
        std::vector<std::string>{"t_s",       "fsm_state", "x_m",       "y_m",        "z_m",        "yaw_rad",
                                 "x_est_m",   "y_est_m",   "z_est_m",   "yaw_est_rad", "x_ref_m",    "y_ref_m",
                                 "z_ref_m",   "yaw_ref_rad", "err_x_m", "err_y_m",    "err_z_m",    "err_yaw_rad",
                                 "measured",  "tau_x_n",   "tau_y_n",   "tau_z_n",    "tau_n_nm",   "cmd1",
                                 "cmd2",      "cmd3",      "cmd4",      "cmd5",       "cmd6",       "thrust1_n",
                                 "thrust2_n", "thrust3_n", "thrust4_n", "thrust5_n",  "thrust6_n",  "power_w",
                                 "pos_cov_trace_m2", "current_n_m_s", "current_e_m_s", "tags_in_view", "net_distance_m"});
    truth_tum = open_or_throw(opt.out_dir / "truth.tum");
    est_tum = open_or_throw(opt.out_dir / "estimate.tum");
    std::fprintf(truth_tum.get(), "# t x y z qx qy qz qw  (ENU map frame, FLU base_link; netpen truth)\n");
    std::fprintf(est_tum.get(), "# t x y z qx qy qz qw  (ENU map frame, FLU base_link; netpen EKF estimate)\n");
  }

  // ---------------- metrics ----------------
  ErrorStats err_x, err_z, err_yaw, err_y;
  ErrorStats loc_pos, loc_yaw, loc_vel, frame_pos, frame_yaw;
  EffortMeter effort;
  double min_net_distance_m = std::numeric_limits<double>::infinity();
  long frames = 0, frames_with_detections = 0, frames_dropped = 0, tags_detected = 0;
  long contact_steps = 0;
  std::map<std::string, long> contacts_by_surface;
  double inspected_m = 0.0;
  double saturation_ema = 0.0;
  int tags_in_view = 0;
  Time last_pose_stamp = -1;
  ComponentTimer timer;
  RunResult result;

  ThrusterCommands commands{};
  control::ControlOutput last_control;
  std::deque<PendingFrame> pending;
  planning::MissionOutput mission_out;

  const Time dt_plant = from_seconds(plant.dt_s());
  const Time t_end = from_seconds(duration_s);
  std::unique_ptr<io::ProgressBar> progress;
  if (opt.show_progress) progress = std::make_unique<io::ProgressBar>("netpen run " + sc.name, duration_s);

  timer.add(Component::kSetup, std::chrono::duration<double>(Clock::now() - wall_start).count(),
            process_cpu_s() - cpu_start_s);
  Time t = 0;
  for (; t < t_end; t += dt_plant) {
    if (opt.stop_requested && opt.stop_requested->load()) {
      result.interrupted = true;
      break;
    }
    const sim::TruthState& truth = plant.state();

    // --- navigation sensors -> EKF ---
    // Polling (the simulated sensors) and fusing (the EKF) are timed apart, so neither includes
    // the other.
    {
      std::optional<ImuSample> imu;
      std::optional<DepthSample> depth;
      std::optional<DvlSample> dvl;
      {
        ComponentTimer::Scope s(timer, Component::kSensors);
        imu = env.imu.poll(truth);
        depth = env.depth.poll(truth);
        if (sc.sim.sensors.dvl.enabled) dvl = env.dvl.poll(truth);
      }
      if (imu || depth || dvl) {
        ComponentTimer::Scope e(timer, Component::kEkf);
        if (imu) {
          ekf.add_imu(*imu);
          localizer.set_gravity_hint(imu->accel_m_s2);
        }
        if (depth) ekf.add_depth(*depth);
        if (dvl) ekf.add_dvl(*dvl);
      }
    }

    // --- camera: render and detect at capture, deliver later ---
    if (env.camera_gate.due(t)) {
      const Pose3 T_W_B = truth.T_W_B();
      ImageU8 image;
      {
        ComponentTimer::Scope s(timer, Component::kRender);
        image = env.render(static_cast<std::uint64_t>(frames));
      }
      PendingFrame p;
      p.frame.capture_stamp = t;
      p.frame.delivery_stamp = t + camera_params.delivery_delay();
      p.delivery = p.frame.delivery_stamp;
      {
        ComponentTimer::Scope s(timer, Component::kDetect);
        // A stream: ROI tracking when the scenario's detector enables it.
        p.frame.tags = detector.track(image, &camera);
      }
      p.T_W_B_true_at_capture = T_W_B;
      ++frames;
      if (in_dropout(sc.evaluation, t)) {
        p.frame.tags.clear();
        ++frames_dropped;
      }
      if (!p.frame.tags.empty()) ++frames_with_detections;
      tags_detected += static_cast<long>(p.frame.tags.size());
      tags_in_view = static_cast<int>(p.frame.tags.size());
      pending.push_back(std::move(p));
    }
    while (!pending.empty() && pending.front().delivery <= t) {
      PendingFrame p = std::move(pending.front());
      pending.pop_front();
      std::optional<RigPoseMeasurement> pose;
      {
        ComponentTimer::Scope s(timer, Component::kLocalize);
        pose = localizer.localize(p.frame);
      }
      if (pose) {
        {
          ComponentTimer::Scope s(timer, Component::kEkf);
          ekf.add_rig_pose(*pose);
        }
        last_pose_stamp = pose->capture_stamp;
        frame_pos.add((pose->T_map_rig.translation() - p.T_W_B_true_at_capture.translation()).norm());
        frame_yaw.add(angle_diff(yaw_from_rotation(pose->T_map_rig.linear()),
                                 yaw_from_rotation(p.T_W_B_true_at_capture.linear())));
      }
    }

    // --- mission + control at the control rate ---
    if (control_gate.due(t)) {
      NavState nav;
      {
        ComponentTimer::Scope s(timer, Component::kEkf);
        nav = ekf.initialized() ? ekf.state() : NavState{};
      }
      if (opt.truth_state_feedback) nav = nav_from_truth(truth, opt.truth_noise_sigma, truth_noise_rng);
      planning::MissionInput in;
      in.now = t;
      in.nav = nav;
      in.last_pose_stamp = opt.truth_state_feedback ? t : last_pose_stamp;
      in.thruster_saturation_fraction = saturation_ema;
      {
        ComponentTimer::Scope s(timer, Component::kMission);
        mission_out = fsm.step(in);
      }
      Wrench4 tau = Wrench4::Zero();
      {
        ComponentTimer::Scope s(timer, Component::kControl);
        if (mission_out.reference_valid && nav.valid) {
          last_control = controller->compute(nav, mission_out.reference, control_dt_s);
          tau = last_control.tau_B;
        } else {
          controller->reset();
          last_control = {};
        }
        commands = allocator.allocate(tau);
      }
      bool any_saturated = false;
      for (double c : commands) any_saturated = any_saturated || std::abs(c) >= kThrusterSaturationLevel;
      const double alpha = control_dt_s / 1.0;  // ~1 s memory for the FSM's saturation guard
      saturation_ema += alpha * ((any_saturated ? 1.0 : 0.0) - saturation_ema);

      // Metrics (truth vs reference; estimate vs truth).
      const Vector4d eta_true = truth.eta();
      const Vector4d eta_est = nav.valid ? nav.eta() : Vector4d::Constant(std::nan(""));
      const Vector4d eta_ref = mission_out.reference.eta_d;
      PathFrameError pe = path_frame_error(eta_true, eta_ref);
      if (!mission_out.reference_valid) pe = {std::nan(""), std::nan(""), std::nan(""), std::nan("")};
      const planning::MissionState st = mission_out.state;
      const bool measured = mission_out.reference_valid &&
                            (st == planning::MissionState::kFollowNet ||
                             (sc.evaluation.include_turns_in_metrics && st == planning::MissionState::kTurnCorner));
      if (measured) {
        err_x.add(pe.x_m);
        err_y.add(pe.y_m);
        err_z.add(pe.z_m);
        err_yaw.add(pe.yaw_rad);
        inspected_m = std::max(inspected_m, mission_out.segment.along_track_m);
      }
      if (nav.valid && !opt.truth_state_feedback) {
        loc_pos.add((nav.p_WB_m - truth.p_WB_m).norm());
        loc_yaw.add(angle_diff(eta_est(3), eta_true(3)));
        loc_vel.add((nav.v_B_m_s - truth.v_B_m_s).norm());
      }
      const double net_d = sim::distance_to_net_m(sc.sim.world, truth.p_WB_m);
      min_net_distance_m = std::min(min_net_distance_m, net_d);
      const auto contacts = sim::detect_contacts(sc.sim.world, truth.T_W_B());
      if (!contacts.empty()) {
        ++contact_steps;
        for (const auto& c : contacts) ++contacts_by_surface[sim::to_string(c.surface)];
      }
      std::array<double, kThrusterCount> thrust{};
      for (int i = 0; i < kThrusterCount; ++i) thrust[i] = plant.thrust_N()[i];
      const double power = plant.electrical_power_W();
      effort.add(commands, thrust, power, control_dt_s);
      if (mission_out.transition) {
        const auto& tr = *mission_out.transition;
        result.summary["fsm_transitions"].push_back(
            {{"t_s", to_seconds(tr.stamp)}, {"from", planning::to_string(tr.from)}, {"to", planning::to_string(tr.to)},
             {"reason", tr.reason}});
      }

      LogSample ls;
      ls.t_s = to_seconds(t);
      ls.eta_true = eta_true;
      ls.eta_est = eta_est;
      ls.eta_ref = eta_ref;
      ls.err_x_m = pe.x_m;
      ls.err_y_m = pe.y_m;
      ls.err_z_m = pe.z_m;
      ls.err_yaw_rad = pe.yaw_rad;
      ls.measured = measured;
      ls.fsm_state = static_cast<int>(st);
      ls.commands = commands;
      if (nav.valid) {
        ls.pos_err_W_m = nav.p_WB_m - truth.p_WB_m;
        ls.vel_err_B_m_s = nav.v_B_m_s - truth.v_B_m_s;
        ls.pos_cov_W_m2 = nav.covariance.block<3, 3>(0, 0);
      }
      result.samples.push_back(ls);

      if (write) {
        const Eigen::Vector3d vc = env.current.velocity_W_m_s();
        const double cov = nav.valid ? nav.covariance.block<3, 3>(0, 0).trace() : std::nan("");
        log->write_row({ls.t_s, static_cast<double>(ls.fsm_state), eta_true(0), eta_true(1), eta_true(2), eta_true(3),
                        eta_est(0), eta_est(1), eta_est(2), eta_est(3), eta_ref(0), eta_ref(1), eta_ref(2), eta_ref(3),
                        pe.x_m, pe.y_m, pe.z_m, pe.yaw_rad, measured ? 1.0 : 0.0, tau(0), tau(1), tau(2), tau(3),
                        commands[0], commands[1], commands[2], commands[3], commands[4], commands[5], thrust[0],
                        thrust[1], thrust[2], thrust[3], thrust[4], thrust[5], power, cov, vc.x(), vc.y(),
                        static_cast<double>(tags_in_view), net_d});
        write_tum_line(truth_tum.get(), ls.t_s, truth.T_W_B());
        if (nav.valid) write_tum_line(est_tum.get(), ls.t_s, make_pose(nav.q_WB, nav.p_WB_m));
      }
      if (fsm.finished()) {
        t += dt_plant;
        break;
      }
    }

    // --- plant ---
    {
      ComponentTimer::Scope s(timer, Component::kPlant);
      env.step(commands, opt.extra_current_W_m_s.value_or(Eigen::Vector3d::Zero()));
    }
    if (progress && (t % from_seconds(0.5)) == 0) progress->update(to_seconds(t));
  }
  if (progress) progress->finish();
  if (log) log->flush();

  const double sim_time_s = to_seconds(t);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const double cpu_s = process_cpu_s() - cpu_start_s;

  // ---------------- summary ----------------
  nlohmann::json& s = result.summary;
  s["scenario"] = sc.name;
  s["controller"] = controller->name();
  s["controller_file"] = controller_path.filename().string();
  s["seed"] = seed;
  s["state_source"] = opt.truth_state_feedback ? "truth" : "estimate";
  s["map_source"] = opt.map_is_truth ? "truth" : "built";
  s["interrupted"] = result.interrupted;
  s["mae_x_m"] = err_x.mae();
  s["mae_z_m"] = err_z.mae();
  s["mae_yaw_rad"] = err_yaw.mae();
  s["errors"] = {
      {"x_m", {{"mae", err_x.mae()}, {"rmse", err_x.rmse()}, {"max", err_x.max_abs()}}},
      {"y_along_track_m", {{"mae", err_y.mae()}, {"rmse", err_y.rmse()}, {"max", err_y.max_abs()}}},
      {"z_m", {{"mae", err_z.mae()}, {"rmse", err_z.rmse()}, {"max", err_z.max_abs()}}},
      {"yaw_rad", {{"mae", err_yaw.mae()}, {"rmse", err_yaw.rmse()}, {"max", err_yaw.max_abs()}}},
      {"samples", err_x.count()}};
  s["localization_rmse_m"] = loc_pos.rmse();
  s["localization_yaw_rmse_rad"] = loc_yaw.rmse();
  s["localization_velocity_rmse_m_s"] = loc_vel.rmse();
  s["localizer_frame_rmse_m"] = frame_pos.rmse();
  s["localizer_frame_yaw_rmse_rad"] = frame_yaw.rmse();
  s["min_net_distance_m"] = std::isfinite(min_net_distance_m) ? min_net_distance_m : -1.0;
  s["fsm_final_state"] = planning::to_string(fsm.state());
  s["sim_time_s"] = sim_time_s;
  s["frames"] = frames;
  s["frames_with_detections"] = frames_with_detections;
  s["frames_dropped_by_scenario"] = frames_dropped;
  s["tags_detected"] = tags_detected;
  s["inspected_m"] = inspected_m;
  s["effort"] = {{"rms_thrust_n", effort.rms_thrust_N()},
                 {"energy_wh", effort.energy_Wh()},
                 {"energy_wh_per_m", inspected_m > 0 ? effort.energy_Wh() / inspected_m : 0.0},
                 {"chatter_per_s", effort.chatter_per_s()},
                 {"thruster_saturation_fraction", effort.saturated_fraction()},
                 {"controller_saturated_time_s", controller->stats().saturated_time_s}};
  s["contacts"] = {{"steps", contact_steps}, {"by_surface", contacts_by_surface}};
  const auto& ls = localizer.stats();
  s["localizer"] = {{"frames", ls.frames},
                    {"frames_localized", ls.frames_localized},
                    {"frames_without_known_tags", ls.frames_without_known_tags},
                    {"frames_failed", ls.frames_failed},
                    {"tags_unknown", ls.tags_unknown},
                    {"tags_rejected", ls.tags_rejected},
                    {"tags_used", ls.tags_used}};
  const auto& es = ekf.stats();
  nlohmann::json ekf_json = nlohmann::json::object();
  for (int i = 0; i < estimation::kSensorCount; ++i) {
    const auto sensor = static_cast<estimation::Sensor>(i);
    const auto& ss = es.of(sensor);
    ekf_json[estimation::sensor_name(sensor)] = {
        {"received", ss.received},           {"accepted", ss.accepted},
        {"rejected_outlier", ss.rejected_outlier}, {"rejected_non_finite", ss.rejected_non_finite},
        {"rejected_invalid", ss.rejected_invalid}, {"too_old", ss.too_old},
        {"before_init", ss.before_init},     {"delayed", ss.delayed}};
  }
  ekf_json["resets"] = es.resets;
  ekf_json["initializations"] = es.initializations;
  ekf_json["rollbacks"] = es.rollbacks;
  s["ekf"] = ekf_json;
  if (!s.contains("fsm_transitions")) s["fsm_transitions"] = nlohmann::json::array();
  s["timing"] = {{"wall_time_s", wall_s},
                 {"realtime_factor", wall_s > 0 ? sim_time_s / wall_s : 0.0},
                 {"cpu_time_s", cpu_s},
                 {"realtime_factor_cpu", cpu_s > 0 ? sim_time_s / cpu_s : 0.0},
                 {"components", timer.to_json(sim_time_s, cpu_s)}};
  // The contract's top-level names for the timing figures live inside `timing` so that the rest of
  // the summary stays byte-identical for a given seed.

  if (write) {
    write_summary(opt.out_dir / "summary.json", s);
    if (opt.write_plots && !result.interrupted) {
      RunPlotInputs in{sc, fsm.offset_path(), result.samples};
      write_run_plots(opt.out_dir / "plots", in);
    }
  }
  return result;
}

}  // namespace netpen::mission
