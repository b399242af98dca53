#include "netpen/sim/faults.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::sim {
namespace {

constexpr double kNoDefault = std::numeric_limits<double>::quiet_NaN();

struct ParamDef {
  const char* key;
  double fallback;  // NaN: required
  double lo, hi;
  bool integer;
};

struct KindDef {
  FaultKind kind;
  const char* name;
  std::vector<ParamDef> params;
};

const std::vector<KindDef>& kinds() {
  static const std::vector<KindDef> k = {
      {FaultKind::kNoTags, "no_tags", {}},
      {FaultKind::kCameraFreeze, "camera_freeze", {}},
      {FaultKind::kCameraLoss, "camera_loss", {}},
      {FaultKind::kImuDropout, "imu_dropout", {}},
      {FaultKind::kDepthStuck, "depth_stuck", {}},
      {FaultKind::kDvlLoss, "dvl_loss", {}},
      {FaultKind::kThrusterDead, "thruster_dead", {{"thruster", kNoDefault, 1, kThrusterCount, true}}},
      {FaultKind::kThrusterWeak,
       "thruster_weak",
       {{"thruster", kNoDefault, 1, kThrusterCount, true}, {"scale", 0.5, 0.0, 1.0, false}}},
      {FaultKind::kTagMoved, "tag_moved", {{"tag", kNoDefault, 0, 1e9, true}, {"offset_m", 0.3, -10.0, 10.0, false}}},
      {FaultKind::kTagSpoof, "tag_spoof", {{"tag", kNoDefault, 0, 1e9, true}, {"offset_m", 1.0, -10.0, 10.0, false}}},
      {FaultKind::kCameraLatency, "camera_latency", {{"extra_s", 0.15, 0.0, 1.0, false}}},
      {FaultKind::kCurrentStep,
       "current_step",
       {{"speed_m_s", 0.3, 0.0, 3.0, false}, {"direction_deg", 0.0, -360.0, 360.0, false}}},
      {FaultKind::kBrownout, "brownout", {{"scale", 0.7, 0.0, 1.0, false}}},
  };
  return k;
}

const KindDef* find_kind(const std::string& name) {
  for (const KindDef& k : kinds()) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

const KindDef& def_of(FaultKind kind) {
  for (const KindDef& k : kinds()) {
    if (k.kind == kind) return k;
  }
  return kinds().front();
}

std::string known_names() {
  std::string s;
  for (const KindDef& k : kinds()) s += (s.empty() ? "" : ", ") + std::string(k.name);
  return s;
}

std::string known_keys(const KindDef& k) {
  if (k.params.empty()) return "none";
  std::string s;
  for (const ParamDef& p : k.params) s += (s.empty() ? "" : ", ") + std::string(p.key);
  return s;
}

// Shortest text that reads back to the same double.
std::string num(double v) {
  std::ostringstream os;
  os.precision(15);
  os << v;
  return os.str();
}

std::string range_text(const ParamDef& p) {
  return "[" + num(p.lo) + ", " + num(p.hi) + "]" + (p.integer ? " (an integer)" : "");
}

// A whole, finite number or nothing.
std::optional<double> to_number(const std::string& s) {
  if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// Checks a parameter's value; returns the message of what is wrong (empty when fine).
std::string check_param(const ParamDef& p, double v) {
  if (!(v >= p.lo && v <= p.hi) || (p.integer && v != std::floor(v))) {
    return "must be in " + range_text(p) + ", got " + num(v);
  }
  return {};
}

std::string canonical_spec(const FaultSpec& f) {
  std::string s = std::string(fault_name(f.kind)) + "@" + num(f.start_s);
  if (f.duration_s) s += "+" + num(*f.duration_s);
  for (const ParamDef& p : def_of(f.kind).params) s += "," + std::string(p.key) + "=" + num(f.params.at(p.key));
  return s;
}

}  // namespace

const char* fault_name(FaultKind kind) { return def_of(kind).name; }

std::vector<std::string> fault_names() {
  std::vector<std::string> v;
  for (const KindDef& k : kinds()) v.emplace_back(k.name);
  return v;
}

double FaultSpec::param(const std::string& key) const {
  const auto it = params.find(key);
  if (it == params.end()) throw std::logic_error(origin + ": fault " + fault_name(kind) + " has no parameter " + key);
  return it->second;
}

FaultSpec parse_fault_spec(const std::string& text) {
  const std::string where = "--fault '" + text + "'";
  const auto fail = [&](const std::string& what) -> void { throw io::ConfigError(where + ": " + what); };
  FaultSpec f;
  f.spec = text;
  f.origin = where;
  const std::size_t at = text.find('@');
  if (at == std::string::npos) fail("expected NAME@START_S[+DURATION_S][,KEY=VALUE]... (no '@')");
  const std::string name = text.substr(0, at);
  const KindDef* k = find_kind(name);
  if (!k) fail("unknown fault '" + name + "' (known: " + known_names() + ")");
  f.kind = k->kind;
  std::vector<std::string> parts;
  {
    std::string rest = text.substr(at + 1);
    std::size_t b = 0;
    while (true) {
      const std::size_t c = rest.find(',', b);
      parts.push_back(rest.substr(b, c == std::string::npos ? std::string::npos : c - b));
      if (c == std::string::npos) break;
      b = c + 1;
    }
  }
  const std::string& when = parts.front();
  if (when.empty()) fail("no start time after '@' (START_S in seconds)");
  const std::size_t plus = when.find('+');
  const std::string start_text = when.substr(0, plus);
  const auto start = to_number(start_text);
  if (!start || *start < 0.0) fail("start time '" + start_text + "' is not a number of seconds >= 0");
  f.start_s = *start;
  if (plus != std::string::npos) {
    const std::string dur_text = when.substr(plus + 1);
    const auto dur = to_number(dur_text);
    if (!dur || !(*dur > 0.0)) fail("duration '" + dur_text + "' is not a number of seconds > 0");
    f.duration_s = *dur;
  }
  std::map<std::string, double> given;
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string& kv = parts[i];
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) fail("parameter '" + kv + "' is not KEY=VALUE");
    const std::string key = kv.substr(0, eq);
    const auto pd = std::find_if(k->params.begin(), k->params.end(), [&](const ParamDef& p) { return key == p.key; });
    if (pd == k->params.end()) fail("unknown parameter '" + key + "' for " + name + " (known: " + known_keys(*k) + ")");
    if (given.count(key)) fail("parameter '" + key + "' given twice");
    const auto v = to_number(kv.substr(eq + 1));
    if (!v) fail(key + ": '" + kv.substr(eq + 1) + "' is not a finite number");
    if (const std::string e = check_param(*pd, *v); !e.empty()) fail(key + ": " + e);
    given[key] = *v;
  }
  for (const ParamDef& p : k->params) {
    if (given.count(p.key)) {
      f.params[p.key] = given[p.key];
    } else if (std::isnan(p.fallback)) {
      fail(name + " needs " + p.key + "=VALUE, " + range_text(p));
    } else {
      f.params[p.key] = p.fallback;
    }
  }
  return f;
}

