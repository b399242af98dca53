#pragma once
// The control path: the controller's body wrench tau_B = [X, Y, Z, N] (FRD) -> what ArduSub takes,
// by inverting what netpen believes ArduSub does with it (link_config.hpp, FirmwareBelief).
//
// ArduSubChain is that belief, forward: normalised RC inputs s = [forward, lateral, throttle, yaw]
// (each in [-1, 1]) -> mixer out_i = clamp(direction_i * (A_i . s), -1, 1) (A: the motor factors,
// the yaw input times yaw_scale, the forward input limited on the decoupled motors) -> PWM =
// neutral + half_range * out_i -> the profile's nominal T200 command and thrust -> the wrench through
// the profile's thruster geometry (model::ThrustAllocator::wrench_from_commands). ArduSub's 1 us
// PWM steps are not modelled (1 us = 0.0025 of full scale: about 0.15 N per thruster).
//
// StickSolver inverts it: the inputs s whose wrench is tau_B.
//   1. thrust targets f = B+ tau (the allocator's pseudo-inverse), commands c_i = T200^-1(f_i)
//      (the deadband is jumped: a small thrust gets the command at the deadband's edge; a target
//      below 1e-6 N is zero, so that rounding noise does not park a thruster at that edge);
//   2. s = argmin |D A s - c|^2 (least squares over the 4 inputs; D = the motor directions);
//   3. refinement: the wrench of s through the forward chain is compared with tau_B, and f += B+ (tau_B
//      - wrench(s)); back to 1 (at most max_iterations, until the error is below tolerance_N). This
//      absorbs the T200's asymmetric curve and deadband, which the linear projection cannot.
//   Inside the linear range (no input beyond its limit, no motor beyond +-1, no decoupling limit
//   active) the result reproduces tau_B. Outside it the request is scaled: the largest a in [0, 1]
//   (bisection, 30 steps) whose a tau_B solves within the limits is sent, so a saturated request keeps
//   its direction and the achieved wrench is a tau_B (`scale` < 1, counted as saturated).
// The input limits: forward, lateral, yaw at most min(1, input_limit), throttle at most
// min(1, throttle_limit) — for MANUAL_CONTROL these are the joystick gain (times JS_THR_GAIN for the
// throttle), since x = 1000 gives forward = gain; for RC override they are 1.
//
// WrenchMapper: MANUAL_CONTROL x, y, r = round(1000 s / gain), z = round(500 + 500 s_thr / (gain
// throttle_gain)), clamped to [-1000, 1000] and [0, 1000]. RcOverrideMapper: RC_CHANNELS_OVERRIDE on
// ArduSub's channel map (ch1 pitch, ch2 roll: neutral; ch3 throttle, ch4 yaw, ch5 forward, ch6
// lateral: neutral + half_range * s, rounded to us); ch7, ch8 UINT16_MAX (ignored) and ch9..18 0
// (ignored), as the MAVLink definition says; release() gives 0 on ch1..6 (back to the RC/joystick).
#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "netpen/mavlink/messages.hpp"
#include "netpen/model/thruster_allocation.hpp"
#include "netpen/vehicle/link_config.hpp"

namespace netpen::vehicle {

// ArduSub's normalised RC inputs (RC_Channel::norm_input), each in [-1, 1].
struct StickInputs {
  double forward = 0.0, lateral = 0.0, throttle = 0.0, yaw = 0.0;
  Eigen::Vector4d vector() const { return {forward, lateral, throttle, yaw}; }
  static StickInputs from(const Eigen::Vector4d& v) { return {v(0), v(1), v(2), v(3)}; }
};

class ArduSubChain {
 public:
  // Keeps a reference to `allocator` (the profile vehicle's: geometry and T200 curve).
  ArduSubChain(const FirmwareBelief& firmware, const model::ThrustAllocator& allocator);

