#include "netpen/model/thruster_allocation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::model {

namespace {
ThrusterMount make_mount(const std::string& name, const Eigen::Vector3d& p, double roll_deg, double pitch_deg,
                         double yaw_deg) {
  ThrusterMount m;
  m.name = name;
  m.position_B_m = p;
  m.direction_B =
      rotation_from_rpy(deg_to_rad(roll_deg), deg_to_rad(pitch_deg), deg_to_rad(yaw_deg)) * Eigen::Vector3d::UnitX();
  return m;
}
}  // namespace

ThrusterGeometry ThrusterGeometry::bluerov2_standard() {
  ThrusterGeometry g;
  g.thrusters[0] = make_mount("M1", {0.14, 0.092, 0.0}, 0, 0, 135);
  g.thrusters[1] = make_mount("M2", {0.14, -0.092, 0.0}, 0, 0, -135);
  g.thrusters[2] = make_mount("M3", {-0.14, 0.092, 0.0}, 0, 0, 45);
  g.thrusters[3] = make_mount("M4", {-0.14, -0.092, 0.0}, 0, 0, -45);
  g.thrusters[4] = make_mount("M5", {0.0, 0.109, 0.0}, 0, -90, 0);
  g.thrusters[5] = make_mount("M6", {0.0, -0.109, 0.0}, 0, -90, 0);
  return g;
}

AllocationMatrix6 ThrusterGeometry::matrix6() const {
  AllocationMatrix6 B;
  for (int i = 0; i < kThrusterCount; ++i) {
    const auto& t = thrusters[static_cast<std::size_t>(i)];
    B.col(i).head<3>() = t.direction_B;
    B.col(i).tail<3>() = t.position_B_m.cross(t.direction_B);
  }
  return B;
}

AllocationMatrix4 ThrusterGeometry::matrix4() const {
  const AllocationMatrix6 B6 = matrix6();
  AllocationMatrix4 B;
  B.row(0) = B6.row(0);
  B.row(1) = B6.row(1);
  B.row(2) = B6.row(2);
  B.row(3) = B6.row(5);
  return B;
}

ThrusterGeometry parse_thruster_geometry(const io::YamlNode& list) {
  if (list.size() != static_cast<std::size_t>(kThrusterCount)) {
    list.fail("expected exactly " + std::to_string(kThrusterCount) + " thrusters (M1..M6), found " +
              std::to_string(list.size()));
  }
  ThrusterGeometry g;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const io::YamlNode t = list[i];
    const std::string expected = "M" + std::to_string(i + 1);
    const std::string name = t.get_string("name");
    if (name != expected) {
      t.fail("name", "thrusters must be listed in ArduSub order M1..M6; expected '" + expected + "', found '" + name + "'");
    }
    const Eigen::Vector3d p = t.get_vector3("position_m", io::Range::closed(-2.0, 2.0));
    const Eigen::Vector3d rpy = t.get_vector3("rpy_deg", io::Range::closed(-360.0, 360.0));
    t.expect_done();
    g.thrusters[i] = make_mount(name, p, rpy.x(), rpy.y(), rpy.z());
  }
  return g;
}

AllocatorParams parse_allocator_params(const io::YamlNode& node) {
  AllocatorParams p;
  const std::string policy =
      node.get_enum("saturation_policy", {"preserve_direction", "prioritise_depth_yaw"}, "prioritise_depth_yaw");
  p.policy = policy == "preserve_direction" ? SaturationPolicy::kPreserveDirection : SaturationPolicy::kPrioritiseDepthYaw;
  if (node.has("weights")) {
    const auto w = node.get_doubles("weights", kThrusterCount, io::Range::positive());
    std::copy(w.begin(), w.end(), p.weights.begin());
  }
  node.expect_done();
  return p;
}

