#pragma once
// A campaign's runs classified and aggregated per set: outcomes, net contacts, minimum net distance,
// error percentiles and, for runs with injected faults, the per-fault rows (survival, peak error,
// recovery time, the mission FSM's reaction). Plain functions of the runs' facts (store.hpp gathers
// them from disk); the keys read are those of summary.json (docs/architecture.md, docs/campaign.md),
// and every key is optional, so summaries from before a key existed still aggregate.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "netpen/campaign/jobs.hpp"

namespace netpen::campaign {

enum class RunStatus {
  kDone,         // a finished summary.json: parses, has sim_time_s, not marked interrupted
  kFailed,       // an exit code was recorded (or the process exited) and there is no finished summary
  kTimeout,      // exit code 124: killed at the run timeout (the campaign's, or coreutils `timeout`)
  kInterrupted,  // stopped by a signal before the end (exit 130 or a summary marked interrupted)
  kMissing,      // no exit code and no summary: never run, still running, or its campaign was killed
};
const char* to_string(RunStatus status);

// What a run folder holds (store.hpp reads it).
struct RunFacts {
  bool folder_exists = false;
  std::optional<std::string> summary_text;  // summary.json, if present
  std::optional<std::string> exit_code_text;  // the `exit_code` file, if present
  std::string log_tail;  // the last lines of run.log
};

struct RunRecord {
  Job job;
  RunStatus status = RunStatus::kMissing;
  std::optional<int> exit_code;
  nlohmann::json summary;  // the parsed summary when kDone, else null
  std::string problem;     // why the run is not done, in words
  std::string log_tail;
};

// If `text` is a finished summary (a JSON object with a numeric sim_time_s, not "interrupted": true),
// returns it parsed; else nothing, with the reason in *why.
std::optional<nlohmann::json> finished_summary(const std::string& text, std::string* why = nullptr);

// Rules, in order: exit code 124 -> timeout; a finished summary -> done; exit code 130 or an
// interrupted summary -> interrupted; any exit code, or an unreadable summary -> failed; else missing.
RunRecord classify_run(const Job& job, const RunFacts& facts);

// Per-fault rows of the runs of one set, grouped by the fault's SPEC.
struct FaultAggregate {
  std::string name, spec;
  int rows = 0;                                    // runs with this fault
  int survived = 0, survived_known = 0;            // runs with survived == true; runs stating it
  std::vector<double> peak_position_error_m;       // one per run that states it
  std::vector<double> peak_net_distance_error_m;
  std::vector<double> recovered_s;                 // recovered runs only
  int not_recovered = 0;                           // recovered_s null
  std::map<std::string, int> fsm_reactions;        // "FROM->TO" -> transitions over all runs
};

struct SetAggregate {
  RunSet set;
  int runs = 0;                             // jobs in the set
  std::map<std::string, int> final_states;  // of the done runs: outcome (or fsm_final_state) -> runs
  int done = 0, failed = 0, timeout = 0, interrupted = 0, missing = 0;
  int net_contact_runs = 0;
  long long net_contact_steps = 0;
  std::map<std::string, long long> contact_steps_by_surface;
  std::vector<double> min_net_distance_m;  // done runs with a distance (>= 0)
  std::map<std::string, std::vector<double>> metrics;  // kErrorMetrics + sim_time_s, wall_time_s
  std::vector<FaultAggregate> faults;
  std::vector<RunRecord> problems;  // the runs that are not done, in seed order
};

// The per-run figures whose percentiles the tables give.
inline const std::vector<std::string> kErrorMetrics{"mae_x_m", "mae_z_m", "mae_yaw_rad", "localization_rmse_m"};

struct CampaignAggregate {
  CampaignConfig config;
  std::vector<SetAggregate> sets;
};

// Groups `records` by the config's sets (records of unknown sets are ignored).
CampaignAggregate aggregate(const CampaignConfig& config, const std::vector<RunRecord>& records);

// DIR/campaign.json and DIR/campaign.md. Percentiles of an empty sample are null (JSON) or "-".
nlohmann::json to_json(const CampaignAggregate& a);
std::string to_markdown(const CampaignAggregate& a);

}  // namespace netpen::campaign
