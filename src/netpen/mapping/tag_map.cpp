#include "netpen/mapping/tag_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "netpen/core/frames.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::mapping {

const MapTag* TagMap::find(int id) const {
  for (const auto& b : bodies) {
    for (const auto& t : b.tags) {
      if (t.id == id) return &t;
    }
  }
  return nullptr;
}

std::size_t TagMap::tag_count() const {
  std::size_t n = 0;
  for (const auto& b : bodies) n += b.tags.size();
  return n;
}

std::vector<MapTag> TagMap::all_tags() const {
  std::vector<MapTag> out;
  for (const auto& b : bodies) out.insert(out.end(), b.tags.begin(), b.tags.end());
  return out;
}

void TagMap::validate() const {
  std::map<int, std::string> seen;
  for (const auto& b : bodies) {
    for (const auto& t : b.tags) {
      const std::string where = "body '" + b.name + "' tag " + std::to_string(t.id);
      if (t.id < 0) throw std::invalid_argument(where + ": negative id");
      if (!(t.size_m > 0.0) || !std::isfinite(t.size_m)) throw std::invalid_argument(where + ": size must be > 0");
      if (!t.X_WT.matrix().allFinite()) throw std::invalid_argument(where + ": non-finite pose");
      const auto [it, inserted] = seen.emplace(t.id, b.name);
      if (!inserted) throw std::invalid_argument(where + ": duplicate id (also in body '" + it->second + "')");
    }
  }
}

