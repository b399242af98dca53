#include "netpen/vehicle/wrench_mapper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

namespace netpen::vehicle {

namespace {
constexpr double kEps = 1e-9;
constexpr double kZeroThrustN = 1e-6;

std::int16_t clamp_axis(double v, double lo, double hi) {
  return static_cast<std::int16_t>(std::clamp(std::lround(v), std::lround(lo), std::lround(hi)));
}
}  // namespace

// ---- the belief, forward --------------------------------------------------------------------

ArduSubChain::ArduSubChain(const FirmwareBelief& firmware, const model::ThrustAllocator& allocator)
    : fw_(firmware), allocator_(allocator) {
  for (int i = 0; i < kThrusterCount; ++i) {
    const MotorFactors& m = fw_.motors[static_cast<std::size_t>(i)];
    mix_.row(i) << m.forward, m.lateral, m.throttle, m.yaw * fw_.yaw_scale;
    mix_.row(i) *= m.direction;
  }
}

std::array<double, kThrusterCount> ArduSubChain::raw_outputs(const StickInputs& s, bool* coupling_limited) const {
  const double limit = std::max(0.0, 1.0 - fw_.fv_coupling_k * std::abs(s.throttle));
  bool cut = false;
  std::array<double, kThrusterCount> out{};
  for (std::size_t i = 0; i < kThrusterCount; ++i) {
    const MotorFactors& m = fw_.motors[i];
    double forward = s.forward;
    if (m.forward_coupling_direction != 0 && s.forward != 0.0 && (s.forward < 0) == (m.forward_coupling_direction < 0)) {
      forward = std::clamp(s.forward, -limit, limit);
      cut = cut || forward != s.forward;
    }
    out[i] = m.direction *
             (m.yaw * fw_.yaw_scale * s.yaw + m.throttle * s.throttle + m.forward * forward + m.lateral * s.lateral);
  }
  if (coupling_limited != nullptr) *coupling_limited = cut;
  return out;
}

ThrusterCommands ArduSubChain::commands(const StickInputs& s) const {
  const auto out = raw_outputs(s);
  const model::T200& t200 = allocator_.thruster();
  ThrusterCommands c{};
  for (std::size_t i = 0; i < kThrusterCount; ++i) {
    const double pwm = std::clamp(fw_.pwm_neutral_us + fw_.pwm_half_range_us * std::clamp(out[i], -1.0, 1.0),
                                  fw_.pwm_min_us, fw_.pwm_max_us);
    c[i] = t200.command_from_pwm(pwm);
  }
  return c;
}

Wrench4 ArduSubChain::wrench(const StickInputs& s) const { return allocator_.wrench_from_commands(commands(s)); }

// ---- the inverse ------------------------------------------------------------------------------

StickSolver::StickSolver(const ArduSubChain& chain, double input_limit, double throttle_limit)
    : chain_(chain), input_limit_(std::min(1.0, input_limit)), throttle_limit_(std::min(1.0, throttle_limit)) {
  const auto& A = chain_.mixer();
  Eigen::FullPivLU<Eigen::Matrix4d> lu(A.transpose() * A);
  if (lu.rank() < 4) {
    throw std::invalid_argument("vehicle link: the believed mixer cannot command forward, lateral, throttle and yaw independently");
  }
  mix_pinv_ = lu.inverse() * A.transpose();
}

bool StickSolver::within_limits(const StickInputs& s) const {
  if (std::abs(s.forward) > input_limit_ + kEps || std::abs(s.lateral) > input_limit_ + kEps ||
      std::abs(s.yaw) > input_limit_ + kEps || std::abs(s.throttle) > throttle_limit_ + kEps) {
    return false;
  }
  bool cut = false;
  const auto out = chain_.raw_outputs(s, &cut);
  if (cut) return false;
  return std::all_of(out.begin(), out.end(), [](double o) { return std::abs(o) <= 1.0 + kEps; });
}

StickInputs StickSolver::solve_unbounded(const Wrench4& tau_B, bool* converged) const {
  const model::ThrustAllocator& alloc = chain_.allocator();
  const model::T200& t200 = alloc.thruster();
  const FirmwareBelief& fw = chain_.firmware();
  const auto& Bp = alloc.pseudo_inverse();
  Eigen::Matrix<double, kThrusterCount, 1> f = Bp * tau_B;
  StickInputs s;
  *converged = false;
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::Matrix<double, kThrusterCount, 1> out;
    for (int i = 0; i < kThrusterCount; ++i) {
      // A target within rounding of zero is zero: the inverse would put it at the deadband's edge.
      const double target = std::abs(f(i)) < kZeroThrustN ? 0.0 : f(i);
      const double pwm = t200.pwm_from_command_us(t200.command_from_thrust(target));
      out(i) = (pwm - fw.pwm_neutral_us) / fw.pwm_half_range_us;
    }
    s = StickInputs::from(mix_pinv_ * out);
    const Wrench4 err = tau_B - chain_.wrench(s);
    if (err.norm() <= tolerance_N) {
      *converged = true;
      break;
    }
    f += Bp * err;
  }
  return s;
}

StickSolution StickSolver::solve(const Wrench4& tau_B) const {
  StickSolution sol;
  bool conv = false;
  sol.inputs = solve_unbounded(tau_B, &conv);
  if (conv && within_limits(sol.inputs)) {
    sol.achieved = chain_.wrench(sol.inputs);
    return sol;
  }
  // Outside the linear range: the largest a in [0, 1] with a tau_B inside it (bisection).
  double lo = 0.0, hi = 1.0;
  StickInputs best{};
  bool best_conv = true;
  for (int k = 0; k < 30; ++k) {
    const double mid = 0.5 * (lo + hi);
    bool c = false;
    const StickInputs s = solve_unbounded(mid * tau_B, &c);
    if (c && within_limits(s)) {
      lo = mid;
      best = s;
      best_conv = c;
    } else {
      hi = mid;
    }
  }
  sol.inputs = best;
  sol.scale = lo;
  sol.saturated = true;
  sol.converged = best_conv;
  sol.achieved = chain_.wrench(best);
  return sol;
}

