#pragma once
// estimation::Ekf: an error-state EKF fusing IMU, depth, DVL and the localizer's rig pose into a
// NavState (docs/estimation.md has the derivation and the reasons for each choice).
//
// Nominal state: p_W (NED), q_WB, v_W (world velocity), w_B (body rate), b_g, b_a (IMU biases,
// IMU frame). Error state (18): [dp, dtheta, dv_W, dw_B, db_g, db_a], attitude error
// right-multiplied (R = R_hat * exp(dtheta)), the convention of core/msgs.hpp.
//
// Prediction: strapdown from the IMU (gyro and specific force, gravity removed with the
// estimated attitude); w_B then follows the gyro. Without an IMU (or across an IMU gap): a
// constant-velocity, constant-rate model driven by white (angular) acceleration.
//
// Time: every add_* call carries its stamp. Measurements older than the newest one are fused
// at their own stamp by rolling back to the history entry before it and re-applying all
// younger entries (robot_localization's smooth_lagged_data). The rig pose is fused at its
// capture_stamp. Stamps older than the history are rejected and counted.
//
// Robustness: any non-finite field, an invalid covariance or an out-of-range value rejects the
// whole message before it touches the state. Each update is gated on its Mahalanobis distance.
// A non-finite state or a covariance that is no longer positive definite resets the filter
// (reported in stats().events).
//
// No allocation on the per-sample path: the history is a ring buffer sized at construction.
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "netpen/core/msgs.hpp"
#include "netpen/estimation/ekf_params.hpp"
#include "netpen/estimation/ring_buffer.hpp"

namespace netpen::estimation {

inline constexpr int kErrorDim = 18;
using ErrorCovariance = Eigen::Matrix<double, kErrorDim, kErrorDim>;
using ErrorVector = Eigen::Matrix<double, kErrorDim, 1>;

// Offsets of the blocks of the error state.
struct ErrorIndex {
  static constexpr int p = 0, theta = 3, v = 6, w = 9, bg = 12, ba = 15;
};

enum class Sensor : int { kImu = 0, kDepth, kDvl, kRigPose, kGravity };
inline constexpr int kSensorCount = 5;
const char* sensor_name(Sensor s);

struct SensorStats {
  std::int64_t received = 0;
  std::int64_t accepted = 0;
  std::int64_t rejected_outlier = 0;     // Mahalanobis gate
  std::int64_t rejected_non_finite = 0;  // NaN/inf in any field
  std::int64_t rejected_invalid = 0;     // out of range, bad covariance/rotation, no DVL lock
  std::int64_t too_old = 0;              // older than the history
  std::int64_t before_init = 0;          // arrived before the filter was initialised
  std::int64_t ignored = 0;              // sensor disabled in the config
  std::int64_t failed_numerically = 0;   // the update broke the covariance: filter reset
  std::int64_t delayed = 0;              // fused by rolling back the history (also in accepted)
};

enum class EventKind { kInitialized, kReset, kTimeJumpReset, kImuGap, kPoseReset };

struct EkfEvent {
  Time stamp = 0;
  EventKind kind = EventKind::kInitialized;
  std::string what;
};

struct EkfStats {
  std::array<SensorStats, kSensorCount> sensors{};
  std::int64_t initializations = 0;
  std::int64_t resets = 0;  // health resets and time-jump resets
  // Resets of position and attitude to the rig pose after sustained rejection (PoseResetParams),
  // and the capture stamp of the last one (-1: none).
  std::int64_t pose_resets = 0;
  Time last_pose_reset_stamp = -1;
  std::int64_t imu_gaps = 0;
  std::int64_t rollbacks = 0;
  std::int64_t replayed = 0;  // history entries re-applied by rollbacks
  std::vector<EkfEvent> events;  // the most recent kMaxEvents

  static constexpr std::size_t kMaxEvents = 256;
  const SensorStats& of(Sensor s) const { return sensors[static_cast<int>(s)]; }
};

class Ekf {
 public:
  explicit Ekf(const EkfParams& params);

  void add_imu(const ImuSample& m);
  void add_depth(const DepthSample& m);
  void add_dvl(const DvlSample& m);
  // Fused at m.capture_stamp; m.delivery_stamp only validates the latency.
  void add_rig_pose(const RigPoseMeasurement& m);

  // Starts the filter at X_WB, at rest, with the configured initial covariance. Clears the
  // history. Needed with init_mode "explicit"; optional otherwise.
  void initialize(const Pose3& X_WB, Time stamp);

  bool initialized() const { return cur_.initialized; }
  // The estimate at the newest stamp fused so far (the IMU rate when an IMU runs).
  NavState state() const;
  // The estimate propagated to t without changing the filter: forward from the newest state,
  // or from the history when t is older. valid=false if t is older than the history.
  NavState predict_to(Time t) const;