ThrustAllocator::ThrustAllocator(const ThrusterGeometry& geometry, const T200Params& t200, const AllocatorParams& params)
    : B_(geometry.matrix4()), t200_(t200), params_(params) {
  Eigen::Matrix<double, kThrusterCount, 1> w_inv;
  for (int i = 0; i < kThrusterCount; ++i) {
    const double w = params_.weights[static_cast<std::size_t>(i)];
    if (!(w > 0.0) || !std::isfinite(w)) throw std::invalid_argument("ThrustAllocator: weights must be finite and > 0");
    w_inv[i] = params_.failed[static_cast<std::size_t>(i)] ? 0.0 : 1.0 / w;
  }
  const Matrix4d BWBt = B_ * w_inv.asDiagonal() * B_.transpose();
  Eigen::FullPivLU<Matrix4d> lu(BWBt);
  if (lu.rank() < 4) {
    throw std::invalid_argument(std::string("ThrustAllocator: the thruster geometry cannot produce X, Y, Z and N") +
                                (w_inv.minCoeff() == 0.0 ? " without the failed thrusters" : ""));
  }
  B_pinv_ = w_inv.asDiagonal() * B_.transpose() * lu.inverse();
  f_min_N_ = t200_.max_reverse_thrust_N();
  f_max_N_ = t200_.max_forward_thrust_N();

  for (int k = 0; k < 4; ++k) {
    // Unbounded scale along +-e_k: the envelope edge of this allocator on that axis.
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Matrix<double, kThrusterCount, 1> dir = sign * B_pinv_.col(k);
      double s = std::numeric_limits<double>::infinity();
      for (int i = 0; i < kThrusterCount; ++i) {
        if (dir[i] > 1e-12) s = std::min(s, f_max_N_ / dir[i]);
        if (dir[i] < -1e-12) s = std::min(s, f_min_N_ / dir[i]);
      }
      (sign > 0 ? max_wrench_ : min_wrench_)[k] = sign * s;
    }
  }
}

double ThrustAllocator::max_scale(const ThrustVector& base, const Eigen::Matrix<double, kThrusterCount, 1>& dir) const {
  double s = 1.0;
  for (int i = 0; i < kThrusterCount; ++i) {
    const double b = base[static_cast<std::size_t>(i)];
    if (dir[i] > 1e-15) s = std::min(s, (f_max_N_ - b) / dir[i]);
    if (dir[i] < -1e-15) s = std::min(s, (f_min_N_ - b) / dir[i]);
  }
  return std::max(s, 0.0);
}

Allocation ThrustAllocator::allocate_detailed(const Wrench4& tau_B) const {
  Allocation out;
  if (!tau_B.allFinite()) {  // a bad controller output never reaches the thrusters
    out.saturated = true;
    return out;
  }
  ThrustVector f{};
  bool saturated = false;
  auto add_level = [&](const Wrench4& tau_level) {
    const Eigen::Matrix<double, kThrusterCount, 1> dir = B_pinv_ * tau_level;
    const double s = max_scale(f, dir);
    if (s < 1.0 - 1e-12) saturated = true;
    for (int i = 0; i < kThrusterCount; ++i) f[static_cast<std::size_t>(i)] += s * dir[i];
  };
  if (params_.policy == SaturationPolicy::kPreserveDirection) {
    add_level(tau_B);
  } else {
    add_level(Wrench4(0, 0, tau_B[2], 0));
    add_level(Wrench4(0, 0, 0, tau_B[3]));
    add_level(Wrench4(tau_B[0], tau_B[1], 0, 0));
  }
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double fi = std::clamp(f[i], f_min_N_, f_max_N_);  // only rounding can leave the range
    out.commands[i] = t200_.command_from_thrust(fi);
    out.thrust_N[i] = t200_.thrust_from_command_N(out.commands[i]);
  }
  out.achieved = wrench_from_thrusts_N(out.thrust_N);
  out.saturated = saturated;
  return out;
}

Wrench4 ThrustAllocator::wrench_from_thrusts_N(const ThrustVector& thrust_N) const {
  return B_ * Eigen::Map<const Eigen::Matrix<double, kThrusterCount, 1>>(thrust_N.data());
}

Wrench4 ThrustAllocator::wrench_from_commands(const ThrusterCommands& commands) const {
  ThrustVector f{};
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = t200_.thrust_from_command_N(commands[i]);
  return wrench_from_thrusts_N(f);
}

bool ThrustAllocator::achievable(const Wrench4& tau_B) const {
  if (!tau_B.allFinite()) return false;
  const Eigen::Matrix<double, kThrusterCount, 1> f = B_pinv_ * tau_B;
  for (int i = 0; i < kThrusterCount; ++i) {
    if (f[i] > f_max_N_ || f[i] < f_min_N_) return false;
  }
  return true;
}

}  // namespace netpen::model
