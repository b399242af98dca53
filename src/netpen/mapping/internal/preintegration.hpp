#pragma once
// Gyro + DVL preintegration (dead reckoning) between two stamps, with the gyro-bias Jacobians.
//
// Contract: the relative motion of the rig from t0 to t1 in the frame of the rig at t0,
//   dR = prod exp(dt (w_k - b)),  dp = sum dR_(k-1/2) v_k dt,
// the gyro held (zero-order) from each sample, the DVL velocity linearly interpolated at each
// step's midpoint; and, to first order in a bias change db about the bias b used,
//   dR(b + db) = dR(b) exp(J_R db),  dp(b + db) = dp(b) + J_p db.
// A gap in either stream longer than max_gap_s breaks the link (nullopt). No I/O, no state beyond
// the copied (finite, valid) samples.
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netpen/core/msgs.hpp"
#include "netpen/core/time.hpp"
#include "netpen/mapping/map_builder.hpp"

namespace netpen::mapping::internal {

// [v]_x: skew(v) w = v x w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);
// exp of a rotation vector, as a unit quaternion (first order below 1e-12 rad).
Eigen::Quaterniond exp_q(const Eigen::Vector3d& w);

// Relative motion of the rig between two stamps, in the frame of the first, with the bias
// Jacobians of IMU preintegration (J_r ~ I per 200 Hz step, whose rotation is tiny).
struct DeadReckoning {
  Eigen::Quaterniond dR = Eigen::Quaterniond::Identity();
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J_R = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_p = Eigen::Matrix3d::Zero();
  double duration_s = 0;
  double distance_m = 0;
};

// One preintegration step of length dt with the bias-corrected rate w and the velocity v (rig
// frame): updates dp (midpoint rotation), J_p, J_R, dR and distance_m of d in place.
void preintegrate_step(DeadReckoning& d, const Eigen::Vector3d& w, const Eigen::Vector3d& v, double dt);

class DeadReckoner {
 public:
  DeadReckoner(const std::vector<ImuSample>& imu, const std::vector<DvlSample>& dvl, double max_gap_s);
  bool usable() const { return imu_.size() >= 2 && dvl_.size() >= 2; }

  // Gyro-bias estimates from stationary spans: runs of valid DVL samples all below max_speed,
  // anywhere in the recording (a pilot holds still at depth before setting off; at the surface the
  // waves rock the vehicle). Motion starts before the DVL shows it and a settling vehicle still
  // turns slowly, so trim_s is dropped from both ends (not from the start of a span that begins
  // with the recording: the vehicle was at rest before it). Spans shorter than min_s after the trim
  // are not used. A vehicle that holds its position can still rock (waves, tether): a span is only
  // taken as stationary if the gyro's scatter about its mean is within twice its white noise.
  struct StationarySpan {
    Time t0 = 0, t1 = 0;
    Eigen::Vector3d mean_gyro = Eigen::Vector3d::Zero();
    double length_s() const { return to_seconds(t1 - t0); }
  };
  std::vector<StationarySpan> stationary_spans(double max_speed, double min_s, double trim_s,
                                               double gyro_noise_density,
                                               const std::vector<DvlSample>& all_dvl) const;

  // The preintegrated motion from t0 to t1 at gyro bias `bias` (see the contract above).
  std::optional<DeadReckoning> integrate(Time t0, Time t1, const Eigen::Vector3d& bias) const;

 private:
  Time max_gap_;
  std::vector<ImuSample> imu_;
  std::vector<DvlSample> dvl_;
};

// 1-sigma (per axis) of a dead-reckoned link of duration T and path length d: gyro angle random
// walk and bias random walk for the rotation; DVL white noise, a systematic velocity error and the
// heading error acting over the distance travelled (a heading error growing along the path
// displaces the end by ~ theta d / sqrt 3). extra_bias_rad_s: bias uncertainty not estimated in the
// graph (initialisation ranking only). Returns (rotation rad, position m).
std::pair<double, double> link_sigmas(const MapBuilderParams::Odometry& o, double T, double d,
                                      double extra_bias_rad_s = 0.0);

}  // namespace netpen::mapping::internal
