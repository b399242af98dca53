#include "netpen/mission/sil_runner.hpp"

#include <sched.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <array>
#include <deque>
#include <future>
#include <random>
#include <stdexcept>
#include <thread>

#include "netpen/findings/output.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/mission/dds_observer.hpp"
#include "netpen/mission/fault_report.hpp"
#include "netpen/mission/inspection_eval.hpp"
#include "netpen/mission/mcap_observer.hpp"
#include "netpen/mission/report.hpp"
#include "netpen/mission/sim_environment.hpp"
#include "netpen/onboard/navigation_stack.hpp"
#include "netpen/onboard/step_log.hpp"
#include "netpen/planning/mission.hpp"
#include "netpen/sim/autopilot/ardusub_chain.hpp"

namespace netpen::mission {

int resolved_threads(int threads) {
  if (threads > 0) return threads;
  // The cores this process may run on (taskset, a cgroup's cpuset), not the machine's: on one
  // allowed core the pipeline's hand-off only costs (about 4 % on tank-line).
  unsigned n = std::thread::hardware_concurrency();
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) n = static_cast<unsigned>(CPU_COUNT(&set));
  return n == 0 ? 1 : static_cast<int>(std::min(n, 2u));
}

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

// The calling thread's CPU time: the per-frame components' clock when the camera pipeline runs a
// second thread (the process clock would count the other thread's work in each component too).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Time spent per component, for the report only. A CPU-time clock is a system call (about 4 us
// on these virtual machines, against 50 ns for the vDSO steady clock), so reading it around every
// 1 kHz plant step and 200 Hz IMU sample cost more than the EKF it measured. Only the per-frame
// components (render, detect, localize: about 1 ms each at 20 Hz) and the one-off set-up (world,
// renderer tables, onboard stack, output files) read the CPU clock; the fine
// ones record wall time only, and their CPU share is in `rest_cpu`, the process CPU time not
// spent in a CPU-timed component.
enum class Component { kSetup, kSensors, kEkf, kRender, kDetect, kLocalize, kMission, kControl, kPlant, kInspect, kCount };

Component component_of(onboard::Stage s) {
  switch (s) {
    case onboard::Stage::kEkf: return Component::kEkf;
    case onboard::Stage::kDetect: return Component::kDetect;
    case onboard::Stage::kLocalize: return Component::kLocalize;
    case onboard::Stage::kMission: return Component::kMission;
    case onboard::Stage::kControl: return Component::kControl;
    case onboard::Stage::kInspect: return Component::kInspect;
  }
  return Component::kEkf;
}

// Times the simulator's parts with scopes and the stack's stages through onboard::StageObserver.
// Each component is entered from one thread only (detect from the pipeline's, when it runs), so the
// per-component slots need no lock; the totals are read after the loop.
class ComponentTimer final : public onboard::StageObserver {
 public:
  // per_thread: time the CPU-timed components with their thread's clock (then OpenCV's own worker
  // threads land in rest_cpu); else with the process clock.
  void set_per_thread_cpu(bool per_thread) { per_thread_ = per_thread; }
  void enter(onboard::Stage stage) override {
    const Component c = component_of(stage);
    Open& o = open_[static_cast<std::size_t>(c)];
    o.start = Clock::now();
    if (with_cpu(c)) o.cpu_start = cpu_now();
  }
  void leave(onboard::Stage stage) override {
    const Component c = component_of(stage);
    const Open& o = open_[static_cast<std::size_t>(c)];
    Totals& tot = totals_[static_cast<std::size_t>(c)];
    tot.wall_s += std::chrono::duration<double>(Clock::now() - o.start).count();
    if (with_cpu(c)) tot.cpu_s += cpu_now() - o.cpu_start;
  }

  class Scope {
   public:
    Scope(ComponentTimer& t, Component c) : t_(t), c_(c), start_(Clock::now()) {
      if (with_cpu(c_)) cpu_start_ = t_.cpu_now();
    }
    ~Scope() {
      Totals& tot = t_.totals_[static_cast<std::size_t>(c_)];
      tot.wall_s += std::chrono::duration<double>(Clock::now() - start_).count();
      if (with_cpu(c_)) tot.cpu_s += t_.cpu_now() - cpu_start_;
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    ComponentTimer& t_;
    Component c_;
    Clock::time_point start_;
    double cpu_start_ = 0.0;
  };

