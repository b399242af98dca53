#pragma once
// The campaign folder on disk: DIR/campaign.yaml (the config), DIR/runs/SET/seed-K/ (one `netpen run`
// each, plus run.log and exit_code), the resume plan, and the aggregate outputs. The only file of the
// module that does I/O; every write is atomic (io/atomic_file.hpp).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "netpen/campaign/aggregate.hpp"
#include "netpen/campaign/jobs.hpp"

namespace netpen::campaign {

// What a run folder holds; log_lines lines of run.log's tail.
RunFacts read_run_facts(const std::filesystem::path& run_dir, int log_lines = 12);

// Every job classified from its folder under out_dir.
std::vector<RunRecord> scan_runs(const std::filesystem::path& out_dir, const std::vector<Job>& jobs);

struct ResumePlan {
  std::vector<Job> to_run;  // not done: each folder is cleared and the run made from scratch
  std::vector<Job> done;    // a finished summary.json: skipped
};
ResumePlan plan_resume(const std::filesystem::path& out_dir, const std::vector<Job>& jobs);

// Removes the run folder (half-done output), then creates it empty.
void clear_run_folder(const std::filesystem::path& run_dir);

// Records a finished process's exit code (124 for a timeout, 128 + N for a death by signal N).
void write_exit_code(const std::filesystem::path& run_dir, int exit_code);

// DIR/campaign.yaml: none if absent; a ConfigError (file:line: key: message) if unreadable.
std::optional<CampaignConfig> read_config(const std::filesystem::path& out_dir);
void write_config(const std::filesystem::path& out_dir, const CampaignConfig& config, const std::string& netpen_version,
                  const std::string& git_describe);

// What --fresh removes: those of runs/, campaign.yaml, campaign.json, campaign.md, plots/, jobs.txt,
// campaign.sbatch and slurm/ that exist (nothing else in DIR is touched).
std::vector<std::filesystem::path> fresh_targets(const std::filesystem::path& out_dir);

}  // namespace netpen::campaign
