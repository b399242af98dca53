#pragma once
// Scores a flight from two logs, the way the SIL runner scores a run: the simulated vehicle's truth
// (`netpen sim-vehicle`'s truth.csv) against the onboard stack's reference and estimate (`netpen
// vehicle`'s onboard.csv). The two processes keep their own clocks; the caller gives the true offset
// between them (both record CLOCK_MONOTONIC at their time zero), so the score does not depend on the
// onboard side's clock-offset estimate. Evaluation only: the onboard side never reads this.
//
// Each onboard row is scored at its stamp t: the truth is interpolated at t + offset (linear in
// position, shortest arc in yaw). Rows outside the truth track are skipped and counted. Scored rows are
// the ones in FollowNet (and TurnCorner with include_turns) with a valid reference, as in run_mission.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "netpen/core/msgs.hpp"
#include "netpen/mission/metrics.hpp"
#include "netpen/planning/mission.hpp"

namespace netpen::mission {

// One truth sample: the body pose in NED, 4-DoF (x, y, z, yaw).
struct TruthTrack {
  std::vector<Time> stamp;  // strictly increasing
  std::vector<Vector4d> eta;
  // Linear interpolation (yaw on the shortest arc); false outside [front, back].
  bool at(Time t, Vector4d& eta_out) const;
};

// One row of onboard.csv (onboard/step_log.hpp): what the stack decided at a control step.
struct OnboardRow {
  Time stamp = 0;
  planning::MissionState state = planning::MissionState::kIdle;
  bool reference_valid = false;
  bool nav_valid = false;
  Vector4d eta_hat = Vector4d::Zero();  // the estimate: x, y, z, yaw
  Vector4d eta_d = Vector4d::Zero();    // the reference
};

// Reads a truth.csv with columns t_ns, x_m, y_m, z_m, yaw_rad (others ignored). Throws
// std::runtime_error "file:line: what" on a missing column, a non-number or a stamp out of order.
TruthTrack read_truth_csv(const std::filesystem::path& path);
// Reads onboard.csv. Throws std::runtime_error "file:line: what" on a malformed row or an unknown state.
std::vector<OnboardRow> read_onboard_csv(const std::filesystem::path& path);

struct FlightScore {
  ErrorStats x, y_along_track, z, yaw;  // path-frame errors of the truth against the reference
  ErrorStats position_error_m;          // ‖p̂ − p‖ of the estimate against the truth (rows with a valid estimate)
  ErrorStats yaw_error_rad;             // estimate yaw − true yaw
  std::int64_t rows = 0;                // onboard rows read
  std::int64_t rows_outside_truth = 0;  // no truth at t + offset
  planning::MissionState final_state = planning::MissionState::kIdle;
  double duration_s = 0.0;              // first to last onboard row
};

// offset_ns: truth clock minus onboard clock (truth stamp = onboard stamp + offset_ns).
FlightScore score_flight(const TruthTrack& truth, const std::vector<OnboardRow>& rows, std::int64_t offset_ns,
                         bool include_turns);

}  // namespace netpen::mission
