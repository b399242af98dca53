#include "netpen/tagslam/project.hpp"

#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <string>

#include <Eigen/Geometry>

namespace netpen::tagslam {

namespace {

using io::Range;
using io::YamlNode;

std::string where(const YamlNode& n, const std::string& key) {
  return n.file().string() + ":" + std::to_string(n.line()) + ": " +
         (n.key_path().empty() ? key : n.key_path() + "." + key);
}

// {x, y, z} map.
Eigen::Vector3d xyz(const YamlNode& n, const Range& r = Range::any()) {
  if (!n.is_map()) n.fail("expected a map {x, y, z}");
  const Eigen::Vector3d v(n.get_double("x", r), n.get_double("y", r), n.get_double("z", r));
  n.expect_done();
  return v;
}

// A noise: a number (all three axes) or {x, y, z}; positive.
Eigen::Vector3d noise(const YamlNode& parent, const std::string& key, double fallback) {
  const auto n = parent.find(key);
  if (!n) return Eigen::Vector3d::Constant(fallback);
  if (n->is_scalar()) return Eigen::Vector3d::Constant(n->as_double(Range::positive()));
  return xyz(*n, Range::positive());
}

Pose3 pose_of_rotation_vector(const Eigen::Vector3d& r, const Eigen::Vector3d& p) {
  Pose3 X = Pose3::Identity();
  const double a = r.norm();
  X.linear() = a > 0 ? Eigen::AngleAxisd(a, r / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
  X.translation() = p;
  return X;
}

// Decimal seconds (TagSLAM writes them as strings or numbers) to integer ns, without a double's rounding.
Time parse_stamp(const YamlNode& n) {
  const std::string s = n.as_string();
  const auto dot = s.find('.');
  const std::string sec = s.substr(0, dot);
  std::string frac = dot == std::string::npos ? "" : s.substr(dot + 1);
  bool ok = !sec.empty() && sec.find_first_not_of("0123456789") == std::string::npos &&
            frac.find_first_not_of("0123456789") == std::string::npos && frac.size() <= 9;
  if (!ok) n.fail("expected a time in seconds, e.g. 1527206556.891942748, got '" + s + "'");
  frac.resize(9, '0');
  return static_cast<Time>(std::strtoll(sec.c_str(), nullptr, 10)) * 1000000000LL +
         static_cast<Time>(std::strtoll(frac.c_str(), nullptr, 10));
}

std::vector<int> id_list(const YamlNode& n) {
  std::vector<int> ids;
  if (n.raw().IsNull()) return ids;
  if (!n.is_sequence()) n.fail("expected a list of tag ids");
  for (std::size_t i = 0; i < n.size(); ++i) ids.push_back(n[i].as_int(Range::closed(0, 1e9)));
  return ids;
}

// Keys a TagSLAM body may carry that netpen reads without using.
const std::set<std::string> kBodyNoteKeys = {"publish_covariance"};

// A moving body's odometry keys (TagSLAM's names and defaults: body.cpp reads the acceleration
// bounds from the old key names first, max = 10 x min).
std::optional<OdomSpec> parse_odom(const YamlNode& n, bool is_static) {
  const auto topic = n.find("odom_topic");
  static const char* const kKeys[] = {"odom_frame_id", "odom_acceleration", "odom_angular_acceleration",
                                      "odom_acceleration_noise_min", "odom_acceleration_noise_max",
                                      "odom_angular_acceleration_noise_min", "odom_angular_acceleration_noise_max",
                                      "odom_translation_noise", "odom_rotation_noise", "T_body_odom"};
  if (!topic || topic->raw().IsNull() || (topic->raw().IsScalar() && topic->as_string().empty())) {
    for (const char* k : kKeys) {
      if (n.has(k)) n.mark_used(k);
    }
    if (topic) n.mark_used("odom_topic");
    return std::nullopt;
  }
  if (is_static) n.fail("odom_topic", "odometry on a static body (only a moving body has odometry)");
  OdomSpec o;
  o.topic = n.get_string("odom_topic");
  o.line = topic->line();
  o.frame_id = n.get_string("odom_frame_id", "");
  if (const auto t = n.find("T_body_odom")) o.T_body_odom = parse_noisy_pose(*t, 1.0, 1.0).X;
  o.translation_noise_m = n.get_double("odom_translation_noise", -1.0, Range::closed(-1e9, 1e9));
  o.rotation_noise_rad = n.get_double("odom_rotation_noise", -1.0, Range::closed(-1e9, 1e9));
  const double a_old = n.get_double("odom_acceleration", 5.0, Range::positive());
  const double w_old = n.get_double("odom_angular_acceleration", 5.0, Range::positive());
  o.acceleration_noise_min = n.get_double("odom_acceleration_noise_min", a_old, Range::positive());
  o.angular_acceleration_noise_min = n.get_double("odom_angular_acceleration_noise_min", w_old, Range::positive());
  o.acceleration_noise_max =
      n.get_double("odom_acceleration_noise_max", 10.0 * o.acceleration_noise_min, Range::positive());
  o.angular_acceleration_noise_max =
      n.get_double("odom_angular_acceleration_noise_max", 10.0 * o.angular_acceleration_noise_min, Range::positive());
  if (o.acceleration_noise_max < o.acceleration_noise_min) {
    n.fail("odom_acceleration_noise_max", "below odom_acceleration_noise_min");
  }
  if (o.angular_acceleration_noise_max < o.angular_acceleration_noise_min) {
    n.fail("odom_angular_acceleration_noise_max", "below odom_angular_acceleration_noise_min");
  }
  return o;
}

BodySpec parse_body(const YamlNode& entry, const Project& pr, std::vector<std::string>& notes) {
  if (!entry.is_map() || entry.keys().size() != 1) entry.fail("a body is a map with one key, its name");
  BodySpec b;
  b.name = entry.keys().front();
  const YamlNode n = entry.at(b.name);
  b.line = n.line();
  if (!n.is_map()) n.fail("expected the body's parameters (a map)");
  b.is_static = n.get_bool("is_static");
  b.type = n.get_enum("type", {"simple", "board"}, "simple");
  b.default_tag_size_m = n.get_double("default_tag_size", 0.0, Range::non_negative());
  if (const auto p = n.find("pose")) {
    b.pose = parse_noisy_pose(*p, pr.default_position_noise_m, pr.default_rotation_noise_rad);
  }
  if (const auto ig = n.find("ignore_tags")) b.ignore_tags = id_list(*ig);
  b.odom = parse_odom(n, b.is_static);
  b.max_hamming_distance = n.get_int("max_hamming_distance", 2, Range::closed(0, 1000));
  // TagSLAM's fake odometry: both noises > 0 (its defaults are -1, off); a moving body's only.
  b.fake_odom_translation_noise_m = n.get_double("fake_odom_translation_noise", -1.0, Range::any());
  b.fake_odom_rotation_noise_rad = n.get_double("fake_odom_rotation_noise", -1.0, Range::any());
  if (b.fake_odom()) {
    b.fake_odom_line = n.line();
    if (b.is_static) {
      notes.push_back(where(n, "fake_odom_translation_noise") + ": fake odometry on a static body is not used (TagSLAM "
                                                                "uses it on moving bodies only)");
    }
  }
  for (const std::string& k : n.keys()) {
    if (kBodyNoteKeys.count(k)) n.mark_used(k);
  }
  if (const auto tags = n.find("tags")) {
    if (!tags->raw().IsNull()) {
      if (!tags->is_sequence()) tags->fail("expected a list of tags");
      for (std::size_t i = 0; i < tags->size(); ++i) {
        const YamlNode t = (*tags)[i];
        TagSpec ts;
        ts.id = t.get_int("id", Range::closed(0, 1e9));
        ts.size_m = t.get_double("size", 0.0, Range::non_negative());
        if (const auto p = t.find("pose")) {
          ts.pose = parse_noisy_pose(*p, pr.default_position_noise_m, pr.default_rotation_noise_rad);
        }
        t.expect_done();
        b.tags.push_back(ts);
      }
    }
  }
  if (b.type == "board") {
    const YamlNode bd = n.at("board");
    BoardSpec s;
    s.tag_start_id = bd.get_int("tag_start_id", Range::closed(0, 1e9));
    s.tag_size_m = bd.get_double("tag_size", Range::positive());
    s.tag_bits = bd.get_int("tag_bits", 6, Range::closed(4, 12));
    s.tag_spacing = bd.get_double("tag_spacing", Range::non_negative());
    s.tag_rows = bd.get_int("tag_rows", Range::closed(1, 1000));
    s.tag_columns = bd.get_int("tag_columns", Range::closed(1, 1000));
    s.tag_rotation_noise_rad = bd.get_double("tag_rotation_noise", 0.0, Range::non_negative());
    s.tag_position_noise_m = bd.get_double("tag_position_noise", 0.0, Range::non_negative());
    bd.expect_done();
    b.board = s;
    // TagSLAM's layout: tag (row, col) has id start + row * columns + col, centre
    // (col, row) * size * (1 + spacing) in the board frame, the board's orientation.
    const double d = s.tag_size_m * (1.0 + s.tag_spacing);
    for (int r = 0; r < s.tag_rows; ++r) {
      for (int c = 0; c < s.tag_columns; ++c) {
        TagSpec ts;
        ts.id = s.tag_start_id + r * s.tag_columns + c;
        ts.size_m = s.tag_size_m;
        NoisyPose np;
        np.X = Pose3::Identity();
        np.X.translation() = Eigen::Vector3d(c * d, r * d, 0.0);
        np.position_sigma_m.setConstant(s.tag_position_noise_m);
        np.rotation_sigma_rad.setConstant(s.tag_rotation_noise_rad);
        ts.pose = np;
        b.tags.push_back(ts);
      }
    }
  } else if (n.has("board")) {
    n.fail("board", "a board layout on a body of type 'simple' (set type: board)");
  }
  n.expect_done();
  entry.expect_done();
  return b;
}

// A measured tag point: the tag must be on a static body (TagSLAM's rule) and, but for its centre,
// have a size. false (with a note) for a tag on no body: TagSLAM ignores such a measurement too.
bool measured_point(const YamlNode& m, const std::string& tag_key, const std::string& corner_key, Project& pr,
                    TagPoint* out) {
  out->tag = m.get_int(tag_key, Range::closed(0, 1e9));
  out->corner = m.get_int(corner_key, Range::closed(-1, 3));
  const BodySpec* b = pr.body_of_tag(out->tag);
  if (!b) {
    pr.notes.push_back(where(m, tag_key) + ": tag " + std::to_string(out->tag) +
                       " is on no body: this measurement is ignored (as TagSLAM does)");
    return false;
  }
  if (!b->is_static) {
    m.fail(tag_key, "tag " + std::to_string(out->tag) + " is on body '" + b->name +
                        "', which moves; measured tags must be on static bodies");
  }
  if (out->corner >= 0 && !(pr.tag_size(out->tag) > 0)) {
    m.fail(tag_key, "tag " + std::to_string(out->tag) + " has no size (neither its own nor its body's default_tag_size)");
  }
  return true;
}

Eigen::Vector3d unit_direction(const YamlNode& m) {
  const Eigen::Vector3d d = m.get_vector3("direction");
  // TagSLAM's own tolerance.
  if (!(std::abs(d.norm() - 1.0) <= 1e-5)) m.fail("direction", "must be a unit vector (its norm is " + std::to_string(d.norm()) + ")");
  return d;
}

// TagSLAM's lists of single-key maps: - NAME: {fields}.
template <typename F>
void for_each_named(const YamlNode& list, const char* what, F&& f) {
  if (!list.is_sequence()) list.fail(std::string("expected a list of {NAME: {...}} ") + what);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YamlNode e = list[i];
    if (!e.is_map() || e.keys().size() != 1) e.fail(std::string("expected one {NAME: {...}} ") + what);
    const std::string name = e.keys().front();
    const YamlNode m = e.at(name);
    if (!m.is_map()) m.fail("expected the measurement's fields");
    f(name, m);
    m.expect_done();
    e.expect_done();
  }
}

void parse_measurements(const YamlNode& root, Project& pr) {
  if (const auto dm = root.find("distance_measurements")) {
    for_each_named(*dm, "distance measurement", [&](const std::string& name, const YamlNode& m) {
      DistanceSpec d;
      d.name = name;
      d.line = m.line();
      d.distance_m = m.get_double("distance", Range::positive());
      d.noise_m = m.get_double("noise", Range::positive());
      const bool a = measured_point(m, "tag1", "corner1", pr, &d.a);
      const bool b = measured_point(m, "tag2", "corner2", pr, &d.b);
      if (a && b && d.a.tag == d.b.tag && d.a.corner == d.b.corner) m.fail("corner2", "the same point as tag1/corner1");
      if (a && b) pr.distances.push_back(d);
    });
  }
  if (const auto cm = root.find("coordinate_measurements")) {
    for_each_named(*cm, "coordinate measurement", [&](const std::string& name, const YamlNode& m) {
      CoordinateSpec c;
      c.name = name;
      c.line = m.line();
      c.length_m = m.get_double("length");
      c.noise_m = m.get_double("noise", Range::positive());
      c.direction_E = unit_direction(m);
      if (measured_point(m, "tag", "corner", pr, &c.point)) pr.coordinates.push_back(c);
    });
  }
  if (const auto pm = root.find("plane_measurements")) {
    for_each_named(*pm, "plane measurement", [&](const std::string& name, const YamlNode& m) {
      const double dist = m.get_double("distance");
      const double sigma = m.get_double("noise", Range::positive());
      const Eigen::Vector3d dir = unit_direction(m);
      const YamlNode tags = m.at("tags");
      if (!tags.is_sequence() || tags.size() == 0) tags.fail("expected a non-empty list of tag ids");
      for (std::size_t i = 0; i < tags.size(); ++i) {
        CoordinateSpec c;
        c.name = name + "_tag_" + std::to_string(tags[i].as_int(Range::closed(0, 1e9)));
        c.line = tags[i].line();
        c.length_m = dist;
        c.noise_m = sigma;
        c.direction_E = dir;
        c.point.tag = tags[i].as_int();
        c.point.corner = -1;
        const BodySpec* b = pr.body_of_tag(c.point.tag);
        if (!b) {
          pr.notes.push_back(where(m, "tags") + ": tag " + std::to_string(c.point.tag) +
                             " is on no body: its plane measurement is ignored (as TagSLAM does)");
          continue;
        }
        if (!b->is_static) tags[i].fail("tag " + std::to_string(c.point.tag) + " is on a moving body; measured tags must be on static bodies");
        pr.coordinates.push_back(c);
      }
    });
  }
}

void parse_tagslam_yaml(const std::filesystem::path& path, Project& pr) {
  const YamlNode root = YamlNode::load_file(path);
  if (!root.is_map()) root.fail("expected TagSLAM's tagslam.yaml (a map with `bodies:`)");
  if (const auto tp = root.find("tagslam_parameters")) {
    // TagSLAM's optimiser settings: netpen's own (config/mapping/map-builder.yaml) apply instead, but
    // for use_approximate_sync and sync_queue_size (which messages make a frame), max_hamming_distance and
    // pixel_noise (the corners' sigma).
    pr.use_approximate_sync = tp->get_bool("use_approximate_sync", false);
    pr.sync_queue_size = tp->get_int("sync_queue_size", 100, Range::closed(1, 1e7));
    pr.max_hamming_distance = tp->get_int("max_hamming_distance", 100, Range::closed(0, 1000));
    pr.pixel_noise_px = tp->get_double("pixel_noise", 1.0, Range::positive());
    for (const std::string& k : tp->keys()) tp->mark_used(k);
    if (tp->has("amnesia")) root.mark_used("amnesia");
  }
  if (const auto bd = root.find("body_defaults")) {
    pr.default_position_noise_m = bd->get_double("position_noise", pr.default_position_noise_m, Range::positive());
    pr.default_rotation_noise_rad = bd->get_double("rotation_noise", pr.default_rotation_noise_rad, Range::positive());
    bd->expect_done();
  }
  pr.default_body = root.get_string("default_body", "");
  if (root.has("amnesia")) {
    if (root.get_bool("amnesia")) {
      pr.notes.push_back(where(root, "amnesia") + ": true is ignored (netpen keeps every keyframe)");
    }
  }
  const YamlNode bodies = root.at("bodies");
  if (!bodies.is_sequence() || bodies.size() == 0) bodies.fail("expected a non-empty list of bodies");
  std::set<std::string> names;
  std::map<int, std::string> owner;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    BodySpec b = parse_body(bodies[i], pr, pr.notes);
    if (!names.insert(b.name).second) bodies[i].fail("body '" + b.name + "' is defined twice");
    for (const TagSpec& t : b.tags) {
      const auto [it, fresh] = owner.emplace(t.id, b.name);
      if (!fresh) bodies[i].fail("tag " + std::to_string(t.id) + " is on body '" + it->second + "' and on '" + b.name + "'");
    }
    pr.bodies.push_back(std::move(b));
  }
  if (!pr.default_body.empty() && !names.count(pr.default_body)) {
    root.fail("default_body", "no body is named '" + pr.default_body + "'");
  }
  if (const BodySpec* db = pr.body(pr.default_body); db && !(db->default_tag_size_m > 0)) {
    root.fail("default_body", "body '" + db->name + "' is the default body and needs a default_tag_size > 0");
  }
  if (const auto sq = root.find("squash")) {
    if (!sq->is_sequence()) sq->fail("expected a list of {time, tags}");
    for (std::size_t i = 0; i < sq->size(); ++i) {
      const YamlNode e = (*sq)[i];
      Squash s;
      s.stamp = parse_stamp(e.at("time"));
      s.tags = id_list(e.at("tags"));
      e.expect_done();
      pr.squash.push_back(s);
    }
  }
  if (const auto rm = root.find("tag_id_remap")) {
    if (!rm->is_sequence()) rm->fail("expected a list of {id, remaps: [{remap_id, start_time, end_time}]}");
    for (std::size_t i = 0; i < rm->size(); ++i) {
      const YamlNode e = (*rm)[i];
      const int id = e.get_int("id", Range::closed(0, 1e9));
      const YamlNode rs = e.at("remaps");
      if (!rs.is_sequence()) rs.fail("expected a list of {remap_id, start_time, end_time}");
      for (std::size_t j = 0; j < rs.size(); ++j) {
        const YamlNode r = rs[j];
        Remap m;
        m.id = id;
        m.remap_id = r.get_int("remap_id", Range::closed(0, 1e9));
        m.start = parse_stamp(r.at("start_time"));
        m.end = parse_stamp(r.at("end_time"));
        m.camera = r.get_string("camera", "");
        if (m.end < m.start) r.fail("end_time", "before start_time");
        r.expect_done();
        pr.remaps.push_back(m);
      }
      e.expect_done();
    }
  }
  parse_measurements(root, pr);
  root.expect_done();
}

void parse_cameras(const std::filesystem::path& cams_path, const std::filesystem::path& poses_path, Project& pr) {
  const YamlNode cams = YamlNode::load_file(cams_path);
  if (!cams.is_map() || cams.keys().empty()) cams.fail("expected a Kalibr-style camchain (cam0, cam1, ...)");
  const auto names = cams.keys();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] != "cam" + std::to_string(i)) {
      cams.fail(names[i], "expected cam" + std::to_string(i) + " here (cameras are cam0, cam1, ... in order)");
    }
  }
  const YamlNode poses = YamlNode::load_file(poses_path);
  if (!poses.raw().IsNull() && !poses.is_map()) poses.fail("expected camera poses (cam0: {pose: ...}, ...)");
  for (const std::string& name : names) {
    // The intrinsics through netpen's Kalibr loader (which accepts TagSLAM's keys).
    CameraSpec c(vision::parse_camera(cams, name));
    c.name = name;
    const YamlNode e = cams.at(name);
    c.tagtopic = e.get_string("tagtopic");
    c.rig_body = e.get_string("rig_body");
    const BodySpec* rb = pr.body(c.rig_body);
    if (!rb) e.fail("rig_body", "no body is named '" + c.rig_body + "' in " + pr.tagslam_yaml.string());
    if (rb->is_static) e.fail("rig_body", "body '" + c.rig_body + "' is static; a camera rig moves (is_static: false)");
    if (e.get_double("wiggle_rotation", 0.0, Range::non_negative()) > 0) {
      pr.notes.push_back(where(e, "wiggle_rotation") + ": extrinsics are held constant over time (no wiggle)");
    }
    e.mark_used("wiggle_translation");
    Pose3 X = Pose3::Identity();
    if (poses.is_map() && poses.has(name)) {
      const YamlNode pe = poses.at(name);
      const YamlNode pp = pe.at("pose");
      const Eigen::Vector3d p = xyz(pp.at("position"));
      const Eigen::Vector3d r = xyz(pp.at("rotation"));
      if (r.norm() > M_PI + 1e-6) pp.fail("rotation", "a rotation vector of norm > pi (degrees?)");
      X = pose_of_rotation_vector(r, p);
      c.X_rig_cam = X;
      if (pp.has("R")) {
        const auto R = pp.get_doubles("R", 36);
        for (int k = 0; k < 36; ++k) c.sqrt_information(k / 6, k % 6) = R[static_cast<std::size_t>(k)];
        if (c.sqrt_information.determinant() == 0.0) pp.fail("R", "singular (R is the square root of the inverse covariance)");
      } else {
        c.sqrt_information = Eigen::Matrix<double, 6, 6>::Identity() * 1e3;
      }
      pp.expect_done();
      pe.expect_done();
    }
    c.model = vision::CameraModel(c.model.intrinsics(), X);
    pr.cameras.push_back(std::move(c));
  }
  if (poses.is_map()) {
    for (const std::string& k : poses.keys()) {
      if (!cams.has(k)) poses.fail(k, "no camera '" + k + "' in " + cams_path.string());
    }
  }
  if (!pr.cameras.front().X_rig_cam) {
    cams.fail("cam0", "camera_poses.yaml must give cam0's pose (camera 0 defines the rig)");
  }
}

}  // namespace

