#pragma once
// The onboard stack's output log: one CSV row per control step with everything the stack decided
// (navigation state, mission state and reference, wrench, thruster commands). Every real is written
// in the shortest form that reads back to the same double (std::to_chars), so two runs that made
// the same decisions write the same bytes: the SIL run and the replay of its sensor log compare
// byte for byte. Formatting only; the caller writes the file.
#include <string>

#include "netpen/onboard/navigation_stack.hpp"

namespace netpen::onboard {

// The header line (with its newline).
const std::string& control_step_csv_header();
// Appends one row (with its newline).
void append_control_step_csv(std::string& out, const ControlStep& step);

}  // namespace netpen::onboard