namespace {

// A rotation vector longer than pi (plus rounding slack) is not the canonical log of a rotation;
// a file holding one was most likely written in another convention (degrees, a quaternion part).
constexpr double kMaxRotationNorm = 3.14159265358979323846 + 1e-6;

Eigen::Vector3d read_xyz(const io::YamlNode& n, const io::Range& range = io::Range::any()) {
  if (!n.is_map()) n.fail("expected a map {x, y, z}");
  const Eigen::Vector3d v(n.get_double("x", range), n.get_double("y", range), n.get_double("z", range));
  n.expect_done();
  return v;
}

// TagSLAM pose: {position, rotation[, position_noise, rotation_noise]}; returned in the file's frame.
struct FilePose {
  Pose3 T = Pose3::Identity();
  std::optional<Eigen::Vector3d> position_noise, rotation_noise;
};

FilePose read_pose(const io::YamlNode& n) {
  if (!n.is_map()) n.fail("expected a map {position, rotation}");
  FilePose out;
  const Eigen::Vector3d p = read_xyz(n.at("position"));
  const io::YamlNode rn = n.at("rotation");
  const Eigen::Vector3d r = read_xyz(rn);
  if (r.norm() > kMaxRotationNorm) {
    rn.fail("malformed rotation: a rotation vector (axis * angle in rad) has norm <= pi, found " +
            std::to_string(r.norm()));
  }
  out.T = make_pose(so3_exp(r), p);
  if (auto pn = n.find("position_noise")) out.position_noise = read_xyz(*pn, io::Range::non_negative());
  if (auto rnn = n.find("rotation_noise")) out.rotation_noise = read_xyz(*rnn, io::Range::non_negative());
  n.expect_done();
  return out;
}

// tagslam_noise: position_noise is in the tag's own frame (TagSLAM's convention, GTSAM's local
// coordinates), as in any file without netpen's header; netpen's own files state it on the map's axes.
MapTag read_tag(const io::YamlNode& n, std::optional<double> default_size, const Pose3& X_EK, bool tagslam_noise) {
  if (!n.is_map()) n.fail("expected a tag map {id, size, pose}");
  MapTag t;
  t.id = n.get_int("id", io::Range::non_negative());
  if (n.has("size")) {
    t.size_m = n.get_double("size", io::Range::positive());
  } else if (default_size) {
    t.size_m = *default_size;
  } else {
    n.fail("size", "missing required key (and the body has no default_tag_size)");
  }
  const FilePose fp = read_pose(n.at("pose"));
  const Pose3 X_ET = X_EK * fp.T;
  t.X_WT = object_pose_enu_to_ned(X_ET);
  if (fp.position_noise) {
    Eigen::Vector3d sigma_E = *fp.position_noise;
    if (tagslam_noise) {
      const Eigen::Matrix3d R = X_ET.linear();
      const Eigen::Matrix3d cov_E = R * fp.position_noise->cwiseAbs2().asDiagonal() * R.transpose();
      sigma_E = cov_E.diagonal().cwiseMax(0.0).cwiseSqrt();
    }
    t.position_sigma_m = (R_EW() * sigma_E).cwiseAbs();
  }
  if (fp.rotation_noise) t.rotation_sigma_rad = *fp.rotation_noise;  // tag frame: unchanged
  t.has_sigma = fp.position_noise && fp.rotation_noise;
  if (auto q = n.find("quality")) {
    if (!q->is_map()) q->fail("expected a map {observations, reprojection_rms_px}");
    t.observations = q->get_int("observations", 0, io::Range::non_negative());
    t.reprojection_rms_px = q->get_double("reprojection_rms_px", 0.0, io::Range::non_negative());
    q->expect_done();
  }
  n.expect_done();
  return t;
}

TagMap parse_root(const io::YamlNode& root, bool tagslam_noise) {
  if (!root.is_map()) root.fail("expected a map with key 'bodies'");
  TagMap map;
  const io::YamlNode bodies = root.at("bodies");
  if (!bodies.is_sequence()) bodies.fail("expected a list of bodies (- name: {...})");
  std::map<int, int> id_line;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const io::YamlNode entry = bodies[i];
    if (!entry.is_map() || entry.keys().size() != 1) entry.fail("expected a single-key map '- body_name: {...}'");
    MapBody body;
    body.name = entry.keys().front();
    const io::YamlNode b = entry.at(body.name);
    if (!b.is_map()) b.fail("expected a body map");
    // A moving body (TagSLAM writes its camera rig as one, with default_tag_size 0 and no tags) is
    // read and kept tagless: its tags would not be fixed in the map.
    body.is_static = b.get_bool("is_static", true);
    const std::string type = b.get_enum("type", {"simple"}, "simple");
    (void)type;
    std::optional<double> default_size;
    if (b.has("default_tag_size")) {
      const double d = b.get_double("default_tag_size", io::Range::non_negative());
      if (d > 0) default_size = d;  // 0: none (TagSLAM writes 0 for a body without a default)
    }
    Pose3 X_EK = Pose3::Identity();
    if (auto bp = b.find("pose")) X_EK = read_pose(*bp).T;
    if (auto tags = b.find("tags"); tags && !tags->raw().IsNull()) {
      if (!tags->is_sequence()) tags->fail("expected a list of tags");
      if (!body.is_static && tags->size() > 0) {
        tags->fail("a moving body (is_static: false) carries tags: netpen maps hold static tags only");
      }
      for (std::size_t k = 0; k < tags->size(); ++k) {
        const io::YamlNode tn = (*tags)[k];
        MapTag t = read_tag(tn, default_size, X_EK, tagslam_noise);
        const auto [it, inserted] = id_line.emplace(t.id, tn.line());
        if (!inserted) {
          tn.fail("id", "duplicate tag id " + std::to_string(t.id) + " (first defined at line " +
                            std::to_string(it->second) + ")");
        }
        body.tags.push_back(t);
      }
    }
    b.expect_done();
    entry.expect_done();
    map.bodies.push_back(std::move(body));
  }
  root.expect_done();
  if (map.tag_count() == 0) bodies.fail("the map holds no tags: nothing to localize against");
  return map;
}

constexpr const char* kHeader = "# netpen tag map";
constexpr const char* kEndLine = "# end of netpen tag map: ";

// What truncation leaves detectable in a poses.yaml (the schema has no count or end marker): a
// cut inside a line leaves no final newline (a number cut mid-digits still parses), checked before
// parsing; a cut inside a tag leaves a required key missing (the parser reports it). A cut between
// two tags is only detectable through netpen's own end line, which files with netpen's header must
// carry (checked after parsing, against the tags read).
void check_ends_with_newline(const std::string& text, const std::string& source) {
  if (text.empty() || text.back() == '\n') return;
  const auto lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  throw io::ConfigError(source + ":" + std::to_string(lines + 1) +
                        ": the file ends inside a line (truncated?): a tag map ends with a newline");
}