// ---- MANUAL_CONTROL ---------------------------------------------------------------------------

WrenchMapper::WrenchMapper(const FirmwareBelief& firmware, const model::ThrustAllocator& allocator)
    : chain_(firmware, allocator),
      solver_(chain_, firmware.joystick_gain, firmware.joystick_gain * firmware.throttle_gain) {}

mavlink::ManualControl WrenchMapper::neutral(std::uint8_t target_sysid) {
  mavlink::ManualControl m;
  m.target = target_sysid;
  m.z = 500;
  return m;
}

mavlink::ManualControl WrenchMapper::map(const Wrench4& tau_B, std::uint8_t target_sysid) {
  ++stats_.calls;
  if (!tau_B.allFinite()) {
    ++stats_.non_finite;
    last_ = StickSolution{};
    return neutral(target_sysid);
  }
  last_ = solver_.solve(tau_B);
  if (last_.saturated) ++stats_.saturated;
  if (!last_.converged) ++stats_.not_converged;
  const FirmwareBelief& fw = chain_.firmware();
  const double g = fw.joystick_gain;
  mavlink::ManualControl m = neutral(target_sysid);
  m.x = clamp_axis(1000.0 * last_.inputs.forward / g, -1000, 1000);
  m.y = clamp_axis(1000.0 * last_.inputs.lateral / g, -1000, 1000);
  m.z = clamp_axis(500.0 + 500.0 * last_.inputs.throttle / (g * fw.throttle_gain), 0, 1000);
  m.r = clamp_axis(1000.0 * last_.inputs.yaw / g, -1000, 1000);
  return m;
}

StickInputs WrenchMapper::inputs_of(const mavlink::ManualControl& m) const {
  const FirmwareBelief& fw = chain_.firmware();
  const double g = fw.joystick_gain;
  StickInputs s;
  s.forward = std::clamp(g * m.x / 1000.0, -1.0, 1.0);
  s.lateral = std::clamp(g * m.y / 1000.0, -1.0, 1.0);
  s.throttle = std::clamp(g * fw.throttle_gain * (m.z - 500) / 500.0, -1.0, 1.0);
  s.yaw = std::clamp(g * m.r / 1000.0, -1.0, 1.0);
  return s;
}

// ---- RC_CHANNELS_OVERRIDE ---------------------------------------------------------------------

RcOverrideMapper::RcOverrideMapper(const FirmwareBelief& firmware, const model::ThrustAllocator& allocator)
    : chain_(firmware, allocator), solver_(chain_, 1.0, 1.0) {}

mavlink::RcChannelsOverride RcOverrideMapper::from_inputs(const StickInputs& s, std::uint8_t sys, std::uint8_t comp) const {
  const FirmwareBelief& fw = chain_.firmware();
  const auto us = [&](double v) {
    return static_cast<std::uint16_t>(std::clamp(std::lround(fw.pwm_neutral_us + fw.pwm_half_range_us * v),
                                                 std::lround(fw.pwm_min_us), std::lround(fw.pwm_max_us)));
  };
  mavlink::RcChannelsOverride m;  // ch9..18 stay 0: ignored
  m.target_system = sys;
  m.target_component = comp;
  m.chan1_raw = us(0.0);  // pitch
  m.chan2_raw = us(0.0);  // roll
  m.chan3_raw = us(s.throttle);
  m.chan4_raw = us(s.yaw);
  m.chan5_raw = us(s.forward);
  m.chan6_raw = us(s.lateral);
  m.chan7_raw = std::numeric_limits<std::uint16_t>::max();  // ignored (camera pan, lights, ... stay the pilot's)
  m.chan8_raw = std::numeric_limits<std::uint16_t>::max();
  return m;
}

mavlink::RcChannelsOverride RcOverrideMapper::neutral(std::uint8_t sys, std::uint8_t comp) const {
  return from_inputs(StickInputs{}, sys, comp);
}

mavlink::RcChannelsOverride RcOverrideMapper::release(std::uint8_t sys, std::uint8_t comp) {
  mavlink::RcChannelsOverride m;
  m.target_system = sys;
  m.target_component = comp;
  m.chan7_raw = std::numeric_limits<std::uint16_t>::max();
  m.chan8_raw = std::numeric_limits<std::uint16_t>::max();
  return m;  // ch1..6 = 0: released
}

mavlink::RcChannelsOverride RcOverrideMapper::map(const Wrench4& tau_B, std::uint8_t sys, std::uint8_t comp) {
  ++stats_.calls;
  if (!tau_B.allFinite()) {
    ++stats_.non_finite;
    last_ = StickSolution{};
    return neutral(sys, comp);
  }
  last_ = solver_.solve(tau_B);
  if (last_.saturated) ++stats_.saturated;
  if (!last_.converged) ++stats_.not_converged;
  return from_inputs(last_.inputs, sys, comp);
}

StickInputs RcOverrideMapper::inputs_of(const mavlink::RcChannelsOverride& m) const {
  const FirmwareBelief& fw = chain_.firmware();
  const auto in = [&](std::uint16_t us) { return std::clamp((us - fw.pwm_neutral_us) / fw.pwm_half_range_us, -1.0, 1.0); };
  return StickInputs{in(m.chan5_raw), in(m.chan6_raw), in(m.chan3_raw), in(m.chan4_raw)};
}

}  // namespace netpen::vehicle
