#include "netpen/onboard/step_log.hpp"

#include <array>
#include <charconv>

namespace netpen::onboard {
namespace {

void put(std::string& out, double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), r.ptr);
  out.push_back(',');
}

void put(std::string& out, long long v) {
  std::array<char, 24> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), r.ptr);
  out.push_back(',');
}

}  // namespace

const std::string& control_step_csv_header() {
  static const std::string h =
      "t_ns,fsm_state,reference_valid,nav_valid,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,u_m_s,v_m_s,w_m_s,r_rad_s,"
      "pos_cov_trace_m2,x_ref_m,y_ref_m,z_ref_m,yaw_ref_rad,tau_x_n,tau_y_n,tau_z_n,tau_n_nm,cmd1,cmd2,cmd3,cmd4,"
      "cmd5,cmd6,saturation_fraction,last_pose_ns\n";
  return h;
}

void append_control_step_csv(std::string& out, const ControlStep& s) {
  put(out, static_cast<long long>(s.stamp));
  put(out, static_cast<long long>(s.mission.state));
  put(out, static_cast<long long>(s.mission.reference_valid));
  put(out, static_cast<long long>(s.nav.valid));
  const Eigen::Vector3d rpy = rpy_from_rotation(s.nav.q_WB.toRotationMatrix());
  for (int i = 0; i < 3; ++i) put(out, s.nav.p_WB_m(i));
  for (int i = 0; i < 3; ++i) put(out, rpy(i));
  const Vector4d nu = s.nav.nu();
  for (int i = 0; i < 4; ++i) put(out, nu(i));
  put(out, s.nav.covariance.block<3, 3>(0, 0).trace());
  for (int i = 0; i < 4; ++i) put(out, s.mission.reference.eta_d(i));
  for (int i = 0; i < 4; ++i) put(out, s.tau_B(i));
  for (double c : s.commands) put(out, c);
  put(out, s.saturation_fraction);
  put(out, static_cast<long long>(s.last_pose_stamp));
  out.back() = '\n';
}

void add_stack_counters(const NavigationStack& stack, nlohmann::json& s) {
  const Navigator& nav = stack.navigator();
  const auto& ls = stack.front_end().localizer().stats();
  s["localizer"] = {{"frames", ls.frames},
                    {"frames_localized", ls.frames_localized},
                    {"frames_without_known_tags", ls.frames_without_known_tags},
                    {"frames_failed", ls.frames_failed},
                    {"tags_unknown", ls.tags_unknown},
                    {"tags_rejected", ls.tags_rejected},
                    {"tags_used", ls.tags_used}};
  const auto& es = nav.ekf().stats();
  nlohmann::json ekf = nlohmann::json::object();
  for (int i = 0; i < estimation::kSensorCount; ++i) {
    const auto sensor = static_cast<estimation::Sensor>(i);
    const auto& ss = es.of(sensor);
    ekf[estimation::sensor_name(sensor)] = {{"received", ss.received},
                                            {"accepted", ss.accepted},
                                            {"rejected_outlier", ss.rejected_outlier},
                                            {"rejected_non_finite", ss.rejected_non_finite},
                                            {"rejected_invalid", ss.rejected_invalid},
                                            {"too_old", ss.too_old},
                                            {"before_init", ss.before_init},
                                            {"delayed", ss.delayed}};
  }
  ekf["resets"] = es.resets;
  ekf["pose_resets"] = es.pose_resets;
  ekf["last_pose_reset_s"] = es.last_pose_reset_stamp >= 0 ? nlohmann::json(to_seconds(es.last_pose_reset_stamp))
                                                           : nlohmann::json(nullptr);
  ekf["initializations"] = es.initializations;
  ekf["rollbacks"] = es.rollbacks;
  s["ekf"] = ekf;
  const auto& ns = nav.stats();
  s["stack"] = {{"poses_queued", ns.poses_queued},
                {"poses_delivered", ns.poses_delivered},
                {"poses_dropped_queue_full", ns.poses_dropped_queue_full},
                {"poses_out_of_order", ns.poses_out_of_order},
                {"control_steps", ns.control_steps},
                {"controller_resets", ns.controller_resets}};
  nlohmann::json failed = nlohmann::json::array();
  for (int i = 0; i < kThrusterCount; ++i) {
    if (nav.thruster_health().failed()[static_cast<std::size_t>(i)]) failed.push_back(i + 1);
  }
  s["health"] = {{"frames_frozen", stack.front_end().frames_frozen()},
                 {"depth_rejected_stuck", ns.depth_rejected_stuck},
                 {"imu_timeouts", ns.imu_timeouts},
                 {"esc_samples", ns.esc_samples},
                 {"thrusters_failed", failed},
                 {"blind_holds", ns.blind_holds},
                 {"blind_hold_s", static_cast<double>(ns.blind_hold_steps) / nav.params().control_hz}};
  s["fsm_final_state"] = planning::to_string(nav.mission().state());
}

}  // namespace netpen::onboard
