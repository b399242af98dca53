#include "netpen/campaign/jobs.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace netpen::campaign {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Slurm's --time as D-HH:MM:SS, rounded up to whole minutes, with a margin for the run's set-up.
std::string slurm_time(double seconds) {
  const long minutes = static_cast<long>(std::ceil((seconds + 60.0) / 60.0));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%ld-%02ld:%02ld:00", minutes / 1440, (minutes / 60) % 24, minutes % 60);
  return buf;
}

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double unit_uniform(std::uint64_t& state) { return static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53; }

}  // namespace

DrawnCurrent drawn_current(std::uint64_t seed, double max_speed_m_s) {
  std::uint64_t state = seed ^ 0x43555252454E54ull;  // "CURRENT": a stream apart from the run's own
  DrawnCurrent d;
  d.speed_m_s = max_speed_m_s * unit_uniform(state);
  d.direction_deg = 360.0 * unit_uniform(state);
  return d;
}

std::vector<std::string> parse_fault_list(const std::string& text) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  if (trim(text).empty()) return out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(';', start);
    const std::string item = trim(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    const std::size_t n = out.size() + 1;
    if (item.empty()) {
      throw std::invalid_argument("--faults: item " + std::to_string(n) + " is empty (a stray ';'?)");
    }
    if (item.find_first_of(" \t'\"\\") != std::string::npos) {
      throw std::invalid_argument("--faults: item " + std::to_string(n) + " '" + item +
                                  "' holds a blank, quote or backslash; a SPEC is NAME@START[+DURATION][,KEY=VALUE]...");
    }
    if (!seen.insert(item).second) {
      throw std::invalid_argument("--faults: '" + item + "' is given twice; each SPEC is one set");
    }
    out.push_back(item);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

std::string fault_set_name(std::size_t index, const std::string& spec) {
  std::string tail = spec;
  for (char& c : tail) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '+' || c == '=' || c == '-';
    if (!ok) c = '_';
  }
  return "fault-" + std::to_string(index) + "_" + tail;
}

std::vector<RunSet> make_sets(const CampaignConfig& config) {
  std::vector<RunSet> sets{{"baseline", std::nullopt}};
  for (std::size_t i = 0; i < config.faults.size(); ++i) {
    sets.push_back({fault_set_name(i + 1, config.faults[i]), config.faults[i]});
  }
  return sets;
}

std::vector<Job> make_jobs(const CampaignConfig& config) {
  std::vector<Job> jobs;
  for (const RunSet& set : make_sets(config)) {
    for (int i = 0; i < config.seeds; ++i) {
      const std::uint64_t seed = config.seed_start + static_cast<std::uint64_t>(i);
      jobs.push_back({set.name, set.fault_spec, seed,
                      std::filesystem::path("runs") / set.name / ("seed-" + std::to_string(seed))});
    }
  }
  return jobs;
}

std::vector<std::string> run_arguments(const CampaignConfig& config, const Job& job,
                                       const std::filesystem::path& run_dir) {
  std::vector<std::string> a{"run", "--scenario", config.scenario, "--seed", std::to_string(job.seed),
                             "--out", run_dir.string(), "--no-plots"};
  if (!config.map.empty()) a.insert(a.end(), {"--map", config.map});
  if (config.duration_s) a.insert(a.end(), {"--duration", number_text(*config.duration_s)});
  if (!config.controller.empty()) a.insert(a.end(), {"--controller", config.controller});
  if (!config.mcap) a.push_back("--no-mcap");
  if (job.fault_spec) a.insert(a.end(), {"--fault", *job.fault_spec});
  if (config.draw_current_max_m_s) {
    const DrawnCurrent d = drawn_current(job.seed, *config.draw_current_max_m_s);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.6f@%.3f", d.speed_m_s, d.direction_deg);
    a.insert(a.end(), {"--current-mean", buf});
  }
  if (!config.perturbations.empty()) a.insert(a.end(), {"--perturbations", config.perturbations});
  if (config.world_seed) a.insert(a.end(), {"--world-seed", std::to_string(*config.world_seed)});
  return a;
}

std::string shell_quote(const std::string& word) {
  bool bare = !word.empty();
  for (char c : word) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    std::string("_./:=@+,-").find(c) != std::string::npos;
    if (!ok) bare = false;
  }
  if (bare) return word;
  std::string out = "'";
  for (char c : word) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

std::string job_shell_line(const std::string& binary, const CampaignConfig& config, const Job& job,
                           const std::filesystem::path& out_dir, double run_timeout_s) {
  const std::filesystem::path dir = out_dir / job.rel_dir;
  const std::string d = shell_quote(dir.string());
  std::ostringstream s;
  s << "rm -rf " << d << " && mkdir -p " << d << " && timeout -k 30 " << number_text(run_timeout_s) << " "
    << shell_quote(binary);
  for (const std::string& a : run_arguments(config, job, dir)) s << " " << shell_quote(a);
  s << " > " << shell_quote((dir / "run.log").string()) << " 2>&1; rc=$?; echo $rc > "
    << shell_quote((dir / "exit_code").string()) << "; exit $rc";
  return s.str();
}

