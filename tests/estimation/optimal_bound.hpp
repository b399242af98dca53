#pragma once
// The error of the optimal linear filter for one horizontal axis of the synthetic test, as an
// independent yardstick for what latency must cost (no EKF code involved). Per axis, with
// identity mounting:
//   p' = v,  v' = g th - b_a + n_a,  th' = -b_g + n_g,  b_a' = n_ba,  b_g' = n_bg,
// the IMU being a known input (its noise the process noise), the rig pose measuring p and the
// tilt th at pose_hz. The model is discretised exactly (Van Loan) at the IMU step, the Riccati
// recursion runs from the EKF's initial covariance over the script, and the output covariance at
// each IMU step is the filtered one from `latency` earlier, predicted forward: that is all the
// information a causal filter has then.
// Neglected (so the EKF may differ by a few percent): yaw rotating the body-frame biases, and the
// sampling offsets of the poses within an IMU step.
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include "synthetic.hpp"

namespace netpen::estimation::test {

struct AxisBound {
  double pos_rmse_m = 0.0;
  double vel_rmse_m_s = 0.0;
};

// RMS over the IMU steps after settle_s of the optimal per-axis errors, for a pose delivered
// `latency_s` after capture and used from the next IMU sample on.
inline AxisBound optimal_axis_error(const SensorNoise& n, const Script& sc, double latency_s, double settle_s,
                                    double init_velocity_std, double init_gyro_bias_std, double init_accel_bias_std) {
  using M = Eigen::Matrix<double, 5, 5>;
  const double dt = 1.0 / sc.imu_hz;
  M A = M::Zero();
  A(0, 1) = 1.0;
  A(1, 2) = kG;
  A(1, 3) = -1.0;
  A(2, 4) = -1.0;
  M Qc = M::Zero();
  Qc(1, 1) = n.accel_density * n.accel_density;
  Qc(2, 2) = n.gyro_density * n.gyro_density;
  Qc(3, 3) = n.accel_rw * n.accel_rw;
  Qc(4, 4) = n.gyro_rw * n.gyro_rw;
  // Van Loan: expm([[-A, Qc], [0, A^T]] dt) = [[., F^-1 Qd], [0, F^T]].
  Eigen::Matrix<double, 10, 10> V = Eigen::Matrix<double, 10, 10>::Zero();
  V.topLeftCorner<5, 5>() = -A * dt;
  V.topRightCorner<5, 5>() = Qc * dt;
  V.bottomRightCorner<5, 5>() = A.transpose() * dt;
  const Eigen::Matrix<double, 10, 10> E = V.exp();
  const M F = E.bottomRightCorner<5, 5>().transpose();
  const M Qd = F * E.topRightCorner<5, 5>();

  Eigen::Matrix<double, 2, 5> H = Eigen::Matrix<double, 2, 5>::Zero();
  H(0, 0) = 1.0;
  H(1, 2) = 1.0;
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  R(0, 0) = n.pose_pos_std * n.pose_pos_std;
  R(1, 1) = n.pose_rot_std * n.pose_rot_std;

  const int steps = static_cast<int>(sc.duration_s * sc.imu_hz);
  const int per_pose = static_cast<int>(std::lround(sc.imu_hz / sc.pose_hz));
  // A pose captured just after step k is in the output from step k + 1 + round(latency / dt).
  const int lag = 1 + static_cast<int>(std::lround(latency_s / dt));
  std::vector<M> filtered(static_cast<std::size_t>(steps) + 1);
  // The filter starts at the first pose: its position and tilt from it, the rest from the config.
  M P = M::Zero();
  P(1, 1) = init_velocity_std * init_velocity_std;
  P(3, 3) = init_accel_bias_std * init_accel_bias_std;
  P(4, 4) = init_gyro_bias_std * init_gyro_bias_std;
  P(0, 0) = R(0, 0);
  P(2, 2) = R(1, 1);
  filtered[0] = P;
  for (int k = 1; k <= steps; ++k) {
    P = F * P * F.transpose() + Qd;
    const bool dropped = k * dt >= sc.dropout_start_s && k * dt < sc.dropout_end_s;
    if (k % per_pose == 0 && !dropped) {
      const Eigen::Matrix2d S = H * P * H.transpose() + R;
      const Eigen::Matrix<double, 5, 2> K = P * H.transpose() * S.inverse();
      const M IKH = M::Identity() - K * H;
      P = IKH * P * IKH.transpose() + K * R * K.transpose();
    }
    filtered[static_cast<std::size_t>(k)] = P;
  }
  double se_p = 0.0, se_v = 0.0;
  int cnt = 0;
  for (int k = 0; k <= steps; ++k) {
    if (k * dt < settle_s || k < lag) continue;
    M Pk = filtered[static_cast<std::size_t>(k - lag)];
    for (int j = 0; j < lag; ++j) Pk = F * Pk * F.transpose() + Qd;
    se_p += Pk(0, 0);
    se_v += Pk(1, 1);
    ++cnt;
  }
  return {std::sqrt(se_p / cnt), std::sqrt(se_v / cnt)};
}

}  // namespace netpen::estimation::test
