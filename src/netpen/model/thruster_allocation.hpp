#pragma once
// Thruster geometry and 4-DoF thrust allocation for the 6-thruster (vectored) BlueROV2.
//
// Numbering follows ArduSub's vectored frame (NOTES.md): M1 front-right, M2 front-left, M3 rear-right,
// M4 rear-left (horizontal, yawed 135, -135, 45, -45 deg), M5 right / M6 left vertical. A thruster's
// `direction_B` is the body-frame (FRD) direction of the force a POSITIVE command produces, so a
// command vector means the same as on the vehicle: {-1, -1, 1, 1, 0, 0} is full forward surge.
//
// The allocation matrix is built from the geometry: column i = [d_i; r_i x d_i] (force and moment per
// newton of thruster i). The 4-DoF allocator uses rows X, Y, Z, N.
//
// Allocation: thrusts f = B_W^+ tau with the weighted pseudo-inverse B_W^+ = W^-1 B^T (B W^-1 B^T)^-1,
// then the saturation policy (per-thruster limits are the T200's asymmetric [reverse, forward] thrust):
//  - kPreserveDirection: f is scaled by the largest s in [0, 1] that keeps every thruster in range,
//    so the achieved wrench is s * tau (same direction, shorter).
//  - kPrioritiseDepthYaw (default): priorities heave Z, then yaw N, then surge/sway (X, Y) together.
//    Each level gets the largest scale in [0, 1] that fits in what the previous levels left, so the
//    achieved wrench is [s_xy X, s_xy Y, s_z Z, s_n N] with s_z >= ... decided in that order; within
//    the X-Y level the direction is preserved. Depth and heading are what keep the vehicle off the net.
// Inside the envelope both policies reproduce tau exactly.
#include <array>
#include <string>

#include <Eigen/Core>

#include "netpen/core/msgs.hpp"
#include "netpen/model/t200.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::model {

using ThrustVector = std::array<double, kThrusterCount>;  // per-thruster thrust in N, signed along direction_B
using AllocationMatrix4 = Eigen::Matrix<double, 4, kThrusterCount>;
using AllocationMatrix6 = Eigen::Matrix<double, 6, kThrusterCount>;

struct ThrusterMount {
  std::string name;
  Eigen::Vector3d position_B_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_B = Eigen::Vector3d::UnitX();  // unit
};

struct ThrusterGeometry {
  std::array<ThrusterMount, kThrusterCount> thrusters;

  // The standard BlueROV2 frame (NOTES.md: (+-0.14, +-0.092, 0) horizontals, (0, +-0.109, 0) verticals).
  static ThrusterGeometry bluerov2_standard();

  AllocationMatrix6 matrix6() const;  // rows X Y Z K M N
  AllocationMatrix4 matrix4() const;  // rows X Y Z N
};

// `thrusters:` list of exactly 6 maps in M1..M6 order: {name, position_m: [x,y,z], rpy_deg: [r,p,y]}.
// The thrust axis is the x axis of the thruster frame R = rotation_from_rpy(rpy) (FRD body frame).
ThrusterGeometry parse_thruster_geometry(const io::YamlNode& list);

enum class SaturationPolicy { kPreserveDirection, kPrioritiseDepthYaw };

struct AllocatorParams {
  SaturationPolicy policy = SaturationPolicy::kPrioritiseDepthYaw;
  ThrustVector weights{1, 1, 1, 1, 1, 1};  // > 0; a larger weight makes a thruster work less
  // Thrusters out of service (a health monitor's finding or the operator's declaration; not read
  // from the vehicle file): their column is removed from the pseudo-inverse (inverse weight 0), so
  // they are commanded 0 and the others make the whole wrench. The BlueROV2's six thrusters keep
  // rank 4 (X, Y, Z, N) with any one of them out: three vectored horizontals still span X, Y, N;
  // one vertical still gives Z (with a roll moment the 4-DoF allocation leaves to passive stability).
  std::array<bool, kThrusterCount> failed{};
};

// `allocation:` map (optional keys): saturation_policy: preserve_direction|prioritise_depth_yaw, weights: [6].
AllocatorParams parse_allocator_params(const io::YamlNode& node);

struct Allocation {
  ThrusterCommands commands{};  // normalised [-1, 1], M1..M6
  ThrustVector thrust_N{};      // the static thrusts those commands give
  Wrench4 achieved = Wrench4::Zero();
  bool saturated = false;
};

class ThrustAllocator {
 public:
  // Throws std::invalid_argument if the geometry cannot produce X, Y, Z and N (rank < 4), with the
  // failed thrusters removed.
  ThrustAllocator(const ThrusterGeometry& geometry, const T200Params& t200, const AllocatorParams& params = {});

  ThrusterCommands allocate(const Wrench4& tau_B) const { return allocate_detailed(tau_B).commands; }
  Allocation allocate_detailed(const Wrench4& tau_B) const;

  Wrench4 wrench_from_thrusts_N(const ThrustVector& thrust_N) const;
  // Through the T200 static map: the steady wrench a command vector gives.
  Wrench4 wrench_from_commands(const ThrusterCommands& commands) const;

  // Largest |value| per axis achievable alone through this allocator (with the others zero):
  // max_wrench() >= 0 for +axis, min_wrench() <= 0 for -axis (they differ: the T200 is asymmetric).
  Wrench4 max_wrench() const { return max_wrench_; }
  Wrench4 min_wrench() const { return min_wrench_; }
  // True if tau_B is reproduced exactly (no thruster saturates).
  bool achievable(const Wrench4& tau_B) const;

  const AllocationMatrix4& matrix() const { return B_; }
  const Eigen::Matrix<double, kThrusterCount, 4>& pseudo_inverse() const { return B_pinv_; }
  const T200& thruster() const { return t200_; }
  const AllocatorParams& params() const { return params_; }

 private:
  // Largest s in [0, 1] with lo <= base + s * dir <= hi for every thruster.
  double max_scale(const ThrustVector& base, const Eigen::Matrix<double, kThrusterCount, 1>& dir) const;

  AllocationMatrix4 B_;
  Eigen::Matrix<double, kThrusterCount, 4> B_pinv_;
  T200 t200_;
  AllocatorParams params_;
  double f_min_N_ = 0.0, f_max_N_ = 0.0;
  Wrench4 max_wrench_ = Wrench4::Zero(), min_wrench_ = Wrench4::Zero();
};

}  // namespace netpen::model
