#pragma once
// Test helper: the nominal 4-DoF plant (model::Rov4Dof, body frame) integrated with classic RK4, with
// a static controller evaluated at every RK4 stage so that the loop is the continuous-time one.
#include <functional>

#include "netpen/control/controller.hpp"
#include "netpen/model/rov4dof.hpp"

namespace netpen::control::testing {

struct State4 {
  Vector4d eta = Vector4d::Zero();  // [x y z psi] NED
  Vector4d nu = Vector4d::Zero();   // [u v w r] FRD
};

inline NavState nav_from(const State4& s, Time stamp = 0) {
  NavState n;
  n.stamp = stamp;
  n.valid = true;
  n.p_WB_m = s.eta.head<3>();
  n.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(s.eta[3], Eigen::Vector3d::UnitZ()));
  n.v_B_m_s = s.nu.head<3>();
  n.w_B_rad_s = Eigen::Vector3d(0, 0, s.nu[3]);
  return n;
}

// One RK4 step of the body-frame model with tau(t, state) re-evaluated at each stage.
inline State4 rk4_step(const model::Rov4Dof& plant, const State4& x, double t, double h,
                       const std::function<Wrench4(double, const State4&)>& tau,
                       const Vector4d& tau_d = Vector4d::Zero()) {
  const auto f = [&](double ts, const State4& s) {
    State4 d;
    d.eta = model::Rov4Dof::J(s.eta[3]) * s.nu;
    d.nu = plant.body_acceleration(s.nu, tau(ts, s), tau_d);
    return d;
  };
  const auto add = [](const State4& a, const State4& b, double k) {
    return State4{a.eta + k * b.eta, a.nu + k * b.nu};
  };
  const State4 k1 = f(t, x);
  const State4 k2 = f(t + h / 2, add(x, k1, h / 2));
  const State4 k3 = f(t + h / 2, add(x, k2, h / 2));
  const State4 k4 = f(t + h, add(x, k3, h));
  return State4{x.eta + h / 6 * (k1.eta + 2 * k2.eta + 2 * k3.eta + k4.eta),
                x.nu + h / 6 * (k1.nu + 2 * k2.nu + 2 * k3.nu + k4.nu)};
}

}  // namespace netpen::control::testing