void check_end_line(const std::string& text, const std::string& source, std::size_t tags) {
  if (text.rfind(kHeader, 0) != 0) return;  // not written by netpen (e.g. TagSLAM): no end line
  const auto lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  const std::size_t last = text.size() >= 2 ? text.rfind('\n', text.size() - 2) : std::string::npos;
  const std::string end = text.substr(last == std::string::npos ? 0 : last + 1);
  std::size_t declared = 0;
  int consumed = 0;
  if (end.rfind(kEndLine, 0) != 0 ||
      std::sscanf(end.c_str() + std::strlen(kEndLine), "%zu tags%n", &declared, &consumed) != 1 || consumed == 0) {
    throw io::ConfigError(source + ":" + std::to_string(lines) + ": no end line '" + kEndLine +
                          "N tags' after the last tag (truncated?); netpen writes one in every map");
  }
  if (declared != tags) {
    throw io::ConfigError(source + ":" + std::to_string(lines) + ": the end line declares " +
                          std::to_string(declared) + " tags, the file holds " + std::to_string(tags) +
                          " (truncated or edited?)");
  }
}

void write_xyz(std::ostringstream& os, const std::string& indent, const std::string& key, const Eigen::Vector3d& v) {
  os << indent << key << ":\n"
     << indent << "  x: " << v.x() << "\n"
     << indent << "  y: " << v.y() << "\n"
     << indent << "  z: " << v.z() << "\n";
}

}  // namespace

TagMap load_tag_map(const std::filesystem::path& path) {
  const io::YamlNode root = io::YamlNode::load_file(path);  // a missing, unreadable or malformed file
  const std::string text = io::read_file(path);
  check_ends_with_newline(text, path.string());
  TagMap map = parse_root(root, text.rfind(kHeader, 0) != 0);
  check_end_line(text, path.string(), map.tag_count());
  return map;
}

TagMap parse_tag_map(const std::string& yaml_text, const std::string& source_name) {
  check_ends_with_newline(yaml_text, source_name);
  TagMap map = parse_root(io::YamlNode::parse_string(yaml_text, source_name), yaml_text.rfind(kHeader, 0) != 0);
  check_end_line(yaml_text, source_name, map.tag_count());
  return map;
}

std::string format_tag_map(const TagMap& map) {
  map.validate();
  std::ostringstream os;
  os << std::setprecision(12);
  os << "# netpen tag map (TagSLAM poses.yaml schema). Frame: ENU map (x east, y north, z up);\n"
        "# rotation = rotation vector (rad) of R_ET (tag T in this file's ENU map frame E); *_noise = 1-sigma (m, rad).\n"
        "# quality = netpen extension: observations used and corner reprojection RMS (px).\n";
  os << "bodies:\n";
  for (const auto& b : map.bodies) {
    os << "  - " << b.name << ":\n";
    os << "      is_static: " << (b.is_static ? "true" : "false") << "\n";
    os << "      type: simple\n";
    os << "      tags:\n";
    for (const auto& t : b.tags) {
      const Pose3 T_enu = object_pose_ned_to_enu(t.X_WT);
      const std::string ind = "            ";
      os << "        - id: " << t.id << "\n";
      os << "          size: " << t.size_m << "\n";
      os << "          pose:\n";
      write_xyz(os, ind, "position", T_enu.translation());
      write_xyz(os, ind, "rotation", so3_log(T_enu.linear()));
      if (t.has_sigma) {
        write_xyz(os, ind, "position_noise", (R_EW() * t.position_sigma_m).cwiseAbs());
        write_xyz(os, ind, "rotation_noise", t.rotation_sigma_rad);
      }
      os << "          quality:\n";
      os << "            observations: " << t.observations << "\n";
      os << "            reprojection_rms_px: " << t.reprojection_rms_px << "\n";
    }
  }
  os << kEndLine << map.tag_count() << " tags\n";  // a comment to TagSLAM; checked by load_tag_map
  return os.str();
}

void save_tag_map(const TagMap& map, const std::filesystem::path& path) {
  io::write_file_atomic(path, format_tag_map(map));
}

}  // namespace netpen::mapping