NoisyPose parse_noisy_pose(const io::YamlNode& node, double default_position_noise_m, double default_rotation_noise_rad) {
  if (!node.is_map()) node.fail("expected a pose {position, rotation, position_noise, rotation_noise}");
  NoisyPose np;
  const Eigen::Vector3d p = xyz(node.at("position"));
  const Eigen::Vector3d r = xyz(node.at("rotation"));
  if (r.norm() > M_PI + 1e-6) node.fail("rotation", "a rotation vector (rad) of norm > pi (degrees?)");
  np.X = pose_of_rotation_vector(r, p);
  np.position_sigma_m = noise(node, "position_noise", default_position_noise_m);
  np.rotation_sigma_rad = noise(node, "rotation_noise", default_rotation_noise_rad);
  node.expect_done();
  return np;
}

const BodySpec* Project::body(const std::string& name) const {
  for (const auto& b : bodies) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

const BodySpec* Project::body_of_tag(int id) const {
  for (const auto& b : bodies) {
    for (const auto& t : b.tags) {
      if (t.id == id) return &b;
    }
  }
  return body(default_body);
}

double Project::tag_size(int id) const {
  for (const auto& b : bodies) {
    for (const auto& t : b.tags) {
      if (t.id == id) return t.size_m > 0 ? t.size_m : b.default_tag_size_m;
    }
  }
  const BodySpec* d = body(default_body);
  return d ? d->default_tag_size_m : 0.0;
}

Project load_project(const std::filesystem::path& dir) {
  Project pr;
  pr.dir = dir;
  pr.tagslam_yaml = dir / "tagslam.yaml";
  pr.cameras_yaml = dir / "cameras.yaml";
  pr.camera_poses_yaml = dir / "camera_poses.yaml";
  for (const auto& f : {pr.tagslam_yaml, pr.cameras_yaml, pr.camera_poses_yaml}) {
    if (!std::filesystem::is_regular_file(f)) {
      throw io::ConfigError(f.string() + ": missing: a TagSLAM project holds tagslam.yaml, cameras.yaml and camera_poses.yaml");
    }
  }
  parse_tagslam_yaml(pr.tagslam_yaml, pr);
  parse_cameras(pr.cameras_yaml, pr.camera_poses_yaml, pr);
  for (const auto& b : pr.bodies) {
    for (const auto& t : b.tags) {
      if (!(pr.tag_size(t.id) > 0)) {
        throw io::ConfigError(pr.tagslam_yaml.string() + ":" + std::to_string(b.line) + ": bodies." + b.name +
                              ": tag " + std::to_string(t.id) + " has no size and the body no default_tag_size");
      }
    }
  }
  return pr;
}

Eigen::Vector3d tag_point_in_tag(const TagPoint& p, double size_m) {
  if (p.corner < 0) return Eigen::Vector3d::Zero();
  static constexpr double kSigns[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};  // TagSLAM's corner order
  const double h = 0.5 * size_m;
  return {kSigns[p.corner][0] * h, kSigns[p.corner][1] * h, 0.0};
}

}  // namespace netpen::tagslam
