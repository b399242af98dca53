#include "netpen/mission/mcap_observer.hpp"

namespace netpen::mission {

NavState truth_nav_state(const sim::TruthState& truth) {
  NavState s;
  s.stamp = truth.stamp;
  s.valid = true;
  s.p_WB_m = truth.p_WB_m;
  s.q_WB = truth.q_WB;
  s.v_B_m_s = truth.v_B_m_s;
  s.w_B_rad_s = truth.w_B_rad_s;
  s.covariance.setZero();
  return s;
}

McapRunObserver::McapRunObserver(const std::filesystem::path& path, const onboard::OnboardProfile& profile,
                                 const mapping::TagMap& map, const onboard::NavigationStack& stack,
                                 const rosbridge::McapLogOptions& options)
    : stack_(stack),
      log_(path,
           rosbridge::McapScene{rosbridge::installation_frames(profile.installation), &profile.net, &map, profile.cameras},
           options) {
  log_.write_static(0);
}

void McapRunObserver::on_frame(const FrameEvent& e) {
  log_.count_detections(e.frame);
  if (e.image) log_.write_image(*e.image);
  if (e.pose) log_.write_localizer_pose(*e.pose);
}

void McapRunObserver::on_event(Time t, const std::string& text) { log_.write_event(t, text); }

void McapRunObserver::on_control(const ControlEvent& e) {
  NavState truth = truth_nav_state(e.truth);
  truth.stamp = e.step.stamp;
  log_.write_truth(truth);
  log_.write_step(e.step, stack_);
}

void McapRunObserver::on_end(Time t, bool /*interrupted*/) {
  log_.write_diagnostics(t, &stack_);
  log_.close();
}

}  // namespace netpen::mission