FaultSpec parse_fault_entry(const io::YamlNode& node) {
  if (!node.is_map()) node.fail("expected a map {name, start_s, duration_s, parameters...}");
  FaultSpec f;
  const std::string name = node.get_string("name");
  const KindDef* k = find_kind(name);
  if (!k) node.fail("name", "unknown fault '" + name + "' (known: " + known_names() + ")");
  f.kind = k->kind;
  f.start_s = node.get_double("start_s", io::Range::non_negative());
  if (node.has("duration_s")) f.duration_s = node.get_double("duration_s", io::Range::positive());
  for (const ParamDef& p : k->params) {
    if (!node.has(p.key) && std::isnan(p.fallback)) node.fail(std::string(name) + " needs `" + p.key + "`, " + range_text(p));
    const double v = node.has(p.key) ? node.get_double(p.key, io::Range::closed(p.lo, p.hi)) : p.fallback;
    if (p.integer && v != std::floor(v)) node.fail(p.key, "must be an integer, got " + num(v));
    f.params[p.key] = v;
  }
  for (const std::string& key : node.keys()) {
    const bool known = key == "name" || key == "start_s" || key == "duration_s" ||
                       std::any_of(k->params.begin(), k->params.end(), [&](const ParamDef& p) { return key == p.key; });
    if (!known) node.fail(key, "unknown key for " + name + " (parameters: " + known_keys(*k) + ")");
  }
  node.expect_done();
  std::ostringstream where;
  where << node.file().string() << ":" << node.line() << ": " << node.key_path();
  f.origin = where.str();
  f.spec = canonical_spec(f);
  return f;
}

std::vector<FaultSpec> parse_fault_list(const io::YamlNode& list) {
  if (!list.is_sequence()) list.fail("expected a list of faults [{name, start_s, ...}, ...]");
  std::vector<FaultSpec> v;
  for (std::size_t i = 0; i < list.size(); ++i) v.push_back(parse_fault_entry(list[i]));
  return v;
}

FaultSchedule::FaultSchedule(std::vector<FaultSpec> faults) : faults_(std::move(faults)) {}

