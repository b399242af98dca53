#include "netpen/sim/plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

#include "netpen/io/yaml_node.hpp"

namespace netpen::sim {

PlantParams parse_plant_params(const io::YamlNode& node) {
  PlantParams p;
  p.rate_hz = node.get_double("rate_hz", p.rate_hz, io::Range::closed(10.0, 100000.0));
  p.thruster_dynamics = node.get_bool("thruster_dynamics", p.thruster_dynamics);
  p.damping = node.get_bool("damping", p.damping);
  node.expect_done();
  return p;
}

Plant::Plant(const model::VehicleParams& vehicle, const PlantParams& params, const TruthState& initial)
    : body_(vehicle.body, params.damping),
      t200_(vehicle.t200),
      B6_(vehicle.geometry.matrix6()),
      params_(params),
      dt_s_(1.0 / params.rate_hz) {
  if (!(params.rate_hz > 0.0) || !std::isfinite(params.rate_hz)) throw std::invalid_argument("Plant: rate_hz must be > 0");
  if (params.damping) {
    // Explicit RK4 is stable for a decaying mode lambda only while |lambda dt| stays inside its
    // stability region (2.785 on the negative real axis). The linear damping's modes are the
    // eigenvalues of M^-1 D_lin; a step past the bound grows without limit to inf and NaN.
    const Matrix6d D = vehicle.body.linear_damping.asDiagonal();
    const double rho = (body_.M_inv() * D).eigenvalues().cwiseAbs().maxCoeff();
    constexpr double kRk4RealAxisBound = 2.785;
    if (rho * dt_s_ > kRk4RealAxisBound) {
      throw std::invalid_argument("Plant: the linear damping is too stiff for rate_hz " +
                                  std::to_string(params.rate_hz) + ": its fastest mode decays at " +
                                  std::to_string(rho) + " 1/s, and RK4 needs rate_hz >= " +
                                  std::to_string(rho / kRk4RealAxisBound) +
                                  " for it (raise the plant rate or lower linear_damping)");
    }
  }
  reset(initial);
}

void Plant::reset(const TruthState& state) {
  if (!state.p_WB_m.allFinite() || !state.q_WB.coeffs().allFinite() || !state.v_B_m_s.allFinite() ||
      !state.w_B_rad_s.allFinite() || state.q_WB.norm() < 1e-9) {
    throw std::invalid_argument("Plant: initial state must be finite with a non-zero quaternion");
  }
  state_ = state;
  state_.q_WB.normalize();
  thrust_N_.fill(0.0);
}

Plant::State Plant::pack() const {
  State x;
  x.segment<3>(0) = state_.p_WB_m;
  x[3] = state_.q_WB.w();
  x[4] = state_.q_WB.x();
  x[5] = state_.q_WB.y();
  x[6] = state_.q_WB.z();
  x.segment<3>(7) = state_.v_B_m_s;
  x.segment<3>(10) = state_.w_B_rad_s;
  for (int i = 0; i < kThrusterCount; ++i) x[13 + i] = thrust_N_[static_cast<std::size_t>(i)];
  return x;
}

void Plant::unpack(const State& x) {
  state_.p_WB_m = x.segment<3>(0);
  state_.q_WB = Eigen::Quaterniond(x[3], x[4], x[5], x[6]).normalized();
  state_.v_B_m_s = x.segment<3>(7);
  state_.w_B_rad_s = x.segment<3>(10);
  for (int i = 0; i < kThrusterCount; ++i) thrust_N_[static_cast<std::size_t>(i)] = x[13 + i];
}

Plant::State Plant::derivative(const State& x, const Eigen::Matrix<double, 6, 1>& thrust_target,
                               const Eigen::Vector3d& v_c_W, const Vector6d& ext) const {
  const Eigen::Quaterniond q = Eigen::Quaterniond(x[3], x[4], x[5], x[6]).normalized();
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Vector6d nu = x.segment<6>(7);
  const Eigen::Matrix<double, 6, 1> f = x.segment<6>(13);
  const Vector6d tau = B6_ * f + ext;
  State dx;
  dx.segment<3>(0) = R * nu.head<3>();
  // q_dot = 0.5 q (x) [0, w]
  const Eigen::Vector3d w = nu.tail<3>();
  dx[3] = -0.5 * (x[4] * w.x() + x[5] * w.y() + x[6] * w.z());
  dx[4] = 0.5 * (x[3] * w.x() + x[5] * w.z() - x[6] * w.y());
  dx[5] = 0.5 * (x[3] * w.y() + x[6] * w.x() - x[4] * w.z());
  dx[6] = 0.5 * (x[3] * w.z() + x[4] * w.y() - x[5] * w.x());
  dx.segment<6>(7) = body_.acceleration(nu, R, v_c_W, tau);
  if (params_.thruster_dynamics) {
    for (int i = 0; i < kThrusterCount; ++i) dx[13 + i] = t200_.thrust_rate_N_s(f[i], thrust_target[i]);
  } else {
    dx.segment<6>(13).setZero();
  }
  return dx;
}

void Plant::step(const ThrusterCommands& commands, const Eigen::Vector3d& v_current_W_m_s,
                 const Vector6d& external_wrench_B, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) throw std::invalid_argument("Plant::step: dt_s must be > 0");
  Eigen::Matrix<double, 6, 1> target;
  for (int i = 0; i < kThrusterCount; ++i) {
    double c = commands[static_cast<std::size_t>(i)];
    if (!std::isfinite(c)) {
      ++rejected_commands_;
      c = 0.0;
    }
    target[i] = thrust_scale_[static_cast<std::size_t>(i)] * t200_.thrust_from_command_N(c);
  }
  const Eigen::Vector3d v_c = v_current_W_m_s.allFinite() ? v_current_W_m_s : Eigen::Vector3d::Zero();
  const Vector6d ext = external_wrench_B.allFinite() ? external_wrench_B : Vector6d::Zero();
  State x = pack();
  if (!params_.thruster_dynamics) x.segment<6>(13) = target;
  const State k1 = derivative(x, target, v_c, ext);
  const State k2 = derivative(x + 0.5 * dt_s * k1, target, v_c, ext);
  const State k3 = derivative(x + 0.5 * dt_s * k2, target, v_c, ext);
  const State k4 = derivative(x + dt_s * k3, target, v_c, ext);
  x += (dt_s / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  if (!x.allFinite()) {
    // The state is kept at its last finite value; continuing would only write NaN.
    throw std::runtime_error("Plant: the state became non-finite in the step from t = " +
                             std::to_string(to_seconds(state_.stamp)) + " s (dt " + std::to_string(dt_s) +
                             " s): the vehicle model is too stiff for this step (damping or added mass), or "
                             "the inputs are out of range");
  }
  unpack(x);
  state_.stamp += from_seconds(dt_s);
  // Accelerations at the new state (for the IMU): a_W = R (v_dot + w x v).
  const State dx = derivative(pack(), target, v_c, ext);
  const Eigen::Matrix3d R = state_.q_WB.toRotationMatrix();
  state_.a_W_m_s2 = R * (dx.segment<3>(7) + state_.w_B_rad_s.cross(state_.v_B_m_s));
  state_.alpha_B_rad_s2 = dx.segment<3>(10);
}

void Plant::set_thrust_scale(const std::array<double, kThrusterCount>& scale) {
  for (double v : scale) {
    if (!(v >= 0.0 && v <= 1.0)) throw std::invalid_argument("Plant::set_thrust_scale: each scale must be in [0, 1]");
  }
  thrust_scale_ = scale;
}

Vector6d Plant::thruster_wrench_B() const {
  return B6_ * Eigen::Map<const Eigen::Matrix<double, kThrusterCount, 1>>(thrust_N_.data());
}

double Plant::electrical_power_W() const {
  double p = 0.0;
  for (double f : thrust_N_) p += t200_.electrical_power_W(f);
  return p;
}

double Plant::mechanical_energy_J() const {
  Vector6d nu;
  nu << state_.v_B_m_s, state_.w_B_rad_s;
  return body_.kinetic_energy_J(nu) + body_.potential_energy_J(state_.p_WB_m, state_.q_WB.toRotationMatrix());
}

}  // namespace netpen::sim
