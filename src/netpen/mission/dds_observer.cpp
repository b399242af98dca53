#include "netpen/mission/dds_observer.hpp"

#include <thread>

#include "netpen/mission/mcap_observer.hpp"

namespace netpen::mission {

DdsRunObserver::DdsRunObserver(const rosbridge::Ros2Options& options, const onboard::OnboardProfile& profile,
                               const mapping::TagMap& map, const onboard::NavigationStack& stack)
    : options_(options), stack_(stack) {
  rosbridge::validate(options_);
  participant_ = std::make_unique<dds::Participant>(options_.participant);
  sink_ = std::make_unique<rosbridge::DdsTopicSink>(*participant_);
  log_ = std::make_unique<rosbridge::RosRunLog>(
      rosbridge::McapScene{rosbridge::installation_frames(profile.installation), &profile.net, &map, profile.cameras},
      options_.topics, *sink_);
  log_->write_static(0);
}

void DdsRunObserver::on_frame(const FrameEvent& e) {
  log_->count_detections(e.frame);
  if (e.image) log_->write_image(*e.image);
  if (e.pose) log_->write_localizer_pose(*e.pose);
}

void DdsRunObserver::on_control(const ControlEvent& e) {
  NavState truth = truth_nav_state(e.truth);
  truth.stamp = e.step.stamp;
  log_->write_truth(truth);
  log_->write_step(e.step, stack_);
  if (options_.pace <= 0) return;
  // Real-time pacing: this step's simulated time is due at wall0 + (t - t0) / pace.
  const auto now = std::chrono::steady_clock::now();
  if (!paced_) {
    paced_ = true;
    t0_ = e.step.stamp;
    wall0_ = now;
    return;
  }
  const auto due = wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(to_seconds(e.step.stamp - t0_) / options_.pace));
  if (due > now) std::this_thread::sleep_until(due);
}

void DdsRunObserver::on_end(Time t, bool /*interrupted*/) {
  log_->write_diagnostics(t, &stack_);
  sink_->wait_for_acks(std::chrono::milliseconds(static_cast<long long>(options_.linger_s * 1000.0)));
}

}  // namespace netpen::mission
