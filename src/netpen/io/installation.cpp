#include "netpen/io/installation.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

namespace netpen::io {

Pose3 parse_mount_pose(const YamlNode& n) {
  const Eigen::Vector3d p = n.has("position_m") ? n.get_vector3("position_m") : Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (n.has("rpy_deg") && n.has("rotation")) n.fail("rotation", "give rpy_deg or rotation, not both");
  if (n.has("rpy_deg")) {
    const std::vector<double> rpy = n.get_doubles("rpy_deg", 3, Range::closed(-360.0, 360.0));
    const double k = 3.14159265358979323846 / 180.0;
    R = rotation_from_rpy(rpy[0] * k, rpy[1] * k, rpy[2] * k);
  } else if (n.has("rotation")) {
    const YamlNode rows = n.at("rotation");
    if (!rows.is_sequence() || rows.size() != 3) n.fail("rotation", "must be 3 rows of 3 numbers");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::vector<double> row = rows[i].as_doubles(3, Range::closed(-1.0, 1.0));
      for (std::size_t j = 0; j < 3; ++j) R(static_cast<int>(i), static_cast<int>(j)) = row[j];
    }
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 || R.determinant() < 0.0) {
      n.fail("rotation", "is not a rotation (orthonormal, determinant +1, to 1e-9)");
    }
  }
  return make_pose(R, p);
}

const Pose3& Installation::X_B(const std::string& name) const {
  const auto it = X_B_.find(name);
  if (it == X_B_.end()) throw std::out_of_range("installation " + path_.string() + " has no frame '" + name + "'");
  return it->second;
}

std::vector<std::string> Installation::frames() const {
  std::vector<std::string> v;
  for (const auto& [k, _] : X_B_) v.push_back(k);
  return v;
}

Installation Installation::parse(const YamlNode& root, const std::vector<std::string>& required) {
  Installation inst;
  inst.path_ = root.file();
  const YamlNode frames = root.at("frames");
  if (!frames.is_map()) root.fail("frames", "must be a map of frame name -> {parent, position_m, rpy_deg|rotation}");
  struct Raw {
    std::string parent;  // empty: the root
    Pose3 X_PF = Pose3::Identity();
    YamlNode node;
  };
  std::map<std::string, Raw> raw;
  std::optional<std::string> root_name;
  for (const std::string& name : frames.keys()) {
    const YamlNode f = frames.at(name);
    if (!f.is_map()) frames.fail(name, "must be a map {parent, position_m, rpy_deg|rotation}");
    Raw r{f.get_string("parent", ""), Pose3::Identity(), f};
    if (r.parent.empty()) {
      if (f.has("position_m") || f.has("rpy_deg") || f.has("rotation")) {
        f.fail("the root frame has no parent, so it has no pose: give it a parent or remove the pose");
      }
      if (root_name) f.fail("a second root: '" + name + "' has no parent, and neither has '" + *root_name + "'");
      root_name = name;
    } else {
      r.X_PF = parse_mount_pose(f);
    }
    f.expect_done();
    raw.emplace(name, std::move(r));
  }
  root.expect_done();
  if (!root_name) frames.fail("no root frame (one frame, the body, has no parent)");
  if (*root_name != "body") frames.at(*root_name).fail("the root frame must be called 'body' (B, FRD)");
  // Resolve every frame to the body, walking up its parents; a walk longer than the frame count is a
  // cycle.
  for (const auto& [name, r] : raw) {
    Pose3 X = Pose3::Identity();
    std::string at = name;
    std::size_t steps = 0;
    while (at != *root_name) {
      const auto it = raw.find(at);
      if (it->second.parent != *root_name && raw.find(it->second.parent) == raw.end()) {
        it->second.node.fail("parent", "unknown frame '" + it->second.parent + "'");
      }
      X = it->second.X_PF * X;
      at = it->second.parent;
      if (++steps > raw.size()) r.node.fail("parent", "the parents of '" + name + "' form a cycle");
    }
    inst.X_B_[name] = X;
  }
  for (const std::string& req : required) {
    if (!inst.has(req)) frames.fail("missing frame '" + req + "' (the mount of a sensor this configuration uses)");
  }
  return inst;
}

Installation Installation::load(const std::filesystem::path& path, const std::vector<std::string>& required) {
  return parse(YamlNode::load_file(path), required);
}

}  // namespace netpen::io
