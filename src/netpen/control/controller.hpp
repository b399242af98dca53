#pragma once
// control::Controller: the interface every trajectory-tracking controller implements.
//
// Contract: compute(state, ref, dt_s) turns the estimated state and the planner's 4-DoF reference
// into a body wrench tau_B = [X, Y, Z, N] (FRD, N and N*m). It is called at the control rate with
// dt_s > 0 the time since the previous call. The output is already limited to what the thrusters
// can deliver (see wrench_limiter.hpp); tau_B_unsaturated is the law's raw demand.
//
// A non-finite or invalid state or reference, or a bad dt, is rejected: the output is a zero wrench
// with rejected_input = true, the internal state is left untouched and the event is counted.
// Controllers hold no clocks, do no I/O and see no ground truth.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "netpen/control/wrench_limiter.hpp"
#include "netpen/core/msgs.hpp"

namespace netpen::control {

struct ControlOutput {
  Wrench4 tau_B = Wrench4::Zero();              // what to send to the allocator
  Wrench4 tau_B_unsaturated = Wrench4::Zero();  // the control law's demand before limiting
  bool saturated = false;                       // tau_B != tau_B_unsaturated
  bool rejected_input = false;                  // state/reference/dt was invalid; tau_B is zero
  Vector4d error_eta = Vector4d::Zero();        // eta - eta_d, yaw wrapped to [-pi, pi)
  Vector4d error_eta_dot = Vector4d::Zero();    // eta_dot - eta_dot_d (world frame)
  Vector4d disturbance_W = Vector4d::Zero();    // tau_e used by the law (world frame); estimate or nominal
  Vector4d saturation_scale = Vector4d::Ones(); // per-axis factor tau_B / tau_B_unsaturated (1 = free)
};

// Counters every controller keeps; the runner reports them.
struct ControlStats {
  std::int64_t steps = 0;
  std::int64_t saturated_steps = 0;
  std::int64_t rejected_inputs = 0;
  double time_s = 0.0;            // sum of dt over accepted steps
  double saturated_time_s = 0.0;  // sum of dt over steps whose output was limited
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual ControlOutput compute(const NavState& state, const Reference& ref, double dt_s) = 0;
  // Clears integrators, filters, observers and statistics (a new run or a mode switch).
  virtual void reset() = 0;
  // Clears the internal state (integrators, observers) of the selected axes [X, Y, Z, N] only,
  // keeping the others and the statistics: after a spell in which the stack overrode those axes'
  // output (the mission's blind hold), so that no stale integral acts when they come back.
  // A stateless law does nothing.
  virtual void reset_axes(const std::array<bool, 4>& axes) = 0;
  virtual std::string name() const = 0;

  const ControlStats& stats() const { return stats_; }
  const WrenchLimiter& limiter() const { return limiter_; }

 protected:
  explicit Controller(WrenchLimiter limiter) : limiter_(std::move(limiter)) {}

  // True when state, reference and dt are finite and usable; otherwise fills `out` as rejected.
  bool accept_inputs(const NavState& state, const Reference& ref, double dt_s, ControlOutput& out);
  // Clamps out.tau_B_unsaturated per axis to +-axis_limit, then through the limiter into out.tau_B;
  // sets saturated/saturation_scale and updates the statistics.
  void finish(ControlOutput& out, double dt_s,
              const Vector4d& axis_limit = Vector4d::Constant(std::numeric_limits<double>::infinity()));
  void reset_stats() { stats_ = {}; }

 private:
  WrenchLimiter limiter_;
  ControlStats stats_;
};

}  // namespace netpen::control