  // The full 18-dimensional error covariance (for diagnostics and tests).
  const ErrorCovariance& error_covariance() const { return cur_.P; }
  Eigen::Vector3d gyro_bias_rad_s() const { return cur_.x.bg; }
  Eigen::Vector3d accel_bias_m_s2() const { return cur_.x.ba; }

  const EkfStats& stats() const { return stats_; }
  const EkfParams& params() const { return params_; }

 private:
  struct Nominal {
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
    Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d w_B = Eigen::Vector3d::Zero();
    Eigen::Vector3d bg = Eigen::Vector3d::Zero();
    Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  };
  struct FilterState {
    Time t = 0;
    bool initialized = false;
    Nominal x;
    ErrorCovariance P = ErrorCovariance::Identity();
    bool has_imu = false;
    ImuSample last_imu;      // held between samples (zero-order hold)
    // Gravity alignment: raw IMU readings summed over the current window, and the start of the
    // current quiet stretch (-1 while moving).
    Eigen::Vector3d win_accel_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d win_gyro_sum = Eigen::Vector3d::Zero();
    int win_count = 0;
    Time win_start = 0;
    Time quiet_since = -1;
    Time last_full_check = 0;  // of the covariance's positive definiteness
    double imu_period_s = 0.0;  // the last interval between IMU samples (0: none yet)
    // Rig poses waiting to start the filter (InitializationParams) and rejected rig poses
    // (PoseResetParams): a run of mutually consistent body poses. Part of the state so that a
    // rollback replays the same decisions.
    struct PoseRun {
      int count = 0;
      Time first = 0, last = 0;
      Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
      Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
      Matrix6d C = Matrix6d::Identity();  // the last member's covariance, [rot (body), pos (world)]
    };
    PoseRun init_run;
    PoseRun reject_run;
  };
  using Payload = std::variant<ImuSample, DepthSample, DvlSample, RigPoseMeasurement>;
  struct Entry {
    Time stamp = 0;
    Payload m;
    FilterState after;
  };
  enum class Outcome { kAccepted, kOutlier, kBeforeInit, kIgnored, kNumerical };

  void process(Sensor sensor, Time stamp, const Payload& m);
  // Fuses m into s; `before` is s as it was before (for a reset), never aliasing s.
  Outcome apply(FilterState& s, const Payload& m, bool first_time, const FilterState& before);
  Outcome apply_imu(FilterState& s, const ImuSample& m, bool first_time);
  Outcome apply_depth(FilterState& s, const DepthSample& m, bool first_time);
  Outcome apply_dvl(FilterState& s, const DvlSample& m, bool first_time);
  Outcome apply_rig_pose(FilterState& s, const RigPoseMeasurement& m, bool first_time);
  // Returns false if the correction failed numerically.
  bool gravity_alignment(FilterState& s, const ImuSample& m, bool first_time);
  // Initialises from the configured initial state when init_mode asks for it.
  bool maybe_initialize_from_config(FilterState& s, Time t, bool first_time);
  NavState to_nav(const FilterState& s) const;

  void propagate(FilterState& s, Time t, const ImuSample* next) const;
  void propagate_strapdown(FilterState& s, double dt, const ImuSample& next) const;
  void propagate_kinematic(FilterState& s, double dt) const;
  // Fixed-size corrections (N = 1, 3, 6): masked-out rows are padded with r = 0, H = 0, R = I,
  // which leaves the update and the Mahalanobis distance exactly as without them, and keeps
  // every product fixed-size and off the heap.
  template <int N>
  Outcome correct(FilterState& s, const Eigen::Matrix<double, N, 1>& r, const Eigen::Matrix<double, N, kErrorDim>& H,
                  const Eigen::Matrix<double, N, N>& R, double threshold) const;

  void initialize_state(FilterState& s, Time t, const Nominal& x, const Matrix6d* pose_cov) const;
  // Sets position and attitude to the measured body pose with covariance C ([rot, pos]).
  void reset_pose(FilterState& s, const Eigen::Vector3d& p_WB, const Eigen::Matrix3d& R_WB_meas, const Matrix6d& C_meas) const;
  Nominal initial_nominal() const;
  bool healthy(const FilterState& s, bool full_check) const;
  void reset_after_failure(FilterState& s, const FilterState& before, const char* why);
  void record(Time t, EventKind kind, std::string what);
  void note_outcome(Sensor sensor, Outcome o, bool delayed);
  void trim_history();

  EkfParams params_;
  // Extrinsics, cached.
  Eigen::Matrix3d R_BI_, R_BD_, R_BG_;
  Eigen::Vector3d p_BI_, p_BD_, p_BG_;
  ErrorCovariance P0_;
  Time history_length_;

  FilterState cur_;
  RingBuffer<Entry> history_;
  EkfStats stats_;
  // Sensor of the message currently being fused for the first time (for stats and events).
  Sensor current_sensor_ = Sensor::kImu;
};

}  // namespace netpen::estimation
