// netpen score-flight: scores a flight flown over the real interfaces (netpen sim-vehicle + netpen
// vehicle, two processes with two clocks) the way `netpen run` scores an in-process run: the
// simulated truth against the onboard stack's reference, in the path frame. Evaluation only.
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/mission/flight_score.hpp"

namespace netpen::app {
namespace {

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw CommandError(path.string() + ": cannot open (" + std::strerror(errno) + ")", 2);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw CommandError(path.string() + ": not JSON: " + e.what(), 2);
  }
}

// CLOCK_MONOTONIC at the process's time zero, as both commands record it in summary.json.
std::int64_t clock_zero_ns(const std::filesystem::path& summary) {
  const nlohmann::json s = read_json(summary);
  const auto it = s.find("clock");
  if (it == s.end() || !it->contains("monotonic_at_zero_ns") || !(*it)["monotonic_at_zero_ns"].is_number_integer())
    throw CommandError(summary.string() + ": clock.monotonic_at_zero_ns: missing (give --offset-ns instead)", 2);
  return (*it)["monotonic_at_zero_ns"].get<std::int64_t>();
}

nlohmann::json stats_json(const mission::ErrorStats& e) {
  return {{"mae", e.mae()}, {"rmse", e.rmse()}, {"max", e.max_abs()}, {"samples", e.count()}};
}

}  // namespace

void register_score_flight(CLI::App& app) {
  struct Opts {
    std::string truth_dir, onboard_dir, out;
    std::optional<std::int64_t> offset_ns;
    bool include_turns = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "score-flight",
      "Score a flight flown over the real interfaces: a simulated vehicle's truth (netpen sim-vehicle --out SIM) "
      "against the onboard stack's reference (netpen vehicle --out VEH), joined through the two processes' true "
      "clock offset. Evaluation only.");
  sub->add_option("--truth", o->truth_dir, "netpen sim-vehicle's output folder (truth.csv, summary.json)")->required();
  sub->add_option("--onboard", o->onboard_dir, "netpen vehicle's output folder (onboard.csv, summary.json)")->required();
  sub->add_option("--offset-ns", o->offset_ns,
                  "truth clock minus onboard clock (ns); default: from the two summaries' clock.monotonic_at_zero_ns");
  sub->add_flag("--include-turns", o->include_turns, "also score TurnCorner steps (as evaluation.include_turns_in_metrics)");
  sub->add_option("--out", o->out, "write the score as JSON to this file");
  sub->callback([o] {
    const std::filesystem::path truth_dir = o->truth_dir, onboard_dir = o->onboard_dir;
    const std::int64_t offset = o->offset_ns ? *o->offset_ns
                                             : clock_zero_ns(onboard_dir / "summary.json") -
                                                   clock_zero_ns(truth_dir / "summary.json");
    mission::TruthTrack truth;
    std::vector<mission::OnboardRow> rows;
    try {
      truth = mission::read_truth_csv(truth_dir / "truth.csv");
      rows = mission::read_onboard_csv(onboard_dir / "onboard.csv");
    } catch (const std::runtime_error& e) {
      throw CommandError(e.what(), 2);
    }
    const mission::FlightScore s = mission::score_flight(truth, rows, offset, o->include_turns);
    nlohmann::json j = {{"offset_ns", offset},
                        {"rows", s.rows},
                        {"rows_outside_truth", s.rows_outside_truth},
                        {"duration_s", s.duration_s},
                        {"fsm_final_state", planning::to_string(s.final_state)},
                        {"mae_x_m", s.x.mae()},
                        {"mae_z_m", s.z.mae()},
                        {"mae_yaw_rad", s.yaw.mae()},
                        {"errors",
                         {{"x_m", stats_json(s.x)},
                          {"y_along_track_m", stats_json(s.y_along_track)},
                          {"z_m", stats_json(s.z)},
                          {"yaw_rad", stats_json(s.yaw)},
                          {"samples", s.x.count()}}},
                        {"localization_rmse_m", s.position_error_m.rmse()},
                        {"localization_yaw_rmse_rad", s.yaw_error_rad.rmse()}};
    std::printf("flight: %" PRId64 " onboard rows over %.1f s, final state %s; %" PRId64
                " scored; truth offset %.3f ms (%" PRId64 " rows outside the truth)\n",
                s.rows, s.duration_s, planning::to_string(s.final_state), s.x.count(),
                static_cast<double>(offset) * 1e-6, s.rows_outside_truth);
    std::printf("MAE x %.2f mm, z %.2f mm, yaw %.3f deg; localization RMSE %.2f mm\n", s.x.mae() * 1e3,
                s.z.mae() * 1e3, s.yaw.mae() * 180.0 / M_PI, s.position_error_m.rmse() * 1e3);
    if (!o->out.empty()) io::write_file_atomic(o->out, j.dump(2) + "\n");
    if (s.x.count() == 0) throw CommandError("score-flight: no scored steps (the flight never followed the net)", 1);
  });
}

}  // namespace netpen::app