  // The mixer's outputs before the +-1 clamp, the decoupling limit applied (`coupling_limited`
  // tells whether it cut anything).
  std::array<double, kThrusterCount> raw_outputs(const StickInputs& s, bool* coupling_limited = nullptr) const;
  // The normalised T200 commands the ESCs get (clamped mixer outputs through the PWM map).
  ThrusterCommands commands(const StickInputs& s) const;
  Wrench4 wrench(const StickInputs& s) const;

  const FirmwareBelief& firmware() const { return fw_; }
  const model::ThrustAllocator& allocator() const { return allocator_; }
  // D A: the mixer as a 6x4 matrix on [forward, lateral, throttle, yaw] (yaw_scale included).
  const Eigen::Matrix<double, kThrusterCount, 4>& mixer() const { return mix_; }

 private:
  FirmwareBelief fw_;
  const model::ThrustAllocator& allocator_;
  Eigen::Matrix<double, kThrusterCount, 4> mix_;
};

struct StickSolution {
  StickInputs inputs;
  double scale = 1.0;        // achieved wrench = scale * tau_B (1: within the linear range)
  bool saturated = false;    // scale < 1
  bool converged = true;     // the refinement met tolerance_N (at the chosen scale)
  Wrench4 achieved = Wrench4::Zero();  // the forward chain's wrench of `inputs`
};

class StickSolver {
 public:
  // Throws std::invalid_argument if the mixer cannot produce the four inputs independently (rank < 4).
  StickSolver(const ArduSubChain& chain, double input_limit, double throttle_limit);

  StickSolution solve(const Wrench4& tau_B) const;
  // True when s is within the input limits and the chain is linear at s (no clamp, no decoupling cut).
  bool within_limits(const StickInputs& s) const;

  int max_iterations = 30;
  double tolerance_N = 1e-3;

 private:
  StickInputs solve_unbounded(const Wrench4& tau_B, bool* converged) const;

  const ArduSubChain& chain_;
  double input_limit_, throttle_limit_;
  Eigen::Matrix<double, 4, kThrusterCount> mix_pinv_;
};

struct MapperStats {
  std::uint64_t calls = 0, saturated = 0, not_converged = 0, non_finite = 0;
};

class WrenchMapper {
 public:
  WrenchMapper(const FirmwareBelief& firmware, const model::ThrustAllocator& allocator);

  // tau_B -> MANUAL_CONTROL for `target_sysid`. A non-finite wrench gives neutral sticks (counted).
  mavlink::ManualControl map(const Wrench4& tau_B, std::uint8_t target_sysid);
  static mavlink::ManualControl neutral(std::uint8_t target_sysid);
  // MANUAL_CONTROL -> the RC inputs ArduSub's joystick code gives the mixer (the belief, forward).
  StickInputs inputs_of(const mavlink::ManualControl& m) const;

  const ArduSubChain& chain() const { return chain_; }
  const StickSolution& last() const { return last_; }
  const MapperStats& stats() const { return stats_; }

 private:
  ArduSubChain chain_;
  StickSolver solver_;
  StickSolution last_;
  MapperStats stats_;
};

class RcOverrideMapper {
 public:
  RcOverrideMapper(const FirmwareBelief& firmware, const model::ThrustAllocator& allocator);

  mavlink::RcChannelsOverride map(const Wrench4& tau_B, std::uint8_t target_sysid, std::uint8_t target_compid);
  mavlink::RcChannelsOverride neutral(std::uint8_t target_sysid, std::uint8_t target_compid) const;
  // ch1..6 = 0: each channel released back to the RC input (ArduSub's joystick / pilot failsafe).
  static mavlink::RcChannelsOverride release(std::uint8_t target_sysid, std::uint8_t target_compid);
  StickInputs inputs_of(const mavlink::RcChannelsOverride& m) const;

  const ArduSubChain& chain() const { return chain_; }
  const StickSolution& last() const { return last_; }
  const MapperStats& stats() const { return stats_; }

 private:
  mavlink::RcChannelsOverride from_inputs(const StickInputs& s, std::uint8_t sys, std::uint8_t comp) const;
  ArduSubChain chain_;
  StickSolver solver_;
  StickSolution last_;
  MapperStats stats_;
};

}  // namespace netpen::vehicle
