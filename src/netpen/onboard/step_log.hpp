#pragma once
// The onboard stack's output log: one CSV row per control step with everything the stack decided
// (navigation state, mission state and reference, wrench, thruster commands). Every real is written
// in the shortest form that reads back to the same double (std::to_chars), so two runs that made
// the same decisions write the same bytes: the SIL run and the replay of its sensor log compare
// byte for byte. Formatting only; the caller writes the file.
#include <string>

#include <nlohmann/json.hpp>

#include "netpen/onboard/navigation_stack.hpp"

namespace netpen::onboard {

// The header line (with its newline).
const std::string& control_step_csv_header();
// Appends one row (with its newline).
void append_control_step_csv(std::string& out, const ControlStep& step);

// The stack's counters as a run summary reports them: `localizer` (frames, frames_localized,
// frames_without_known_tags, frames_failed, tags_unknown, tags_rejected, tags_used), `ekf` (per
// sensor: received, accepted, rejected_outlier, rejected_non_finite, rejected_invalid, too_old,
// before_init, delayed; and resets, initializations, rollbacks), `stack` (the navigator's
// NavigatorStats) and `fsm_final_state`. The SIL runner and the replay both write these.
void add_stack_counters(const NavigationStack& stack, nlohmann::json& summary);

}  // namespace netpen::onboard
