#pragma once
// FaultReport: the summary's `faults` rows and `events` list (docs/faults.md, the contract with
// `netpen campaign`). It watches the closed loop like the other observers (truth is evaluation
// data here) and, per injected fault:
//   fsm_reaction               the FSM transitions {t_s, from, to, reason} in [start_s, end_s + 10 s]
//                              (a permanent fault: to the end of the run)
//   recovered_s                seconds after end_s (after start_s for a permanent fault) until the
//                              estimate's position error |p_est - p_true| stays below the threshold for
//                              2 s; null if never. Threshold: 2 x the 99th percentile of the error
//                              before the first fault starts, at least 0.02 m (0.02 m when no fault-free
//                              stretch precedes)
//   peak_position_error_m      max |p_est - p_true| from start_s until recovered (or the run's end;
//                              always the run's end for a permanent fault, which goes on acting)
//   peak_net_distance_error_m  max |d_net(p_est) - d_net(p_true)| over the same span
//   survived                   no net contact after start_s, and the run did not end in an Abort
//                              caused by a non-finite estimate
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/mission/observers.hpp"
#include "netpen/sim/faults.hpp"

namespace netpen::mission {

class FaultReport final : public RunObserver {
 public:
  // `schedule` and `world` are referenced and must outlive the report.
  FaultReport(const sim::FaultSchedule& schedule, const sim::WorldSpec& world);
  void on_control(const ControlEvent& e) override;
  void on_event(Time t, const std::string& text) override;
  // Writes `faults` (one row per fault, [] without faults) and `events` into the summary; reads
  // `fsm_final_state` from it (call after the stack counters are in).
  void summarize(nlohmann::json& s) const;

  // The rule of recovered_s on a series (exposed for tests): the first t >= ref_s from which every
  // sample stays below threshold for hold_s, minus ref_s; negative if never.
  struct Sample {
    double t_s = 0.0;
    double pos_err_m = 0.0;  // NaN while the estimate is invalid (counts as not recovered)
    double net_err_m = 0.0;
    bool net_contact = false;
  };
  static double recovery_time_s(const std::vector<Sample>& samples, double ref_s, double threshold_m, double hold_s);

 private:
  const sim::FaultSchedule& schedule_;
  const sim::WorldSpec& world_;
  std::vector<Sample> samples_;
  struct Tr {
    double t_s;
    std::string from, to, reason;
  };
  std::vector<Tr> transitions_;
  nlohmann::json events_ = nlohmann::json::array();
};

}  // namespace netpen::mission
