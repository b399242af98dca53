#pragma once
// DdsRunObserver: `netpen run --ros2` publishes the run over DDS while it runs (docs/dds.md): what
// run.mcap holds (rosbridge/run_log.hpp: estimate, tf, localizer poses, path, markers, diagnostics,
// wrench, thrusters, FSM state, camera images at their own rate) plus the simulated sensors' streams
// /imu/data and /pressure, the truth /netpen/truth and the run's events /netpen/events. It paces the loop to `pace` simulated seconds
// per wall second. Nothing it holds flows back into the stack.
#include <chrono>

#include "netpen/mission/observers.hpp"
#include "netpen/rosbridge/dds_sink.hpp"

namespace netpen::mission {

class DdsRunObserver final : public RunObserver {
 public:
  // Throws std::invalid_argument (options) or dds::DdsError (Cyclone refused the participant).
  DdsRunObserver(const rosbridge::Ros2Options& options, const onboard::OnboardProfile& profile,
                 const mapping::TagMap& map, const onboard::NavigationStack& stack);
  void on_imu(const ImuSample& imu) override { dds_.log().write_imu(imu); }
  void on_depth(const DepthSample& depth) override { dds_.log().write_depth(depth); }
  void on_frame(const FrameEvent& e) override;
  void on_control(const ControlEvent& e) override;
  void on_event(Time t, const std::string& text) override { dds_.log().write_event(t, text); }  // /netpen/events
  void on_end(Time t, bool interrupted) override;  // last diagnostics, then waits for acknowledgements

  const rosbridge::DdsTopicSink::Stats& stats() const { return dds_.sink().stats(); }

 private:
  double pace_;
  const onboard::NavigationStack& stack_;
  rosbridge::DdsRunLog dds_;
  bool paced_ = false;
  Time t0_ = 0;
  std::chrono::steady_clock::time_point wall0_;
};

}  // namespace netpen::mission
