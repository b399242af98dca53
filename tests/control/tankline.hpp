#pragma once
// Closed-loop evaluation of a controller on the 6-DoF truth plant (sim::Plant, T200 lag, allocator)
// with ground-truth state (optionally noisy) on the paper's tank-line pass: a straight net-facing
// pass along body y at 0.1 m/s, heading 0 (facing the net, which is normal to world x).
// Used by the control_tankline program (figures in docs/control.md) and by a short test.
#include <memory>
#include <string>

#include "netpen/control/controller.hpp"
#include "netpen/model/vehicle_params.hpp"

namespace netpen::control::eval {

struct TanklineCase {
  double duration_s = 23.0;         // hold + ramp + about 15 s of cruise (1.65 m of the tank's 2.59 m wall)
  double control_rate_hz = 50.0;
  double speed_m_s = 0.1;
  double hold_s = 5.0;              // station-keeping on the start point before the pass (not scored)
  double ramp_s = 3.0;              // smooth (raised-cosine acceleration) start to speed_m_s
  Eigen::Vector3d start_W_m = Eigen::Vector3d(0.6, -0.8, 0.3);  // NED; mid-depth of the 0.61 m tank
  Eigen::Vector3d current_W_m_s = Eigen::Vector3d::Zero();       // steady current
  // White noise on the state the controller sees (1 sigma): position (each axis), yaw, body velocity,
  // yaw rate. Zero = ground truth.
  double noise_position_m = 0.0;
  double noise_yaw_rad = 0.0;
  double noise_velocity_m_s = 0.0;
  double noise_yaw_rate_rad_s = 0.0;
  unsigned seed = 7;
};

// All figures are over the pass only (t >= hold_s): the hold lets every controller settle on the
// steady current first, as a vehicle would before starting an inspection line.
struct TanklineResult {
  double mae_x_m = 0, mae_z_m = 0, mae_yaw_rad = 0;  // truth vs reference, x = net-normal
  double max_abs_x_m = 0;
  double rms_thrust_N = 0;        // over time and the six thrusters (actual, lagged thrust)
  double energy_J = 0;            // electrical, T200 power model
  double chatter_per_s = 0;       // mean over steps of mean_i |c_i[k] - c_i[k-1]|, per second
  double saturated_fraction = 0;  // time the controller's output was limited / total
};

// A case with the "current + noise" settings of issue 7: 0.2 m/s across the path (toward the net,
// world +x), 2 mm / 0.3 deg state noise, and velocity noise of 0.01 m/s and 0.5 deg/s.
TanklineCase current_and_noise_case();

TanklineResult run_tankline(Controller& controller, const model::VehicleParams& vehicle, const TanklineCase& c);

}  // namespace netpen::control::eval
