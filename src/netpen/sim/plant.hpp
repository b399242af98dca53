#pragma once
// The truth plant: Fossen's 6-DoF model (model/rigid_body6dof.hpp) with quaternion kinematics and
// the T200 spin-up lag, integrated with classic RK4 at a fixed step (1 kHz by default).
//
// State: p_WB (NED), q_WB, nu = [v_B; w_B] (FRD) and the six actual thrusts. Within one step the
// thruster commands, the current (constant in W, so nu_r = nu - [R^T v_c; 0]) and the external wrench
// are held constant (zero-order hold). Non-finite commands are treated as 0 and counted; a step never
// allocates. This is TRUTH: only the simulator and the evaluation see it.
#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"
#include "netpen/model/rigid_body6dof.hpp"
#include "netpen/model/t200.hpp"
#include "netpen/model/vehicle_params.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::sim {

struct TruthState {
  Time stamp = 0;
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_B_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_B_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_W_m_s2 = Eigen::Vector3d::Zero();        // linear acceleration of the body origin in W
  Eigen::Vector3d alpha_B_rad_s2 = Eigen::Vector3d::Zero();  // angular acceleration in B

  Pose3 X_WB() const { return make_pose(q_WB, p_WB_m); }
  // The paper's 4-DoF view: eta = [x y z psi], nu = [u v w r].
  Vector4d eta() const { return {p_WB_m.x(), p_WB_m.y(), p_WB_m.z(), yaw_from_rotation(q_WB.toRotationMatrix())}; }
  Vector4d nu() const { return {v_B_m_s.x(), v_B_m_s.y(), v_B_m_s.z(), w_B_rad_s.z()}; }
};

struct PlantParams {
  double rate_hz = 1000.0;        // the integration rate the runner should use (dt = 1 / rate_hz)
  bool thruster_dynamics = true;  // false: thrust follows the static T200 map instantly
  bool damping = true;            // false only for analysis (energy-conservation checks)
};

// `plant:` map, all keys optional: rate_hz (10..100000), thruster_dynamics (bool), damping (bool).
PlantParams parse_plant_params(const io::YamlNode& node);

class Plant {
 public:
  // Throws std::invalid_argument when the vehicle's linear damping is too stiff for RK4 at rate_hz
  // (|eig(M^-1 D_lin)| / rate_hz > 2.785, RK4's real-axis stability bound).
  Plant(const model::VehicleParams& vehicle, const PlantParams& params, const TruthState& initial);

  // Advances by dt_s (> 0). external_wrench_B = [force; moment] in B about the origin (e.g. tether).
  // Throws std::runtime_error if the integrated state is not finite (the state is then unchanged):
  // a step too long for the model's stiffness never writes NaN on.
  void step(const ThrusterCommands& commands, const Eigen::Vector3d& v_current_W_m_s,
            const Vector6d& external_wrench_B, double dt_s);
  // Convenience: one step of the configured rate.
  void step(const ThrusterCommands& commands, const Eigen::Vector3d& v_current_W_m_s = Eigen::Vector3d::Zero()) {
    step(commands, v_current_W_m_s, Vector6d::Zero(), dt_s_);
  }

  const TruthState& state() const { return state_; }
  void reset(const TruthState& state);
  const model::ThrustVector& thrust_N() const { return thrust_N_; }  // actual (lagged) thrust per thruster
  // Injected faults (sim/faults.hpp): each thruster's thrust target is multiplied by its scale
  // (0 = dead, 0.5 = weak, all 0.7 = brownout); the actual thrust follows it through the spin-up lag.
  // Each scale must be finite and in [0, 1]; throws std::invalid_argument otherwise.
  void set_thrust_scale(const std::array<double, kThrusterCount>& scale);
  const std::array<double, kThrusterCount>& thrust_scale() const { return thrust_scale_; }
  Vector6d thruster_wrench_B() const;
  double electrical_power_W() const;  // sum over thrusters, T200 power model
  double dt_s() const { return dt_s_; }
  const PlantParams& params() const { return params_; }
  const model::RigidBody6Dof& body() const { return body_; }
  const model::T200& t200() const { return t200_; }
  std::int64_t rejected_commands() const { return rejected_commands_; }
  // Total mechanical energy 0.5 nu^T M nu + V (for checks).
  double mechanical_energy_J() const;

 private:
  using State = Eigen::Matrix<double, 19, 1>;  // p(3) q(4: w x y z) nu(6) thrust(6)
  State derivative(const State& x, const Eigen::Matrix<double, 6, 1>& thrust_target, const Eigen::Vector3d& v_c_W,
                   const Vector6d& ext) const;
  State pack() const;
  void unpack(const State& x);

  model::RigidBody6Dof body_;
  model::T200 t200_;
  model::AllocationMatrix6 B6_;
  PlantParams params_;
  double dt_s_;
  TruthState state_;
  model::ThrustVector thrust_N_{};
  std::array<double, kThrusterCount> thrust_scale_{1, 1, 1, 1, 1, 1};
  std::int64_t rejected_commands_ = 0;
};

}  // namespace netpen::sim
