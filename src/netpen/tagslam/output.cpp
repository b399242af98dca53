#include "netpen/tagslam/output.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "netpen/core/frames.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::tagslam {

namespace {

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v == 0.0 ? 0.0 : v);
  return b;
}

Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

void xyz(std::ostringstream& os, const std::string& ind, const char* key, const Eigen::Vector3d& v) {
  os << ind << key << ":\n"
     << ind << "  x: " << num(v.x()) << "\n"
     << ind << "  y: " << num(v.y()) << "\n"
     << ind << "  z: " << num(v.z()) << "\n";
}

void pose(std::ostringstream& os, const std::string& ind, const Pose3& X, const Eigen::Vector3d* pos_sigma,
          const Eigen::Vector3d* rot_sigma) {
  os << ind << "pose:\n";
  xyz(os, ind + "  ", "position", X.translation());
  xyz(os, ind + "  ", "rotation", rotation_vector(X.linear()));
  if (pos_sigma && rot_sigma) {
    xyz(os, ind + "  ", "position_noise", *pos_sigma);
    xyz(os, ind + "  ", "rotation_noise", *rot_sigma);
  }
}

Pose3 from_position_quaternion(const io::YamlNode& n) {
  const auto p = n.get_doubles("position", 3);
  const auto q = n.get_doubles("quaternion_xyzw", 4);
  const Eigen::Quaterniond Q(q[3], q[0], q[1], q[2]);
  if (!(std::abs(Q.norm() - 1.0) < 1e-6)) n.fail("quaternion_xyzw", "not a unit quaternion");
  return make_pose(Q, Eigen::Vector3d(p[0], p[1], p[2]));
}

}  // namespace

std::string format_poses_yaml(const Project& pr, const RunResult& r) {
  std::ostringstream os;
  os << "# poses.yaml written by netpen map --tagslam-project (TagSLAM's schema; tag poses in their body,\n"
        "# position_noise and rotation_noise in the tag's own frame)\n";
  os << "bodies:\n";
  for (const BodySpec& b : pr.bodies) {
    os << "  - " << b.name << ":\n";
    const std::string ind = "      ";
    if (!b.is_static) {
      os << ind << "is_static: false\n" << ind << "type: simple\n" << ind << "default_tag_size: 0\n" << ind << "tags: []\n";
      continue;
    }
    os << ind << "is_static: true\n" << ind << "type: simple\n";
    os << ind << "default_tag_size: " << num(b.default_tag_size_m) << "\n";
    Pose3 X_EB = b.pose ? b.pose->X : Pose3::Identity();
    for (const auto& [name, X] : r.X_E_body) {
      if (name == b.name) X_EB = X;
    }
    pose(os, ind, X_EB, nullptr, nullptr);
    std::vector<const mapping::MapTag*> tags;
    for (const auto& mb : r.map.bodies) {
      for (const auto& t : mb.tags) {
        if (pr.body_of_tag(t.id) == &b) tags.push_back(&t);
      }
    }
    if (tags.empty()) {
      os << ind << "tags: []\n";
      continue;
    }
    os << ind << "tags:\n";
    for (const mapping::MapTag* t : tags) {
      const Pose3 X_ET = object_pose_ned_to_enu(t->X_WT);
      const Pose3 X_BT = X_EB.inverse() * X_ET;
      os << ind << "  - id: " << t->id << "\n" << ind << "    size: " << num(t->size_m) << "\n";
      if (t->has_sigma) {
        // netpen holds the position sigma on the map's axes: into the tag's frame.
        const Eigen::Matrix3d R_NT = t->X_WT.linear();
        const Eigen::Matrix3d cov_T = R_NT.transpose() * t->position_sigma_m.cwiseAbs2().asDiagonal() * R_NT;
        const Eigen::Vector3d ps = cov_T.diagonal().cwiseMax(0.0).cwiseSqrt();
        pose(os, ind + "    ", X_BT, &ps, &t->rotation_sigma_rad);
      } else {
        pose(os, ind + "    ", X_BT, nullptr, nullptr);
      }
    }
  }
  return os.str();
}

