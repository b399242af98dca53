#include "netpen/mission/scenario.hpp"

#include "netpen/core/angles.hpp"
#include "netpen/io/world_io.hpp"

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

Scenario load_scenario(const std::string& name_or_path) {
  const ScenarioDocument doc = open_scenario(name_or_path);
  const io::YamlNode& root = doc.root;
  Scenario s;
  s.path = doc.path;
  s.name = doc.name;
  s.description = root.get_string("description", "");
  s.seed = static_cast<std::uint64_t>(root.get_int("seed", 1, io::Range::non_negative()));
  s.duration_s = root.get_double("duration_s", io::Range{0.0, 1e6, true, false});

  s.vehicle_path = root.get_path("vehicle");
  s.vehicle = model::load_vehicle_params(s.vehicle_path);
  s.camera_path = root.get_path("camera");
  s.cameras.push_back(vision::load_camera_file(s.camera_path));
  s.controller_path = root.get_path("controller");
  s.estimator_path = root.get_path("estimator");
  s.ekf = estimation::load_ekf_params(s.estimator_path);
  if (root.has("map")) s.map_path = root.get_path("map");

  s.world = sim::parse_world_spec(root.at("world"));
  if (const auto n = root.find("plant")) s.plant = sim::parse_plant_params(*n);
  if (const auto n = root.find("current")) s.current = sim::parse_ocean_current_params(*n);
  if (const auto n = root.find("disturbances")) s.disturbances = sim::parse_disturbance_params(*n);
  s.sensors = sim::parse_sensor_params(root.at("sensors"));
  s.camera_sim = sim::parse_camera_sim_params(root.at("camera_sim"));
  if (const auto n = root.find("detector")) s.detector = vision::parse_tag_detector_params(*n);
  // localizer / map_builder: a path to a file with that top-level key, or the section inline.
  if (const auto n = root.find("localizer")) {
    s.localizer = n->is_scalar() ? mapping::load_localizer_params(root.get_path("localizer").string())
                                 : mapping::parse_localizer_params(*n);
  }
  if (const auto n = root.find("map_builder")) {
    s.map_builder = n->is_scalar() ? mapping::load_map_builder_params(root.get_path("map_builder").string())
                                   : mapping::parse_map_builder_params(*n);
  }
  // The map's gauge: a reference tag whose pose was surveyed when the tags were mounted. In SIL the
  // survey is taken as exact, so the pose is the world's placement of that id; everything else in
  // the map comes from the recorded detections.
  if (const auto n = root.find("map_reference_tag")) {
    const int id = n->get_int("id", io::Range::non_negative());
    n->expect_done();
    const sim::TagPlacement* found = nullptr;
    for (const auto& t : s.world.tags) {
      if (t.id == id) found = &t;
    }
    if (!found) n->fail("id", "tag " + std::to_string(id) + " is not placed in the world");
    s.map_builder.reference_tag_id = id;
    s.map_builder.T_map_reference_tag = found->T_W_tag;
  }
  // Tag sizes are a property of the printed tags: the builder is told every placed tag's size.
  s.map_builder.tag_sizes_m.clear();
  for (const auto& t : s.world.tags) s.map_builder.tag_sizes_m.emplace_back(t.id, t.size_m);
  s.mission = planning::parse_mission_params(root.at("mission"));
  if (const auto n = root.find("rates")) {
    s.rates.control_hz = n->get_double("control_hz", s.rates.control_hz, io::Range{1.0, 1000.0, false, false});
    n->expect_done();
  }
  s.initial = parse_initial(root.at("initial_state"));
  if (const auto n = root.find("evaluation")) s.evaluation = parse_evaluation(*n);
  if (const auto n = root.find("survey")) s.survey = parse_survey(*n);
  root.mark_used("name");
  root.expect_done();

  // Cross-section checks that no single parser can make.
  const auto& cam = s.cameras.front().intrinsics();
  if (cam.width_px <= 0 || cam.height_px <= 0) root.fail("camera", "camera has no resolution");
  const double plant_hz = s.plant.rate_hz;
  if (s.rates.control_hz > plant_hz) root.fail("rates", "control_hz must not exceed the plant rate");
  return s;
}

}  // namespace netpen::mission
