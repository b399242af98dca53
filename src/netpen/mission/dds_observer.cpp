#include "netpen/mission/dds_observer.hpp"

#include <thread>

#include "netpen/mission/mcap_observer.hpp"

namespace netpen::mission {

DdsRunObserver::DdsRunObserver(const rosbridge::Ros2Options& options, const onboard::OnboardProfile& profile,
                               const mapping::TagMap& map, const onboard::NavigationStack& stack)
    : pace_(options.pace),
      stack_(stack),
      dds_(options, rosbridge::McapScene{rosbridge::installation_frames(profile.installation), &profile.net, &map,
                                         profile.cameras}) {
  dds_.log().write_static(0);
}

void DdsRunObserver::on_frame(const FrameEvent& e) {
  dds_.log().count_detections(e.frame);
  if (e.image) dds_.log().write_image(*e.image);
  if (e.pose) dds_.log().write_localizer_pose(*e.pose);
}

void DdsRunObserver::on_control(const ControlEvent& e) {
  NavState truth = truth_nav_state(e.truth);
  truth.stamp = e.step.stamp;
  dds_.log().write_clock(e.step.stamp);
  dds_.log().write_truth(truth);
  dds_.log().write_step(e.step, stack_);
  if (pace_ <= 0) return;
  // Real-time pacing: this step's simulated time is due at wall0 + (t - t0) / pace.
  const auto now = std::chrono::steady_clock::now();
  if (!paced_) {
    paced_ = true;
    t0_ = e.step.stamp;
    wall0_ = now;
    return;
  }
  const auto due = wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(to_seconds(e.step.stamp - t0_) / pace_));
  if (due > now) std::this_thread::sleep_until(due);
}

void DdsRunObserver::on_end(Time t, bool /*interrupted*/) {
  dds_.log().write_diagnostics(t, &stack_);
  dds_.finish();
}

}  // namespace netpen::mission
