#include "netpen/mission/scenario.hpp"

#include <sstream>

#include "netpen/core/angles.hpp"
#include "netpen/planning/net_boundary.hpp"

namespace netpen::mission {
namespace {

std::vector<double> doubles_or(const io::YamlNode& n, const std::string& key, std::vector<double> fallback,
                               const io::Range& range) {
  if (!n.has(key)) return fallback;
  auto v = n.get_doubles(key, 0, range);
  if (v.empty()) n.fail(key, "must not be empty");
  return v;
}

SurveyParams parse_survey(const io::YamlNode& n) {
  SurveyParams p;
  p.standoffs_m = doubles_or(n, "standoffs_m", p.standoffs_m, io::Range::positive());
  p.depths_m = doubles_or(n, "depths_m", p.depths_m, io::Range::positive());
  p.speed_m_s = n.get_double("speed_m_s", p.speed_m_s, io::Range{0.0, 1.0, true, false});
  p.yaw_sweep_deg = n.get_double("yaw_sweep_deg", p.yaw_sweep_deg, io::Range::closed(0.0, 60.0));
  p.yaw_sweep_period_s = n.get_double("yaw_sweep_period_s", p.yaw_sweep_period_s, io::Range::positive());
  p.record_images = n.get_bool("record_images", p.record_images);
  n.expect_done();
  return p;
}

EvaluationOptions parse_evaluation(const io::YamlNode& n) {
  EvaluationOptions e;
  if (const auto d = n.find("detection_dropouts")) {
    for (std::size_t i = 0; i < d->size(); ++i) {
      const io::YamlNode w = (*d)[i];
      const double start = w.get_double("start_s", io::Range::non_negative());
      const double dur = w.get_double("duration_s", io::Range::positive());
      w.expect_done();
      e.detection_dropouts_s.emplace_back(start, dur);
    }
  }
  e.include_turns_in_metrics = n.get_bool("include_turns_in_metrics", e.include_turns_in_metrics);
  n.expect_done();
  return e;
}

InitialState parse_initial(const io::YamlNode& n) {
  InitialState s;
  s.p_W_m = n.get_vector3("position_m");
  s.yaw_rad = deg_to_rad(n.get_double("yaw_deg", 0.0, io::Range::closed(-360.0, 360.0)));
  n.expect_done();
  return s;
}

}  // namespace

namespace {

Scenario parse_document(const ScenarioDocument& doc) {
  const io::YamlNode& root = doc.root;
  Scenario s;
  s.path = doc.path;
  s.name = doc.name;
  s.description = root.get_string("description", "");
  s.seed = static_cast<std::uint64_t>(root.get_int("seed", 1, io::Range::non_negative()));
  s.duration_s = root.get_double("duration_s", io::Range{0.0, 1e6, true, false});

  // The two halves, each from its own file: belief and truth never share an object.
  s.onboard = onboard::load_onboard_profile(io::existing_file(root, "onboard").string());
  s.sim = sim::load_sim_world(io::existing_file(root, "world").string());
  // The task flown: replaces the profile's mission section (checked against the profile's net).
  if (const auto n = root.find("mission")) {
    s.onboard.mission = planning::parse_mission_params(*n, planning::NetBoundary::from_net_spec(s.onboard.net));
  }
  s.map_path = root.has("map") ? std::optional<std::filesystem::path>(root.get_path("map")) : s.onboard.map_path;
  s.initial = parse_initial(root.at("initial_state"));
  if (const auto n = root.find("evaluation")) s.evaluation = parse_evaluation(*n);
  if (const auto n = root.find("survey")) s.survey = parse_survey(*n);
  if (const auto n = root.find("faults")) {
    s.faults = sim::parse_fault_list(*n);
    sim::FaultSchedule(s.faults).validate(s.sim.world);
  }
  root.mark_used("name");
  root.expect_done();

  // Cross-checks between the profile and the world, which neither loader can make alone.
  const double control_hz = s.onboard.stack.control_hz;
  if (control_hz > s.sim.plant.rate_hz) {
    std::ostringstream os;
    os << "the profile's stack.control_hz (" << control_hz << " Hz, " << s.onboard.path.string()
       << ") must not exceed the world's plant rate (" << s.sim.plant.rate_hz << " Hz, " << s.sim.path.string() << ")";
    root.fail("onboard", os.str());
  }
  const auto& kb = s.onboard.cameras.front().intrinsics();
  const auto& kt = s.sim.cameras.front().intrinsics();
  if (kb.width_px != kt.width_px || kb.height_px != kt.height_px) {
    std::ostringstream os;
    os << "the world's camera renders " << kt.width_px << "x" << kt.height_px << " px (" << s.sim.camera_path.string()
       << ") but the profile's calibration is for " << kb.width_px << "x" << kb.height_px << " px ("
       << s.onboard.camera_path.string() << ")";
    root.fail("world", os.str());
  }
  return s;
}

}  // namespace

Scenario load_scenario(const std::string& name_or_path) { return parse_document(open_scenario(name_or_path)); }

Scenario parse_scenario(const std::string& yaml_text, const std::filesystem::path& path) {
  io::YamlNode root = io::YamlNode::parse_string(yaml_text, path.string());
  const std::string name = root.get_string("name", path.stem().string());
  return parse_document({path, root, name});
}

}  // namespace netpen::mission