  double cpu_s(Component c) const { return totals_[static_cast<std::size_t>(c)].cpu_s; }

  // A span that no scope can enclose (the set-up declares the objects the loop uses).
  void add(Component c, double wall_s, double cpu_s) {
    Totals& tot = totals_[static_cast<std::size_t>(c)];
    tot.wall_s += wall_s;
    tot.cpu_s += cpu_s;
  }

  static bool with_cpu(Component c) {
    return c == Component::kSetup || c == Component::kRender || c == Component::kDetect || c == Component::kLocalize ||
           c == Component::kInspect;
  }
  static const char* name(Component c) {
    static constexpr const char* kNames[] = {"setup",    "sensors", "ekf",     "render", "detect",
                                             "localize", "mission", "control", "plant",  "inspect"};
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
  struct Open {
    Clock::time_point start;
    double cpu_start = 0.0;
  };
  double cpu_now() const { return per_thread_ ? thread_cpu_s() : process_cpu_s(); }
  bool per_thread_ = false;
  std::array<Open, static_cast<std::size_t>(Component::kCount)> open_{};
  std::array<Totals, static_cast<std::size_t>(Component::kCount)> totals_{};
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

bool in_dropout(const EvaluationOptions& e, Time capture) {
  const double t = to_seconds(capture);
  for (const auto& [start, dur] : e.detection_dropouts_s) {
    if (t >= start && t < start + dur) return true;
  }
  return false;
}

}  // namespace

Scenario with_actuation(Scenario sc, std::optional<onboard::ActuationPath> actuation, std::optional<double> control_hz) {
  if (actuation) {
    sc.onboard.stack.actuation = *actuation;
    if (*actuation == onboard::ActuationPath::kArduSubRc) sc.onboard.health.thrusters.enabled = false;
  }
  if (control_hz) {
    if (!std::isfinite(*control_hz) || !(*control_hz > 0.0) || *control_hz > sc.sim.plant.rate_hz) {
      throw std::invalid_argument("control rate " + std::to_string(*control_hz) + " Hz: must be > 0 and at most the plant's " +
                                  std::to_string(sc.sim.plant.rate_hz) + " Hz");
    }
    sc.onboard.stack.control_hz = *control_hz;
  }
  return sc;
}

RunResult run_mission(const Scenario& sc, const mapping::TagMap& map, const RunOptions& opt) {
  const std::uint64_t seed = opt.seed.value_or(sc.seed);
  const double duration_s = opt.duration_s.value_or(sc.duration_s);
  const std::filesystem::path controller_path =
      opt.controller_path.empty() ? sc.onboard.controller_path : opt.controller_path;
  const auto wall_start = Clock::now();
  const double cpu_start_s = process_cpu_s();

  // ---------------- the simulated world (truth) ----------------
  sim::OceanCurrentParams current = sc.sim.current;
  if (opt.current_mean) {
    current.mean_speed_m_s = (*opt.current_mean)[0];
    current.mean_direction_deg = (*opt.current_mean)[1];
  }
  SimEnvironment env(sc, seed, &current, opt.world_seed);
  const sim::WorldSpec& true_world = env.world.world;  // this seed's truth (never sc.sim.world)
  std::vector<sim::FaultSpec> fault_specs = sc.faults;
  fault_specs.insert(fault_specs.end(), opt.faults.begin(), opt.faults.end());
  const sim::FaultSchedule faults(std::move(fault_specs));
  faults.validate(true_world);
  const bool may_freeze = std::any_of(faults.faults().begin(), faults.faults().end(),
                                      [](const sim::FaultSpec& f) { return f.kind == sim::FaultKind::kCameraFreeze; });
  std::mt19937_64 truth_noise_rng(derive_seed(seed, SeedStream::kTruthNoise));

  // ---------------- the onboard stack (belief: the profile and the map only) ----------------
  onboard::NavigationStack stack(sc.onboard, map, onboard::make_controller(sc.onboard, controller_path));
  ComponentTimer timer;
  stack.set_stage_observer(&timer);
  for (const int n : opt.failed_thrusters) {
    if (n < 1 || n > kThrusterCount) {
      throw std::invalid_argument("--thruster-failed " + std::to_string(n) + ": thrusters are numbered 1.." +
                                  std::to_string(kThrusterCount));
    }
    stack.navigator().mark_thruster_failed(n - 1, 0, "declared by the operator");
  }

  // ---------------- observers ----------------
  const double control_dt_s = 1.0 / sc.onboard.stack.control_hz;
  const bool write = !opt.out_dir.empty();
  RunMetrics metrics(sc, control_dt_s);
  metrics.feedback_is_truth = opt.truth_state_feedback;
  FaultReport fault_report(faults, true_world);
  SampleRecorder samples;
  std::vector<std::unique_ptr<RunObserver>> writers;
  if (write) {
    // The previous run's summary goes first: a run that dies before its end must not leave it
    // beside a new partial log. summary.json present = this folder's run completed (or was
    // interrupted and says so). onboard.csv is also written whole at the end: an old one goes too.
    for (const char* name : {"summary.json", "onboard.csv"}) {
      std::error_code ec;
      std::filesystem::remove(opt.out_dir / name, ec);
      if (ec) throw std::runtime_error((opt.out_dir / name).string() + ": cannot remove: " + ec.message());
    }
    writers.push_back(std::make_unique<RunLogWriter>(opt.out_dir));
    writers.push_back(std::make_unique<OnboardLogWriter>(opt.out_dir / "onboard.csv"));
  }
  if (write && opt.record_sensors) {
    writers.push_back(std::make_unique<SensorLogRecorder>(SensorLogRecorder::Setup{
        opt.out_dir / "sensors", from_seconds(env.plant.dt_s()), sc.path, controller_path, opt.map_path,
        opt.map_path.empty() ? &map : nullptr, sc.onboard.cameras}));
  }
  if (write && opt.mcap.enabled) {
    writers.push_back(std::make_unique<McapRunObserver>(opt.out_dir / "run.mcap", sc.onboard, map, stack, opt.mcap));
  }
  if (opt.ros2.enabled) writers.push_back(std::make_unique<DdsRunObserver>(opt.ros2, sc.onboard, map, stack));
  if (opt.show_progress) writers.push_back(std::make_unique<ProgressObserver>("netpen run " + sc.name, duration_s));
  std::vector<RunObserver*> observers{&metrics, &samples, &fault_report};
  for (auto& w : writers) observers.push_back(w.get());

  // The ardusub_rc path: the stack's RC overrides through the (true) firmware's MANUAL chain.
  std::optional<sim::ArduSubParams> autopilot;
  if (sc.onboard.stack.actuation == onboard::ActuationPath::kArduSubRc) {
    autopilot = sim::load_ardusub_params(opt.autopilot);
    std::array<std::string, kThrusterCount> names;
    for (std::size_t i = 0; i < kThrusterCount; ++i) names[i] = env.world.vehicle.geometry.thrusters[i].name;
    sim::bind_outputs(*autopilot, names);
  }

  onboard::ControlStep rc_step;  // ardusub_rc: the step as observed, with the motor commands ArduSub made

  RunResult result;
  int tags_in_view = 0;
  long frame_index = 0;
  const Time dt_plant = from_seconds(env.plant.dt_s());
  const Time t_end = from_seconds(duration_s);
  ThrusterCommands commands{};  // held between control steps (zero until the first)
  std::vector<std::size_t> world_faults;  // active faults that change what the camera sees
  ImageU8 last_image;                     // for camera_freeze
  bool have_last_image = false;
  double last_depth_m = 0.0, stuck_depth_m = 0.0;  // for depth_stuck
  bool have_last_depth = false, depth_is_stuck = false;
  std::size_t health_events_seen = 0;
  const auto emit = [&](Time at, const std::string& text) {
    if (opt.print_events) std::printf("[%9.3f s] event: %s\n", to_seconds(at), text.c_str());
    for (auto* o : observers) o->on_event(at, text);
  };
  timer.add(Component::kSetup, std::chrono::duration<double>(Clock::now() - wall_start).count(),
            process_cpu_s() - cpu_start_s);

  // The camera pipeline (RunOptions::threads, docs/architecture.md): a frame's detection may run on a
  // second thread while the loop steps the plant and renders the next frame. It joins (localized with
  // the gravity hint of its capture, then the observers told) before the next detection starts and
  // before the first tick at or after its delivery, when the stack would fuse its pose: the stack sees
  // the same calls with the same inputs in the same order as on one thread, so the run is the same.
  // One thread with inspection (it reads the EKF at capture) or a sensor log (recorded in call order).
  const bool pipelined = resolved_threads(opt.threads) >= 2 && !stack.inspection() && !opt.record_sensors;
  struct PendingFrame {
    ImageFrame image;
    Eigen::Vector3d gravity_hint = Eigen::Vector3d::Zero();
    Pose3 X_WB_true = Pose3::Identity();
    bool dropped = false;
    std::future<DetectionFrame> detection;  // on the second thread; else `ready`
    DetectionFrame ready;
  };
  std::optional<PendingFrame> pending;
  std::deque<std::pair<Time, int>> delivered_tags;  // (delivery stamp, tags) of the frames joined
  const auto finish_frame = [&] {
    if (!pending) return;
    DetectionFrame frame = pending->detection.valid() ? pending->detection.get() : std::move(pending->ready);
    if (pending->dropped) frame.tags.clear();
    const std::optional<RigPoseMeasurement> pose = stack.add_detections(frame, pending->gravity_hint);
    stack.inspect(pending->image, frame);  // the net inspection (profile `inspection:`; nothing when off)
    delivered_tags.emplace_back(frame.delivery_stamp, static_cast<int>(frame.tags.size()));
    for (auto* o : observers) o->on_frame(FrameEvent{frame, pose, pending->X_WB_true, pending->dropped, &pending->image});
    pending.reset();
  };
  timer.set_per_thread_cpu(pipelined);

  Time t = 0;
  for (; t < t_end; t += dt_plant) {
    if (opt.stop_requested && opt.stop_requested->load()) {
      result.interrupted = true;
      break;
    }
    const sim::TruthState& truth = env.plant.state();
    const double ts = to_seconds(t);

    // --- injected faults: the world and the sensor streams (the stack is not told) ---
    if (!faults.empty()) {
      // [t, t + dt) in the same seconds the next step starts from: each event fires once.
      for (const sim::FaultEvent& ev : faults.events_between(ts, to_seconds(t + dt_plant))) {
        emit(t, sim::fault_event_text(faults, ev));
      }
      env.plant.set_thrust_scale(faults.thrust_scale(ts));
      std::vector<std::size_t> wf = faults.world_faults_active(ts);
      if (wf != world_faults) {
        env.set_camera_world(faults.world_at(true_world, ts));
        world_faults = std::move(wf);
      }
    }

    // --- navigation sensors -> stack ---
    std::optional<ImuSample> imu;
    std::optional<DepthSample> depth;
    std::optional<DvlSample> dvl;
    {
      ComponentTimer::Scope s(timer, Component::kSensors);
      imu = env.imu.poll(truth);
      depth = env.depth.poll(truth);
      if (env.world.sensors.dvl.enabled) dvl = env.dvl.poll(truth);
    }
    if (!faults.empty()) {
      if (imu && faults.active(sim::FaultKind::kImuDropout, ts)) imu.reset();
      if (dvl && faults.active(sim::FaultKind::kDvlLoss, ts)) dvl.reset();
      if (depth) {
        if (faults.active(sim::FaultKind::kDepthStuck, ts)) {
          // The last value before the fault, repeated with new stamps.
          if (!depth_is_stuck) stuck_depth_m = have_last_depth ? last_depth_m : depth->depth_m;
          depth_is_stuck = true;
          depth->depth_m = stuck_depth_m;
        } else {
          depth_is_stuck = false;
          last_depth_m = depth->depth_m;
          have_last_depth = true;
        }
      }
    }
    if (auto esc = env.esc.poll(t, env.plant.thrust_N(), env.plant.t200())) stack.add_esc(*esc);
    if (imu) {
      stack.add_imu(*imu);
      for (auto* o : observers) o->on_imu(*imu);
    }
    if (depth) {
      stack.add_depth(*depth);
      for (auto* o : observers) o->on_depth(*depth);
    }
    if (dvl) {
      stack.add_dvl(*dvl);
      for (auto* o : observers) o->on_dvl(*dvl);
    }

    // --- camera: rendered at capture; the front end detects and localizes, the pose waits ---
    if (env.camera_gate.due(t) && !faults.active(sim::FaultKind::kCameraLoss, ts)) {
      ImageFrame image;
      if (have_last_image && faults.active(sim::FaultKind::kCameraFreeze, ts)) {
        image.image = last_image;  // the frozen pipeline re-sends its last image
        ++frame_index;
      } else {
        ComponentTimer::Scope s(timer, Component::kRender);
        image.image = env.render(static_cast<std::uint64_t>(frame_index++));
        if (may_freeze) {
          last_image = image.image;
          have_last_image = true;
        }
      }
      // Captured at t; the stack is told the stamp the camera pipeline gives it (camera.timing).
      image.capture_stamp = env.camera_params.told_capture_stamp(t, static_cast<std::uint64_t>(frame_index - 1));
      image.delivery_stamp = t + env.camera_params.delivery_delay() + from_seconds(faults.extra_camera_latency_s(ts));
      finish_frame();  // the previous frame first: the detector's ROI tracking is a stream
      pending.emplace();
      pending->image = std::move(image);
      pending->gravity_hint = stack.navigator().gravity_hint_rig_m_s2();
      pending->X_WB_true = truth.X_WB();
      // Injected fault (scenario `evaluation:`): every detection of the frame is lost.
      pending->dropped = in_dropout(sc.evaluation, t);
      // On a second thread unless the pose queue could fill before this frame joins it.
      if (pipelined && stack.navigator().pending_poses() + 2 < static_cast<std::size_t>(sc.onboard.stack.max_pending_frames)) {
        pending->detection = std::async(std::launch::async, [&stack, im = &pending->image] { return stack.detect(*im); });
      } else {
        pending->ready = stack.detect(pending->image);
        finish_frame();
      }
    }
    // The frame in flight joins the stack before the first tick its pose could be due at.
    if (pending && pending->image.delivery_stamp <= t) finish_frame();
    while (!delivered_tags.empty() && delivered_tags.front().first <= t) {
      tags_in_view = delivered_tags.front().second;
      delivered_tags.pop_front();
    }

    // --- the stack's tick: due poses, then mission + control at the control rate ---
    const onboard::ControlStep* step = nullptr;
    if (opt.truth_state_feedback && stack.navigator().control_due(t)) {
      // Evaluation only: the true state, drawn at control instants, replaces the estimate.
      const NavState truth_nav = nav_from_truth(truth, opt.truth_noise_sigma, truth_noise_rng);
      step = stack.tick(t, &truth_nav);
    } else {
      step = stack.tick(t);
    }
    if (const auto& he = stack.navigator().health_events(); he.size() > health_events_seen) {
      for (; health_events_seen < he.size(); ++health_events_seen) {
        emit(he[health_events_seen].stamp, "onboard: " + he[health_events_seen].what);
      }
    }
    if (step && autopilot) {
      rc_step = *step;
      rc_step.commands = sim::manual_motor_commands(*autopilot, step->rc_us);
      step = &rc_step;
    }
    if (step) {
      commands = step->commands;
      const planning::MissionState st = step->mission.state;
      const bool measured = step->mission.reference_valid &&
                            (st == planning::MissionState::kFollowNet ||
                             (sc.evaluation.include_turns_in_metrics && st == planning::MissionState::kTurnCorner));
      PathFrameError pe = path_frame_error(truth.eta(), step->mission.reference.eta_d);
      if (!step->mission.reference_valid) pe = {std::nan(""), std::nan(""), std::nan(""), std::nan("")};
      const ControlEvent ev{*step, truth, env, tags_in_view, measured, pe,
                            sim::distance_to_net_m(true_world, truth.p_WB_m)};
      for (auto* o : observers) o->on_control(ev);
      if (stack.navigator().mission().finished()) {
        t += dt_plant;
        break;
      }
    }

    // --- plant ---
    {
      ComponentTimer::Scope s(timer, Component::kPlant);
      env.step(commands, opt.extra_current_W_m_s.value_or(Eigen::Vector3d::Zero()) + faults.current_W_m_s(ts));
    }
  }
  finish_frame();  // a frame still in flight at the end was captured: the stack and observers get it
  for (auto* o : observers) o->on_end(t, result.interrupted);

  const double sim_time_s = to_seconds(t);
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  const double cpu_s = process_cpu_s() - cpu_start_s;

  // ---------------- summary ----------------
  nlohmann::json& s = result.summary;
  const onboard::Navigator& nav = stack.navigator();
  s["scenario"] = sc.name;
  s["controller"] = nav.controller().name();
  s["controller_file"] = controller_path.filename().string();
  s["seed"] = seed;
  s["world_seed"] = opt.world_seed.value_or(seed);
  s["current_mean"] = {{"speed_m_s", current.mean_speed_m_s},
                       {"direction_deg", current.mean_direction_deg},
                       {"source", opt.current_mean ? "override" : "world"}};
  {
    // The honest twin's draw (sim/perturbation.hpp): which effects, and every value drawn.
    const sim::PerturbationSpec& ps = sc.sim.perturbations;
    nlohmann::json values = nlohmann::json::object();
    for (const auto& [name, v] : env.perturbation_draw.values) values[name] = v;
    s["perturbation"] = {{"enabled", ps.enabled},
                         {"selection", ps.enabled ? ps.selection.describe() : std::string("none")},
                         {"values", values}};
  }
  s["state_source"] = opt.truth_state_feedback ? "truth" : "estimate";
  s["actuation"] = autopilot ? "ardusub_rc" : "allocator";
  s["control_hz"] = sc.onboard.stack.control_hz;
  s["map_source"] = opt.map_is_truth ? "truth" : "built";
  s["interrupted"] = result.interrupted;
  metrics.summarize(s);
  s["effort"]["controller_saturated_time_s"] = nav.controller().stats().saturated_time_s;
  s["sim_time_s"] = sim_time_s;
  onboard::add_stack_counters(stack, s);
  s["outcome"] = s["fsm_final_state"];
  fault_report.summarize(s);
  s["timing"] = {{"wall_time_s", wall_s},
                 {"realtime_factor", wall_s > 0 ? sim_time_s / wall_s : 0.0},
                 {"cpu_time_s", cpu_s},
                 {"realtime_factor_cpu", cpu_s > 0 ? sim_time_s / cpu_s : 0.0},
                 {"components", timer.to_json(sim_time_s, cpu_s)},
                 {"threads", pipelined ? 2 : 1}};
  // The contract's top-level names for the timing figures live inside `timing` so that the rest of
  // the summary stays byte-identical for a given seed.
  if (const onboard::InspectionStage* insp = stack.inspection()) {
    // The net inspection (profile `inspection:`): its onboard outputs, and (sim side) their
    // evaluation against the world's damage truth, in the world's own net frame.
    nlohmann::json j = findings::inspection_summary_json(insp->mapper());
    const onboard::InspectionCounters& ic = insp->counters();
    const inspect::InspectStats& is = insp->inspector().stats();
    j["frames_offered"] = ic.frames;
    j["frames_without_state"] = ic.frames_without_state;
    j["frames_inspected"] = ic.frames_inspected;
    j["frames_resolved"] = is.frames_resolved;
    j["frames_rejected"] = is.frames_rejected;
    j["hints_from_range"] = ic.hints_from_range;
    j["frames_off_net"] = ic.frames_off_net;
    j["map_tags_masked"] = ic.map_tags_masked;
    j["net_mask_fraction"] =
        ic.cells_tested > 0 ? static_cast<double>(ic.cells_masked_off_net) / static_cast<double>(ic.cells_tested) : 0.0;
    s["inspection"] = j;
    const NetFrame world_net(true_world.net.polygon_W_m, true_world.net.top_depth_m, true_world.net.bottom_depth_m);
    const InspectionEvalParams ep;
    s["inspection_eval"] = evaluate_inspection(insp->mapper(), world_net, true_world.net_damage, ep)
                               .to_json(ep, insp->mapper().coverage().band_seen_fraction());
    const double frames = static_cast<double>(std::max<std::int64_t>(1, ic.frames_inspected));
    s["timing"]["inspect_cpu_ms_per_frame"] = 1e3 * timer.cpu_s(Component::kInspect) / frames;
    if (write) findings::write_inspection_outputs(opt.out_dir, insp->mapper());
  }

  result.samples = std::move(samples.samples);
  if (write) {
    // Plots first, the summary last: the summary marks a finished folder, and a stop requested
    // while the plots are drawn is reported as an interruption.
    if (opt.write_plots && !result.interrupted) {
      RunPlotInputs in{sc, nav.mission().offset_path(), result.samples, true_world};
      write_run_plots(opt.out_dir / "plots", in);
      if (opt.stop_requested && opt.stop_requested->load()) {
        result.interrupted = true;
        s["interrupted"] = true;
      }
    }
    write_summary(opt.out_dir / "summary.json", s);
  }
  return result;
}

}  // namespace netpen::mission
