#include "netpen/campaign/store.hpp"

#include <deque>
#include <fstream>

#include "netpen/io/atomic_file.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::campaign {
namespace fs = std::filesystem;

namespace {

std::optional<std::string> read_if_present(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  return io::read_file(p);
}

std::string tail_lines(const fs::path& p, int n) {
  std::ifstream in(p);
  if (!in) return {};
  std::deque<std::string> last;
  for (std::string line; std::getline(in, line);) {
    // Progress bars redraw with '\r': keep what was drawn last.
    if (const auto cr = line.find_last_of('\r'); cr != std::string::npos && cr + 1 < line.size()) line = line.substr(cr + 1);
    last.push_back(line);
    if (static_cast<int>(last.size()) > n) last.pop_front();
  }
  std::string out;
  for (const auto& l : last) out += l + "\n";
  return out;
}

}  // namespace

RunFacts read_run_facts(const fs::path& run_dir, int log_lines) {
  RunFacts f;
  std::error_code ec;
  f.folder_exists = fs::is_directory(run_dir, ec);
  if (!f.folder_exists) return f;
  f.summary_text = read_if_present(run_dir / "summary.json");
  f.exit_code_text = read_if_present(run_dir / "exit_code");
  f.log_tail = tail_lines(run_dir / "run.log", log_lines);
  return f;
}

std::vector<RunRecord> scan_runs(const fs::path& out_dir, const std::vector<Job>& jobs) {
  std::vector<RunRecord> out;
  out.reserve(jobs.size());
  for (const Job& j : jobs) out.push_back(classify_run(j, read_run_facts(out_dir / j.rel_dir)));
  return out;
}

ResumePlan plan_resume(const fs::path& out_dir, const std::vector<Job>& jobs) {
  ResumePlan plan;
  for (const Job& j : jobs) {
    // Only the summary decides: a finished one is kept whatever else the folder holds.
    const auto text = read_if_present(out_dir / j.rel_dir / "summary.json");
    (text && finished_summary(*text) ? plan.done : plan.to_run).push_back(j);
  }
  return plan;
}

void clear_run_folder(const fs::path& run_dir) {
  fs::remove_all(run_dir);
  fs::create_directories(run_dir);
}

void write_exit_code(const fs::path& run_dir, int exit_code) {
  io::write_file_atomic(run_dir / "exit_code", std::to_string(exit_code) + "\n");
}

std::optional<CampaignConfig> read_config(const fs::path& out_dir) {
  const fs::path p = out_dir / "campaign.yaml";
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  return parse_config(io::YamlNode::load_file(p));
}

void write_config(const fs::path& out_dir, const CampaignConfig& config, const std::string& netpen_version,
                  const std::string& git_describe) {
  fs::create_directories(out_dir);
  io::write_file_atomic(out_dir / "campaign.yaml", config_to_yaml(config, netpen_version, git_describe));
}

std::vector<fs::path> fresh_targets(const fs::path& out_dir) {
  std::vector<fs::path> out;
  for (const char* name :
       {"runs", "campaign.yaml", "campaign.json", "campaign.md", "plots", "jobs.txt", "campaign.sbatch", "slurm"}) {
    std::error_code ec;
    if (fs::exists(out_dir / name, ec)) out.push_back(out_dir / name);
  }
  return out;
}

}  // namespace netpen::campaign