void FaultSchedule::validate(const WorldSpec& world) const {
  for (const FaultSpec& f : faults_) {
    if (f.kind != FaultKind::kTagMoved && f.kind != FaultKind::kTagSpoof) continue;
    const int id = f.int_param("tag");
    const bool found = std::any_of(world.tags.begin(), world.tags.end(), [&](const TagPlacement& t) { return t.id == id; });
    if (!found) {
      throw io::ConfigError(f.origin + ": tag " + std::to_string(id) + " is not in the simulated world (" +
                            std::to_string(world.tags.size()) + " tags)");
    }
  }
}

bool FaultSchedule::active(FaultKind kind, double t_s) const {
  return std::any_of(faults_.begin(), faults_.end(), [&](const FaultSpec& f) { return f.kind == kind && f.active(t_s); });
}

double FaultSchedule::extra_camera_latency_s(double t_s) const {
  double s = 0.0;
  for (const FaultSpec& f : faults_) {
    if (f.kind == FaultKind::kCameraLatency && f.active(t_s)) s += f.param("extra_s");
  }
  return s;
}

std::array<double, kThrusterCount> FaultSchedule::thrust_scale(double t_s) const {
  std::array<double, kThrusterCount> s;
  s.fill(1.0);
  for (const FaultSpec& f : faults_) {
    if (!f.active(t_s)) continue;
    if (f.kind == FaultKind::kThrusterDead) s[static_cast<std::size_t>(f.int_param("thruster") - 1)] = 0.0;
    if (f.kind == FaultKind::kThrusterWeak) s[static_cast<std::size_t>(f.int_param("thruster") - 1)] *= f.param("scale");
    if (f.kind == FaultKind::kBrownout) {
      for (double& v : s) v *= f.param("scale");
    }
  }
  return s;
}

Eigen::Vector3d FaultSchedule::current_W_m_s(double t_s) const {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (const FaultSpec& f : faults_) {
    if (f.kind != FaultKind::kCurrentStep || !f.active(t_s)) continue;
    const double a = deg_to_rad(f.param("direction_deg"));
    v += f.param("speed_m_s") * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
  }
  return v;
}

std::vector<std::size_t> FaultSchedule::world_faults_active(double t_s) const {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const FaultKind k = faults_[i].kind;
    if ((k == FaultKind::kNoTags || k == FaultKind::kTagMoved || k == FaultKind::kTagSpoof) && faults_[i].active(t_s)) {
      v.push_back(i);
    }
  }
  return v;
}

WorldSpec FaultSchedule::world_at(const WorldSpec& truth, double t_s) const {
  WorldSpec w = truth;
  const auto along_x = [](const TagPlacement& t, double offset_m) {
    TagPlacement m = t;
    m.X_WT.translation() += offset_m * t.X_WT.linear().col(0);
    return m;
  };
  // Moves first (on the true tags), then copies (of the moved tags), then no_tags hides them all.
  for (const FaultSpec& f : faults_) {
    if (f.kind != FaultKind::kTagMoved || !f.active(t_s)) continue;
    for (TagPlacement& t : w.tags) {
      if (t.id == f.int_param("tag")) t = along_x(t, f.param("offset_m"));
    }
  }
  const std::vector<TagPlacement> placed = w.tags;
  for (const FaultSpec& f : faults_) {
    if (f.kind != FaultKind::kTagSpoof || !f.active(t_s)) continue;
    for (const TagPlacement& t : placed) {
      if (t.id == f.int_param("tag")) w.tags.push_back(along_x(t, f.param("offset_m")));
    }
  }
  if (active(FaultKind::kNoTags, t_s)) w.tags.clear();
  return w;
}

std::vector<FaultEvent> FaultSchedule::events_between(double t0_s, double t1_s) const {
  std::vector<FaultEvent> v;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const FaultSpec& f = faults_[i];
    if (f.start_s >= t0_s && f.start_s < t1_s) v.push_back({f.start_s, i, true});
    if (!f.permanent() && f.end_s() >= t0_s && f.end_s() < t1_s) v.push_back({f.end_s(), i, false});
  }
  std::stable_sort(v.begin(), v.end(), [](const FaultEvent& a, const FaultEvent& b) {
    if (a.t_s != b.t_s) return a.t_s < b.t_s;
    return a.start && !b.start;
  });
  return v;
}

std::string fault_event_text(const FaultSchedule& schedule, const FaultEvent& event) {
  return std::string("fault ") + (event.start ? "start" : "end") + ": " + schedule.faults().at(event.index).spec;
}

}  // namespace netpen::sim
