#pragma once
// The tag map: static bodies carrying AprilTags, each tag with its pose in the map frame.
//
// In memory the map frame is netpen's world frame, NED (core/frames.hpp). On disk the map is a
// TagSLAM poses.yaml (`bodies:` -> body -> `tags:` -> id, size, pose{position, rotation}), written
// in ENU because that is what ROS tools expect (REP-103); load/save convert at the file boundary.
// A tag's pose is an object pose, so only the world frame changes: X_ET = R_EW * X_WT.
//
// TagSLAM's optional `position_noise` / `rotation_noise` (1-sigma, m and rad) carry the tag's
// uncertainty; netpen adds a per-tag `quality:` map {observations, reprojection_rms_px}.
// See docs/mapping.md for the schema.
#include <filesystem>
#include <string>
#include <vector>

#include "netpen/core/pose.hpp"

namespace netpen::mapping {

struct MapTag {
  int id = -1;
  double size_m = 0.0;                          // black-square edge (core/tag_geometry.hpp)
  Pose3 X_WT = Pose3::Identity();          // map = NED
  // 1-sigma of the tag pose: rotation error (rad, right-multiplied) and position (m), map frame.
  // has_sigma says whether they were estimated (the builder's covariance) or read from the file (both
  // noise keys present). Without, they hold the assumed 1 mm / 1 mrad that the localizer uses for a
  // tag of unknown uncertainty, and save() writes no noise keys for the tag.
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Constant(1e-3);
  Eigen::Vector3d position_sigma_m = Eigen::Vector3d::Constant(1e-3);
  bool has_sigma = false;
  int observations = 0;                         // quality: observations used by the builder
  double reprojection_rms_px = 0.0;             // quality: corner reprojection RMS
};

struct MapBody {
  std::string name = "map";
  bool is_static = true;
  std::vector<MapTag> tags;
};

struct TagMap {
  std::vector<MapBody> bodies;

  // Null if the id is not in the map.
  const MapTag* find(int id) const;
  std::size_t tag_count() const;
  // All tags of all bodies, in file order.
  std::vector<MapTag> all_tags() const;
  // Throws std::invalid_argument for a duplicate id, a non-positive size or a non-finite pose.
  void validate() const;
};

// Loads a TagSLAM poses.yaml (ENU on disk) into a NED TagMap. Throws io::ConfigError
// "file:line: key: message" on unknown keys, duplicate ids, non-positive sizes, malformed
// rotations (not 3 finite numbers, or |r| > pi + tolerance), missing fields.
TagMap load_tag_map(const std::filesystem::path& path);
TagMap parse_tag_map(const std::string& yaml_text, const std::string& source_name);

// Writes the map atomically as a TagSLAM poses.yaml in ENU. Validates first.
void save_tag_map(const TagMap& map, const std::filesystem::path& path);
std::string format_tag_map(const TagMap& map);

}  // namespace netpen::mapping
