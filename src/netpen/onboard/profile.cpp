#include "netpen/onboard/profile.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/io/config_paths.hpp"
#include "netpen/io/installation.hpp"
#include "netpen/io/world_io.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/planning/net_boundary.hpp"

namespace netpen::onboard {
namespace {

// `reference_tag: {id, position_m, rpy_deg | rotation}`: the pose layout of io::parse_mount_pose,
// here with a required position and exactly one of the two rotations. `rotation` (3x3 row-major)
// carries a surveyed (or computed) rotation bit for bit, where ZYX degrees need not.
MapSetup::ReferenceTag parse_reference_tag(const io::YamlNode& n) {
  MapSetup::ReferenceTag r;
  r.id = n.get_int("id", io::Range::closed(0, 2e9));
  if (!n.has("position_m")) n.fail("position_m", "required: the surveyed position of the tag (NED map frame, m)");
  if (n.has("rpy_deg") == n.has("rotation")) n.fail("give exactly one of 'rpy_deg' or 'rotation'");
  r.X_WT = io::parse_mount_pose(n);
  if (!(r.X_WT.translation().cwiseAbs().maxCoeff() <= 1e7)) n.fail("position_m", "beyond 1e7 m");
  n.expect_done();
  return r;
}

MapSetup parse_map_setup(const io::YamlNode& n) {
  MapSetup s;
  s.tag_size_m = n.get_double("tag_size_m", 0.0, io::Range{0.0, 5.0, true, false});
  if (const auto sizes = n.find("tag_sizes_m")) s.tag_sizes_m = mapping::parse_tag_sizes(*sizes);
  if (const auto ref = n.find("reference_tag")) s.reference_tag = parse_reference_tag(*ref);
  if (const auto ids = n.find("net_tag_ids")) {
    if (!ids->is_sequence()) ids->fail("must be a list of tag ids");
    std::set<int> seen;
    for (std::size_t i = 0; i < ids->size(); ++i) {
      const int id = (*ids)[i].as_int(io::Range::closed(0, 2e9));
      if (!seen.insert(id).second) (*ids)[i].fail("tag " + std::to_string(id) + " is listed twice");
      s.net_tag_ids.push_back(id);
    }
  }
  s.net_tag_offset_m = n.get_double("net_tag_offset_m", 0.0, io::Range::closed(-1.0, 1.0));
  n.expect_done();
  return s;
}

// The installation facts override what the map builder's own file says.
void apply_map_setup(const MapSetup& s, mapping::MapBuilderParams* p) {
  if (s.tag_size_m > 0.0) p->default_tag_size_m = s.tag_size_m;
  for (const auto& [id, size] : s.tag_sizes_m) {
    auto it = std::find_if(p->tag_sizes_m.begin(), p->tag_sizes_m.end(), [id = id](const auto& e) { return e.first == id; });
    if (it != p->tag_sizes_m.end()) {
      it->second = size;
    } else {
      p->tag_sizes_m.emplace_back(id, size);
    }
  }
  if (s.reference_tag) {
    p->reference_tag_id = s.reference_tag->id;
    p->T_map_reference_tag = s.reference_tag->X_WT;
  }
}

// The sensors each profile needs mounted in its installation.
std::vector<std::string> required_frames(const OnboardProfile& o) {
  std::vector<std::string> required{"imu", "depth"};
  for (std::size_t i = 0; i < o.cameras.size(); ++i) required.push_back("camera" + std::to_string(i));
  if (o.ekf.dvl.enabled) required.emplace_back("dvl");
  return required;
}

// Mounts the cameras and the EKF's sensors where o->installation puts them. Returns the index of a
// camera whose file contradicts its installation frame, or -1.
int mount_sensors(OnboardProfile* o) {
  const io::Installation& inst = o->installation;
  for (std::size_t i = 0; i < o->cameras.size(); ++i) {
    const auto mounted = vision::mount_on_body(o->cameras[i], inst.X_B("camera" + std::to_string(i)));
    if (!mounted) return static_cast<int>(i);
    o->cameras[i] = *mounted;
  }
  o->ekf.imu.X_BI = inst.X_B("imu");
  o->ekf.depth.p_BP_m = inst.X_B("depth").translation();
  if (inst.has("dvl")) o->ekf.dvl.X_BD = inst.X_B("dvl");
  o->ekf.rig_pose.X_BG = Pose3::Identity();  // the localizer's rig is the body
  return -1;
}

// The installation is the one place for mounts: the camera file may repeat camera0's mount but not
// contradict it, and the estimator file must not state any.
void apply_installation(const io::YamlNode& root, OnboardProfile* o) {
  o->installation_path = io::existing_file(root, "installation");
  o->installation = io::Installation::load(o->installation_path, required_frames(*o));
  const auto identity = [](const Pose3& X) { return X.matrix() == Pose3::Identity().matrix(); };
  const estimation::EkfParams& e = o->ekf;
  if (!identity(e.imu.X_BI) || !identity(e.dvl.X_BD) || !identity(e.rig_pose.X_BG) ||
      !e.depth.p_BP_m.isZero(0.0)) {
    root.fail("estimator", o->estimator_path.string() +
                               " states a sensor mount (imu.T_body_imu, depth.lever_arm_B_m, dvl.T_body_dvl or "
                               "rig_pose.T_body_rig): mounts belong to the installation file " +
                               o->installation_path.string() + "; remove them from the estimator file");
  }
  const int bad = mount_sensors(o);
  if (bad >= 0) {
    const std::string name = "camera" + std::to_string(bad);
    root.fail("camera", o->camera_path.string() + ": its netpen_T_rig_camera contradicts the installation's " + name +
                            " (" + o->installation_path.string() + "); remove it from the camera file or make them agree");
  }
}

}  // namespace

StackParams parse_stack_params(const io::YamlNode& node) {
  StackParams p;
  p.control_hz = node.get_double("control_hz", p.control_hz, io::Range{0.0, 1000.0, true, false});
  p.gravity_hint_time_constant_s =
      node.get_double("gravity_hint_time_constant_s", p.gravity_hint_time_constant_s, io::Range::non_negative());
  p.saturation_time_constant_s =
      node.get_double("saturation_time_constant_s", p.saturation_time_constant_s, io::Range::positive());
  p.saturation_level = node.get_double("saturation_level", p.saturation_level, io::Range{0.0, 1.0, true, false});
  p.max_pending_frames = node.get_int("max_pending_frames", p.max_pending_frames, io::Range::closed(1, 1e6));
  p.actuation = node.get_enum("actuation", {"allocator", "ardusub_rc"}, "allocator") == "ardusub_rc"
                    ? ActuationPath::kArduSubRc
                    : ActuationPath::kAllocator;
  p.rc_full_stick_us = node.get_double("rc_full_stick_us", p.rc_full_stick_us, io::Range::closed(1.0, 500.0));
  node.expect_done();
  return p;
}

OnboardProfile parse_onboard_profile(const io::YamlNode& root, const std::filesystem::path& path) {
  OnboardProfile o;
  o.path = path;
  o.name = root.get_string("name", path.stem().string());

  o.vehicle_path = io::existing_file(root, "vehicle");
  o.vehicle = model::load_vehicle_params(o.vehicle_path);
  o.camera_path = io::existing_file(root, "camera");
  o.cameras.push_back(vision::load_camera_file(o.camera_path));
  const auto& k = o.cameras.front().intrinsics();
  if (k.width_px <= 0 || k.height_px <= 0) root.fail("camera", "the calibration has no resolution (image_width/height)");
  o.controller_path = io::existing_file(root, "controller");
  o.estimator_path = io::existing_file(root, "estimator");
  o.ekf = estimation::load_ekf_params(o.estimator_path);
  apply_installation(root, &o);

  // localizer / map_builder: a path to a file with that top-level key, or the section inline.
  const io::YamlNode loc = root.at("localizer");
  o.localizer = loc.is_scalar() ? mapping::load_localizer_params(io::existing_file(root, "localizer").string())
                                : mapping::parse_localizer_params(loc);
  const io::YamlNode mb = root.at("map_builder");
  o.map_builder = mb.is_scalar() ? mapping::load_map_builder_params(io::existing_file(root, "map_builder").string())
                                 : mapping::parse_map_builder_params(mb);
  if (const auto n = root.find("map_setup")) o.map_setup = parse_map_setup(*n);
  apply_map_setup(o.map_setup, &o.map_builder);
  if (root.has("map")) o.map_path = root.get_path("map");
  if (root.has("vehicle_link")) o.vehicle_link_path = io::existing_file(root, "vehicle_link");

  o.detector = vision::parse_tag_detector_params(root.at("detector"));
  const io::YamlNode net_node = root.at("net");
  o.net = io::parse_net_spec(net_node);
  if (const auto n = root.find("tank")) o.tank = io::parse_tank_spec(*n);
  const planning::NetBoundary net = [&] {
    try {
      return planning::NetBoundary::from_net_spec(o.net);
    } catch (const planning::PlanningError& e) {
      net_node.fail(e.what());
    }
  }();
  o.mission = planning::parse_mission_params(root.at("mission"), net);
  if (const auto n = root.find("stack")) o.stack = parse_stack_params(*n);
  if (const auto n = root.find("health")) o.health = parse_health_params(*n);
  if (const auto n = root.find("inspection")) o.inspection = parse_inspection_settings(*n);
  if (o.stack.actuation == ActuationPath::kArduSubRc && o.health.thrusters.enabled) {
    root.at("stack").fail("actuation", "ardusub_rc leaves the stack no belief of the motor commands its thruster-health "
                                       "monitor compares with ESC telemetry; set health.thrusters.enabled: false");
  }
  root.expect_done();
  return o;
}

OnboardProfile load_onboard_profile(const std::string& name_or_path) {
  const std::filesystem::path path = io::resolve_config(name_or_path, "onboard");
  return parse_onboard_profile(io::YamlNode::load_file(path), path);
}

void replace_installation(OnboardProfile& profile, const std::filesystem::path& file) {
  OnboardProfile p = profile;
  p.installation_path = file;
  p.installation = io::Installation::load(file, required_frames(p));
  // The cameras as calibrated (unmounted): the new tree mounts them.
  for (auto& c : p.cameras) c = vision::CameraModel(c.intrinsics());
  mount_sensors(&p);  // unmounted cameras cannot contradict
  profile = std::move(p);
}

void replace_camera(OnboardProfile& profile, const vision::CameraModel& calibration, int index) {
  if (index < 0 || static_cast<std::size_t>(index) >= profile.cameras.size())
    throw std::out_of_range("replace_camera: camera " + std::to_string(index) + " is not in the profile");
  const std::string frame = "camera" + std::to_string(index);
  const auto mounted = vision::mount_on_body(calibration, profile.installation.X_B(frame));
  if (!mounted) {
    throw std::invalid_argument("the calibration's netpen_T_rig_camera contradicts the installation's " + frame + " (" +
                                profile.installation_path.string() + ")");
  }
  profile.cameras[static_cast<std::size_t>(index)] = *mounted;
}

}  // namespace netpen::onboard
