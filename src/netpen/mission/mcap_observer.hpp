#pragma once
// McapRunObserver: the SIL run's OUT/run.mcap (rosbridge/run_log.hpp has the topics). It adds the
// SIL-only part, /netpen/truth (the simulated truth, evaluation data), to what any runner logs:
// the stack's estimate, tf, localizer poses, wrench, thrusters, FSM state, path, diagnostics and
// camera images. Nothing it holds flows back into the stack.
#include <filesystem>

#include "netpen/mission/observers.hpp"
#include "netpen/rosbridge/run_log.hpp"

namespace netpen::mission {

class McapRunObserver final : public RunObserver {
 public:
  McapRunObserver(const std::filesystem::path& path, const onboard::OnboardProfile& profile,
                  const mapping::TagMap& map, const onboard::NavigationStack& stack,
                  const rosbridge::McapLogOptions& options);
  void on_frame(const FrameEvent& e) override;
  void on_control(const ControlEvent& e) override;
  void on_event(Time t, const std::string& text) override;
  void on_end(Time t, bool interrupted) override;  // closes the file (renamed into place)

 private:
  const onboard::NavigationStack& stack_;
  rosbridge::McapRunLog log_;
};

// A NavState holding the simulated truth (zero covariance), for /netpen/truth.
NavState truth_nav_state(const sim::TruthState& truth);

}  // namespace netpen::mission
