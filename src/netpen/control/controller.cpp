#include "netpen/control/controller.hpp"

#include <cmath>

namespace netpen::control {

bool Controller::accept_inputs(const NavState& state, const Reference& ref, double dt_s, ControlOutput& out) {
  const bool ok = state.valid && std::isfinite(dt_s) && dt_s > 0.0 && state.p_WB_m.allFinite() &&
                  state.q_WB.coeffs().allFinite() && state.q_WB.norm() > 0.5 && state.v_B_m_s.allFinite() &&
                  state.w_B_rad_s.allFinite() && ref.eta_d.allFinite() && ref.eta_dot_d.allFinite() &&
                  ref.eta_ddot_d.allFinite();
  if (!ok) {
    out = ControlOutput{};
    out.rejected_input = true;
    ++stats_.rejected_inputs;
  }
  return ok;
}

void Controller::finish(ControlOutput& out, double dt_s, const Vector4d& axis_limit) {
  const Wrench4 clamped = out.tau_B_unsaturated.cwiseMax(-axis_limit).cwiseMin(axis_limit);
  out.tau_B = limiter_.limit(clamped);
  out.saturated = false;
  for (int j = 0; j < 4; ++j) {
    const double u = out.tau_B_unsaturated[j];
    out.saturation_scale[j] = u != 0.0 ? out.tau_B[j] / u : 1.0;
    if (out.tau_B[j] != u) out.saturated = true;
  }
  ++stats_.steps;
  stats_.time_s += dt_s;
  if (out.saturated) {
    ++stats_.saturated_steps;
    stats_.saturated_time_s += dt_s;
  }
}

}  // namespace netpen::control
