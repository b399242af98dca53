#include "netpen/mission/flight_score.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "netpen/core/angles.hpp"
#include "netpen/io/csv.hpp"

namespace netpen::mission {
namespace {

int need_column(const io::CsvTable& table, const std::filesystem::path& path, const char* name) {
  const int c = table.column(name);
  if (c < 0) throw std::runtime_error(path.string() + ":1: no column '" + name + "' in the header");
  return c;
}

}  // namespace

bool TruthTrack::at(Time t, Vector4d& eta_out) const {
  if (stamp.empty() || t < stamp.front() || t > stamp.back()) return false;
  const auto it = std::lower_bound(stamp.begin(), stamp.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - stamp.begin());
  if (*it == t) {
    eta_out = eta[i];
    return true;
  }
  const double a = static_cast<double>(t - stamp[i - 1]) / static_cast<double>(stamp[i] - stamp[i - 1]);
  eta_out.head<3>() = eta[i - 1].head<3>() + a * (eta[i].head<3>() - eta[i - 1].head<3>());
  eta_out(3) = wrap_pi(eta[i - 1](3) + a * wrap_pi(eta[i](3) - eta[i - 1](3)));
  return true;
}

TruthTrack read_truth_csv(const std::filesystem::path& path) {
  const io::CsvTable table = io::read_csv(path);
  const int ct = need_column(table, path, "t_ns");
  const int cols[4] = {need_column(table, path, "x_m"), need_column(table, path, "y_m"),
                       need_column(table, path, "z_m"), need_column(table, path, "yaw_rad")};
  TruthTrack track;
  track.stamp.reserve(table.rows.size());
  track.eta.reserve(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    const Time t = static_cast<Time>(std::llround(row[static_cast<std::size_t>(ct)]));
    Vector4d eta;
    for (int k = 0; k < 4; ++k) eta(k) = row[static_cast<std::size_t>(cols[k])];
    const std::string where = path.string() + ":" + std::to_string(r + 2) + ": ";
    if (!eta.allFinite()) throw std::runtime_error(where + "a non-finite pose");
    if (!track.stamp.empty() && t <= track.stamp.back())
      throw std::runtime_error(where + "t_ns " + std::to_string(t) + " is not after the previous row's");
    track.stamp.push_back(t);
    track.eta.push_back(eta);
  }
  return track;
}

std::vector<OnboardRow> read_onboard_csv(const std::filesystem::path& path) {
  const io::CsvTable table = io::read_csv(path);
  const int ct = need_column(table, path, "t_ns"), cs = need_column(table, path, "fsm_state"),
            cr = need_column(table, path, "reference_valid"), cn = need_column(table, path, "nav_valid");
  const int ce[4] = {need_column(table, path, "x_m"), need_column(table, path, "y_m"),
                     need_column(table, path, "z_m"), need_column(table, path, "yaw_rad")};
  const int cd[4] = {need_column(table, path, "x_ref_m"), need_column(table, path, "y_ref_m"),
                     need_column(table, path, "z_ref_m"), need_column(table, path, "yaw_ref_rad")};
  constexpr int kLastState = static_cast<int>(planning::MissionState::kAbort);
  std::vector<OnboardRow> rows;
  rows.reserve(table.rows.size());
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& v = table.rows[r];
    const auto at = [&](int c) { return v[static_cast<std::size_t>(c)]; };
    OnboardRow row;
    row.stamp = static_cast<Time>(std::llround(at(ct)));
    const double state = at(cs);
    if (!(state >= 0 && state <= kLastState) || state != std::floor(state))
      throw std::runtime_error(path.string() + ":" + std::to_string(r + 2) + ": fsm_state " + std::to_string(state) +
                               " is not a mission state (0.." + std::to_string(kLastState) + ")");
    row.state = static_cast<planning::MissionState>(static_cast<int>(state));
    row.reference_valid = at(cr) != 0.0;
    row.nav_valid = at(cn) != 0.0;
    for (int k = 0; k < 4; ++k) {
      row.eta_hat(k) = at(ce[k]);
      row.eta_d(k) = at(cd[k]);
    }
    rows.push_back(row);
  }
  return rows;
}

FlightScore score_flight(const TruthTrack& truth, const std::vector<OnboardRow>& rows, std::int64_t offset_ns,
                         bool include_turns) {
  FlightScore s;
  s.rows = static_cast<std::int64_t>(rows.size());
  if (rows.empty()) return s;
  s.final_state = rows.back().state;
  s.duration_s = static_cast<double>(rows.back().stamp - rows.front().stamp) * 1e-9;
  for (const OnboardRow& row : rows) {
    Vector4d eta;
    if (!truth.at(row.stamp + offset_ns, eta)) {
      ++s.rows_outside_truth;
      continue;
    }
    if (row.nav_valid && row.eta_hat.allFinite()) {
      s.position_error_m.add((row.eta_hat.head<3>() - eta.head<3>()).norm());
      s.yaw_error_rad.add(wrap_pi(row.eta_hat(3) - eta(3)));
    }
    const bool scored = row.reference_valid &&
                        (row.state == planning::MissionState::kFollowNet ||
                         (include_turns && row.state == planning::MissionState::kTurnCorner));
    if (!scored) continue;
    const PathFrameError e = path_frame_error(eta, row.eta_d);
    s.x.add(e.x_m);
    s.y_along_track.add(e.y_m);
    s.z.add(e.z_m);
    s.yaw.add(e.yaw_rad);
  }
  return s;
}

}  // namespace netpen::mission