std::optional<Eigen::Matrix<double, 6, 6>> extrinsics_sqrt_information(const Eigen::Matrix<double, 6, 6>& cov,
                                                                       const Pose3& X_GC) {
  // The solver's tangent [dtheta (right), dp (rig frame)] to the pose's own frame [dtheta, R^T dp].
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Identity();
  J.bottomRightCorner<3, 3>() = X_GC.linear().transpose();
  const Eigen::Matrix<double, 6, 6> C = J * cov * J.transpose();
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt_c(C);
  if (llt_c.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, 6, 6> info = llt_c.solve(Eigen::Matrix<double, 6, 6>::Identity());
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(0.5 * (info + info.transpose()));
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix<double, 6, 6> S = llt.matrixU();  // S^T S = info, [rotation, position]
  Eigen::Matrix<double, 6, 6> R;
  R.leftCols<3>() = S.rightCols<3>();  // the file's [position, rotation] columns
  R.rightCols<3>() = S.leftCols<3>();
  if (!R.allFinite()) return std::nullopt;
  return R;
}

std::string format_camera_poses_yaml(const Project& pr, const RunResult& r) {
  std::ostringstream os;
  for (std::size_t c = 0; c < pr.cameras.size() && c < r.X_rig_cam.size(); ++c) {
    const CameraSpec& cs = pr.cameras[c];
    os << cs.name << ":\n";
    pose(os, "  ", r.X_rig_cam[c], nullptr, nullptr);
    // R: camera 0 (held) and cameras with a stated pose keep the file's; a camera calibrated from
    // the data gets the square root of its estimated information (Sigma = (R^T R)^-1, in the file's
    // [position, rotation] order and the pose's own frame, as the prior reader takes it); without an
    // estimate (the covariance failed) 1e3, 1 mm / 1 mrad, the order of the initial consensus.
    Eigen::Matrix<double, 6, 6> R = cs.X_rig_cam ? cs.sqrt_information : Eigen::Matrix<double, 6, 6>::Identity() * 1e3;
    if (!cs.X_rig_cam && c < r.report.camera_extrinsics_covariance.size() && r.report.camera_extrinsics_covariance[c]) {
      if (const auto S = extrinsics_sqrt_information(*r.report.camera_extrinsics_covariance[c], r.X_rig_cam[c])) R = *S;
    }
    os << "    R:\n      [ ";
    for (int k = 0; k < 36; ++k) {
      os << num(R(k / 6, k % 6)) << (k == 35 ? " ]\n" : (k % 6 == 5 ? ",\n        " : ", "));
    }
  }
  return os.str();
}

std::string format_tum(const std::vector<std::pair<Time, Pose3>>& traj) {
  std::string out = "# t x y z qx qy qz qw (rig in the TagSLAM world frame)\n";
  char b[256];
  for (const auto& [t, X] : traj) {
    const Eigen::Quaterniond q(X.linear());
    const long long s = t / 1000000000LL, ns = t % 1000000000LL;
    std::snprintf(b, sizeof b, "%lld.%09lld %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", s, ns, X.translation().x(),
                  X.translation().y(), X.translation().z(), q.x(), q.y(), q.z(), q.w());
    out += b;
  }
  return out;
}

void write_outputs(const std::filesystem::path& dir, const Project& pr, const RunResult& r) {
  std::filesystem::create_directories(dir);
  io::write_file_atomic(dir / "poses.yaml", format_poses_yaml(pr, r));
  io::write_file_atomic(dir / "camera_poses.yaml", format_camera_poses_yaml(pr, r));
  io::write_file_atomic(dir / "rig.tum", format_tum(r.X_E_rig));
}

std::map<int, ReferencePose> load_reference_tags(const std::filesystem::path& path) {
  const io::YamlNode root = io::YamlNode::load_file(path);
  if (!root.is_map()) root.fail("expected {id: {body, position, quaternion_xyzw}}");
  std::map<int, ReferencePose> out;
  for (const std::string& k : root.keys()) {
    const io::YamlNode n = root.at(k);
    char* end = nullptr;
    const long id = std::strtol(k.c_str(), &end, 10);
    if (k.empty() || *end != '\0' || id < 0) root.fail(k, "a tag id is a non-negative integer");
    ReferencePose rp;
    rp.body = n.get_string("body");
    rp.X = from_position_quaternion(n);
    n.expect_done();
    out[static_cast<int>(id)] = rp;
  }
  return out;
}

std::map<std::string, ReferencePose> load_reference_cams(const std::filesystem::path& path) {
  const io::YamlNode root = io::YamlNode::load_file(path);
  if (!root.is_map()) root.fail("expected {camK: {position, quaternion_xyzw, rig}}");
  std::map<std::string, ReferencePose> out;
  for (const std::string& k : root.keys()) {
    const io::YamlNode n = root.at(k);
    ReferencePose rp;
    rp.body = n.get_string("rig");
    rp.X = from_position_quaternion(n);
    n.expect_done();
    out[k] = rp;
  }
  return out;
}

std::vector<std::pair<Time, Pose3>> load_tum(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path.string() + ": cannot open");
  std::vector<std::pair<Time, Pose3>> out;
  std::string line;
  int ln = 0;
  while (std::getline(f, line)) {
    ++ln;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    std::string ts;
    double v[7];
    is >> ts;
    for (double& x : v) is >> x;
    const auto dot = ts.find('.');
    std::string frac = dot == std::string::npos ? "" : ts.substr(dot + 1);
    if (!is || frac.size() > 9) throw std::runtime_error(path.string() + ":" + std::to_string(ln) + ": not a TUM line 't x y z qx qy qz qw'");
    frac.resize(9, '0');
    const Time t = std::strtoll(ts.substr(0, dot).c_str(), nullptr, 10) * 1000000000LL + std::strtoll(frac.c_str(), nullptr, 10);
    out.emplace_back(t, make_pose(Eigen::Quaterniond(v[6], v[3], v[4], v[5]), Eigen::Vector3d(v[0], v[1], v[2])));
  }
  return out;
}

}  // namespace netpen::tagslam
