#pragma once
// The vehicle's installation: its frame tree, from one file (config/installations/NAME.yaml). The
// body B (FRD, the vehicle's reference point) is the root; every sensor frame hangs below it,
// directly or through intermediate frames (a camera housing, a DVL bracket). The simulator reads an
// installation as truth (where the sensors are), the onboard profile reads one as belief (where the
// crew measured them to be); they are separate files, so a mounting error can be simulated.
//
//   frames:
//     body: {}                                                 # the root: no parent, no pose
//     camera0: {parent: body, position_m: [x, y, z], rpy_deg: [r, p, y]}
//     imu:     {parent: body, position_m: [...], rotation: [[r00, r01, r02], [...], [...]]}
//     depth:   {parent: body, position_m: [...]}               # a point: the pressure port
//     dvl:     {parent: body, position_m: [...], rpy_deg: [...]}
//
// One pose layout everywhere: X_parent_frame as `position_m` (the frame's origin in the parent, m)
// and either `rpy_deg` (ZYX roll, pitch, yaw: R = Rz(y) Ry(p) Rx(r)) or `rotation` (3x3 row-major,
// orthonormal with det +1 to 1e-9; exact, where rpy_deg of 90 deg is not: cos(pi/2) != 0 in
// floating point); neither = identity. Frames are resolved to X_BF, the pose of F in the body.
// Errors (all io::ConfigError "file:line: key: what is wrong"): an unknown parent, a cycle, a second
// root, a NaN or a non-orthonormal rotation, and a frame the caller requires that is missing.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "netpen/core/pose.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::io {

class Installation {
 public:
  // X_BF: the pose of frame `name` in the body frame. Throws std::out_of_range for an unknown frame.
  const Pose3& X_B(const std::string& name) const;
  bool has(const std::string& name) const { return X_B_.count(name) != 0; }
  // Frame names, sorted.
  std::vector<std::string> frames() const;
  const std::filesystem::path& path() const { return path_; }

  // Parses `node` (a map with `frames:`); `required` frames must be present.
  static Installation parse(const YamlNode& node, const std::vector<std::string>& required);
  static Installation load(const std::filesystem::path& path, const std::vector<std::string>& required);

 private:
  std::filesystem::path path_;
  std::map<std::string, Pose3> X_B_;
};

// `position_m` + optional `rpy_deg` | `rotation` on `node` (the layout above), as X_parent_frame.
Pose3 parse_mount_pose(const YamlNode& node);

}  // namespace netpen::io
