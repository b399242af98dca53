#include "tankline.hpp"

#include <cmath>
#include <random>

#include "netpen/core/angles.hpp"
#include "netpen/model/thruster_allocation.hpp"
#include "netpen/sim/plant.hpp"

namespace netpen::control::eval {

TanklineCase current_and_noise_case() {
  TanklineCase c;
  c.current_W_m_s = Eigen::Vector3d(0.2, 0.0, 0.0);
  c.noise_position_m = 0.002;
  c.noise_yaw_rad = deg_to_rad(0.3);
  c.noise_velocity_m_s = 0.01;
  c.noise_yaw_rate_rad_s = deg_to_rad(0.5);
  return c;
}

namespace {

// Along-track offset s(t), speed and acceleration: hold, raised-cosine acceleration ramp, cruise.
void along_track(const TanklineCase& c, double t, double* s, double* v, double* a) {
  const double t1 = c.hold_s, T = c.ramp_s, V = c.speed_m_s;
  if (t <= t1) {
    *s = *v = *a = 0.0;
  } else if (t <= t1 + T) {
    const double tau = t - t1;
    *a = V / T * (1.0 - std::cos(2.0 * kPi * tau / T));
    *v = V / T * (tau - T / (2.0 * kPi) * std::sin(2.0 * kPi * tau / T));
    *s = V / T * (0.5 * tau * tau + T * T / (4.0 * kPi * kPi) * (std::cos(2.0 * kPi * tau / T) - 1.0));
  } else {
    *a = 0.0;
    *v = V;
    *s = V * T / 2.0 + V * (t - t1 - T);
  }
}

}  // namespace

TanklineResult run_tankline(Controller& controller, const model::VehicleParams& vehicle, const TanklineCase& c) {
  const model::ThrustAllocator allocator(vehicle.geometry, vehicle.t200, vehicle.allocation);
  sim::TruthState x0;
  x0.p_WB_m = c.start_W_m;
  sim::Plant plant(vehicle, sim::PlantParams{}, x0);
  const double h = plant.dt_s();
  const int substeps = static_cast<int>(std::lround(1.0 / (c.control_rate_hz * h)));
  const double dt_ctrl = substeps * h;
  const int n_ctrl = static_cast<int>(std::lround(c.duration_s / dt_ctrl));

  std::mt19937 rng(c.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  controller.reset();

  TanklineResult r;
  ThrusterCommands last{};
  double sum_x = 0, sum_z = 0, sum_yaw = 0, sum_f2 = 0, chatter = 0;
  long n_f = 0, n_scored = 0;
  double scored_time = 0, saturated_time = 0;
  for (int k = 0; k < n_ctrl; ++k) {
    const double t = k * dt_ctrl;
    double s, v, a;
    along_track(c, t, &s, &v, &a);
    Reference ref;
    ref.stamp = from_seconds(t);
    ref.eta_d = Vector4d(c.start_W_m.x(), c.start_W_m.y() + s, c.start_W_m.z(), 0.0);
    ref.eta_dot_d = Vector4d(0.0, v, 0.0, 0.0);
    ref.eta_ddot_d = Vector4d(0.0, a, 0.0, 0.0);

    const sim::TruthState& truth = plant.state();
    const bool scored = t >= c.hold_s;
    if (scored) {
      const Vector4d eta = truth.eta();
      sum_x += std::abs(eta[0] - ref.eta_d[0]);
      sum_z += std::abs(eta[2] - ref.eta_d[2]);
      sum_yaw += std::abs(angle_diff(eta[3], ref.eta_d[3]));
      r.max_abs_x_m = std::max(r.max_abs_x_m, std::abs(eta[0] - ref.eta_d[0]));
      ++n_scored;
    }

    NavState nav;
    nav.stamp = from_seconds(t);
    nav.valid = true;
    nav.p_WB_m = truth.p_WB_m + c.noise_position_m * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    nav.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(c.noise_yaw_rad * n01(rng), Eigen::Vector3d::UnitZ())) * truth.q_WB;
    nav.v_B_m_s = truth.v_B_m_s + c.noise_velocity_m_s * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    nav.w_B_rad_s = truth.w_B_rad_s + Eigen::Vector3d(0, 0, c.noise_yaw_rate_rad_s * n01(rng));

    const ControlOutput out = controller.compute(nav, ref, dt_ctrl);
    const ThrusterCommands cmd = allocator.allocate(out.tau_B);
    if (scored) {
      scored_time += dt_ctrl;
      if (out.saturated) saturated_time += dt_ctrl;
    }
    if (scored && k > 0) {
      double d = 0;
      for (int i = 0; i < kThrusterCount; ++i) d += std::abs(cmd[static_cast<std::size_t>(i)] - last[static_cast<std::size_t>(i)]);
      chatter += d / kThrusterCount;
    }
    last = cmd;
    for (int i = 0; i < substeps; ++i) {
      plant.step(cmd, c.current_W_m_s);
      if (!scored) continue;
      r.energy_J += plant.electrical_power_W() * h;
      for (double f : plant.thrust_N()) sum_f2 += f * f;
      n_f += kThrusterCount;
    }
  }
  r.mae_x_m = sum_x / static_cast<double>(n_scored);
  r.mae_z_m = sum_z / static_cast<double>(n_scored);
  r.mae_yaw_rad = sum_yaw / static_cast<double>(n_scored);
  r.rms_thrust_N = std::sqrt(sum_f2 / static_cast<double>(n_f));
  r.chatter_per_s = chatter / scored_time;
  r.saturated_fraction = saturated_time / scored_time;
  return r;
}

}  // namespace netpen::control::eval