std::string sbatch_script(const std::filesystem::path& out_dir, std::size_t n_jobs, double run_timeout_s) {
  const std::string jobs = shell_quote((out_dir / "jobs.txt").string());
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# netpen campaign: one array task per line of jobs.txt (one `netpen run` each).\n"
    << "# Submit with: sbatch " << shell_quote((out_dir / "campaign.sbatch").string()) << "\n"
    << "# then aggregate with: netpen campaign --aggregate-only --out " << shell_quote(out_dir.string()) << "\n"
    << "#SBATCH --job-name=netpen-campaign\n"
    << "#SBATCH --array=1-" << n_jobs << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --time=" << slurm_time(run_timeout_s + 30.0) << "\n"
    << "#SBATCH --output=" << (out_dir / "slurm" / "task-%a.out").string() << "\n"
    << "set -u\n"
    << "line=$(sed -n \"${SLURM_ARRAY_TASK_ID}p\" " << jobs << ")\n"
    << "if [ -z \"$line\" ]; then echo \"no line ${SLURM_ARRAY_TASK_ID} in \"" << jobs << " >&2; exit 2; fi\n"
    << "eval \"$line\"\n";
  return s.str();
}

std::string config_to_yaml(const CampaignConfig& config, const std::string& netpen_version,
                           const std::string& git_describe) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "scenario" << YAML::Value << YAML::DoubleQuoted << config.scenario;
  e << YAML::Key << "seeds" << YAML::Value << config.seeds;
  e << YAML::Key << "seed_start" << YAML::Value << config.seed_start;
  e << YAML::Key << "faults" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : config.faults) e << YAML::DoubleQuoted << f;
  e << YAML::EndSeq;
  e << YAML::Key << "duration_s" << YAML::Value;
  if (config.duration_s) e << number_text(*config.duration_s);
  else e << YAML::Null;
  e << YAML::Key << "map" << YAML::Value << YAML::DoubleQuoted << config.map;
  e << YAML::Key << "controller" << YAML::Value << YAML::DoubleQuoted << config.controller;
  e << YAML::Key << "mcap" << YAML::Value << config.mcap;
  e << YAML::Key << "draw_current_max_m_s" << YAML::Value;
  if (config.draw_current_max_m_s) e << number_text(*config.draw_current_max_m_s);
  else e << YAML::Null;
  e << YAML::Key << "perturbations" << YAML::Value << YAML::DoubleQuoted << config.perturbations;
  e << YAML::Key << "world_seed" << YAML::Value;
  if (config.world_seed) e << *config.world_seed;
  else e << YAML::Null;
  e << YAML::Key << "netpen_version" << YAML::Value << YAML::DoubleQuoted << netpen_version;
  e << YAML::Key << "git_describe_at_configure" << YAML::Value << YAML::DoubleQuoted << git_describe;
  e << YAML::EndMap;
  return std::string("# netpen campaign: the configuration of this folder's runs (a resumed campaign must match it)\n") +
         e.c_str() + "\n";
}

CampaignConfig parse_config(const io::YamlNode& node) {
  CampaignConfig c;
  c.scenario = node.get_string("scenario");
  if (c.scenario.empty()) node.fail("scenario", "must not be empty");
  c.seeds = node.get_int("seeds", io::Range::closed(1, 1e9));
  c.seed_start = static_cast<std::uint64_t>(node.get_double("seed_start", io::Range::closed(0, 9.007199254740992e15)));
  const io::YamlNode faults = node.at("faults");
  if (!faults.is_sequence() && !faults.raw().IsNull()) faults.fail("expected a list of fault SPECs");
  if (faults.is_sequence()) {
    for (std::size_t i = 0; i < faults.size(); ++i) c.faults.push_back(faults[i].as_string());
  }
  const io::YamlNode duration = node.at("duration_s");
  if (!duration.raw().IsNull()) c.duration_s = duration.as_double(io::Range::positive());
  c.map = node.get_string("map", "");
  c.controller = node.get_string("controller", "");
  c.mcap = node.get_bool("mcap", false);
  if (const auto draw = node.find("draw_current_max_m_s"); draw && !draw->raw().IsNull()) {
    c.draw_current_max_m_s = draw->as_double(io::Range::closed(0.0, 5.0));
  }
  c.perturbations = node.get_string("perturbations", "");
  if (const auto w = node.find("world_seed"); w && !w->raw().IsNull()) {
    c.world_seed = static_cast<std::uint64_t>(w->as_double(io::Range::closed(0, 9.007199254740992e15)));
  }
  node.mark_used("netpen_version");
  node.mark_used("git_describe_at_configure");
  node.expect_done();
  return c;
}

std::vector<std::string> config_differences(const CampaignConfig& recorded, const CampaignConfig& requested) {
  std::vector<std::string> d;
  const auto differ = [&](const std::string& key, const std::string& a, const std::string& b) {
    if (a != b) d.push_back(key + ": " + (a.empty() ? "(none)" : a) + " in the folder, " + (b.empty() ? "(none)" : b) + " requested");
  };
  differ("scenario", recorded.scenario, requested.scenario);
  std::string fa, fb;
  for (const auto& f : recorded.faults) fa += (fa.empty() ? "" : ";") + f;
  for (const auto& f : requested.faults) fb += (fb.empty() ? "" : ";") + f;
  differ("faults", fa, fb);
  differ("duration_s", recorded.duration_s ? number_text(*recorded.duration_s) : "",
         requested.duration_s ? number_text(*requested.duration_s) : "");
  differ("map", recorded.map, requested.map);
  differ("controller", recorded.controller, requested.controller);
  differ("draw_current_max_m_s", recorded.draw_current_max_m_s ? number_text(*recorded.draw_current_max_m_s) : "",
         requested.draw_current_max_m_s ? number_text(*requested.draw_current_max_m_s) : "");
  differ("perturbations", recorded.perturbations, requested.perturbations);
  differ("world_seed", recorded.world_seed ? std::to_string(*recorded.world_seed) : "",
         requested.world_seed ? std::to_string(*requested.world_seed) : "");
  return d;
}

}  // namespace netpen::campaign
