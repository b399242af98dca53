#include "netpen/estimation/ekf.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Cholesky>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"

namespace netpen::estimation {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using I = ErrorIndex;

// A 3x3 block of the transition F = I + G, at block row i, block column j.
struct Block {
  int i = 0, j = 0;
  Matrix3d G;
};

// P <- (I + G) P (I + G)^T for a block-sparse G: two passes touching only the block rows and
// columns G has, instead of two dense 18x18 products.
void transform_covariance(ErrorCovariance& P, const Block* blocks, int n) {
  ErrorCovariance M = P;
  for (int k = 0; k < n; ++k) {
    M.middleRows<3>(blocks[k].i).noalias() += blocks[k].G * P.middleRows<3>(blocks[k].j);
  }
  P = M;
  for (int k = 0; k < n; ++k) {
    P.middleCols<3>(blocks[k].i).noalias() += M.middleCols<3>(blocks[k].j) * blocks[k].G.transpose();
  }
}

void symmetrize(ErrorCovariance& P) {
  for (int c = 0; c < kErrorDim; ++c) {
    for (int r = c + 1; r < kErrorDim; ++r) {
      const double m = 0.5 * (P(r, c) + P(c, r));
      P(r, c) = m;
      P(c, r) = m;
    }
  }
}

void add_diag(ErrorCovariance& P, int i, double var) {
  for (int k = 0; k < 3; ++k) P(i + k, i + k) += var;
}

// Discrete white-acceleration noise for a (position, velocity) pair of blocks.
void add_white_accel(ErrorCovariance& P, int ip, int iv, double q, double dt) {
  for (int k = 0; k < 3; ++k) {
    P(ip + k, ip + k) += q * dt * dt * dt / 3.0;
    P(ip + k, iv + k) += q * dt * dt / 2.0;
    P(iv + k, ip + k) += q * dt * dt / 2.0;
    P(iv + k, iv + k) += q * dt;
  }
}

// Rates of ZYX Euler angles from the body rate: d(rpy)/dt = T(rpy) w_B (Fossen eq. 2.29).
// For a right-multiplied error, d(rpy) = T(rpy) dtheta to first order.
Matrix3d euler_rate_matrix(const Vector3d& rpy) {
  const double sr = std::sin(rpy.x()), cr = std::cos(rpy.x());
  const double cp = std::cos(rpy.y()), tp = std::tan(rpy.y());
  Matrix3d T;
  T << 1, sr * tp, cr * tp, 0, cr, -sr, 0, sr / cp, cr / cp;
  return T;
}

bool finite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }

bool rotation_ok(const Matrix3d& R) {
  return (R.transpose() * R - Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 && R.determinant() > 0.0;
}

// Symmetric (to round-off) and positive definite.
bool covariance_ok(const Matrix6d& C) {
  if (!C.allFinite()) return false;
  const double scale = 1.0 + C.cwiseAbs().maxCoeff();
  if ((C - C.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  Eigen::LLT<Matrix6d> llt(0.5 * (C + C.transpose()));
  return llt.info() == Eigen::Success;
}

// Adds the body pose (t, p, R, covariance C ordered [rot (body), pos (world)]) to `run` if it
// continues it: at most max_gap_s after its last member and within the tolerances of it, or (when
// chi2_gate > 0) within that squared Mahalanobis distance of it against the sum of the two
// covariances. Otherwise restarts the run from this pose.
template <class Run>
void extend_run(Run& run, Time t, const Vector3d& p, const Matrix3d& R, const Matrix6d& C, double tol_p,
                double tol_r, double chi2_gate, double max_gap_s) {
  bool continues = run.count > 0 && t >= run.last && to_seconds(t - run.last) <= max_gap_s;
  if (continues) {
    const Vector3d dtheta = so3_log(run.R_WB.transpose() * R);
    const Vector3d dp = p - run.p_WB_m;
    bool agree = dp.norm() <= tol_p && dtheta.norm() <= tol_r;
    if (!agree && chi2_gate > 0.0) {
      Vector6d r;
      r << dtheta, dp;
      const Matrix6d sum = 0.5 * (run.C + C + (run.C + C).transpose());
      const Eigen::LDLT<Matrix6d> S(sum);
      if (S.info() == Eigen::Success && S.isPositive()) {
        const double d2 = r.dot(S.solve(r));
        agree = std::isfinite(d2) && d2 >= 0.0 && d2 <= chi2_gate;
      }
    }
    continues = agree;
  }
  if (!continues) {
    run.count = 0;
    run.first = t;
  }
  ++run.count;
  run.last = t;
  run.p_WB_m = p;
  run.R_WB = R;
  run.C = C;
}

}  // namespace

const char* sensor_name(Sensor s) {
  switch (s) {
    case Sensor::kImu: return "imu";
    case Sensor::kDepth: return "depth";
    case Sensor::kDvl: return "dvl";
    case Sensor::kRigPose: return "rig_pose";
    case Sensor::kGravity: return "gravity_alignment";
  }
  return "?";
}

Ekf::Ekf(const EkfParams& params)
    : params_(params),
      R_BI_(params.imu.X_BI.linear()),
      R_BD_(params.dvl.X_BD.linear()),
      R_BG_(params.rig_pose.X_BG.linear()),
      p_BI_(params.imu.X_BI.translation()),
      p_BD_(params.dvl.X_BD.translation()),
      p_BG_(params.rig_pose.X_BG.translation()),
      history_length_(from_seconds(params.history_length_s)),
      history_(static_cast<std::size_t>(std::max(2, params.history_capacity))) {
  const InitialState& in = params_.initial;
  Eigen::Matrix<double, kErrorDim, 1> sd;
  sd << in.position_std_m, in.attitude_std_rad, in.velocity_std_m_s, in.angular_rate_std_rad_s,
      in.gyro_bias_std_rad_s, in.accel_bias_std_m_s2;
  P0_ = sd.cwiseAbs2().asDiagonal();
}

// ---- public entry points ---------------------------------------------------------------------

void Ekf::add_imu(const ImuSample& m) {
  SensorStats& st = stats_.sensors[static_cast<int>(Sensor::kImu)];
  ++st.received;
  if (!m.gyro_rad_s.allFinite() || !m.accel_m_s2.allFinite()) {
    ++st.rejected_non_finite;
    return;
  }
  if (m.gyro_rad_s.norm() > params_.imu.max_gyro_rad_s || m.accel_m_s2.norm() > params_.imu.max_accel_m_s2) {
    ++st.rejected_invalid;
    return;
  }
  if (!params_.imu.enabled) {
    ++st.ignored;
    return;
  }
  process(Sensor::kImu, m.stamp, Payload(m));
}

void Ekf::add_depth(const DepthSample& m) {
  SensorStats& st = stats_.sensors[static_cast<int>(Sensor::kDepth)];
  ++st.received;
  if (!std::isfinite(m.depth_m)) {
    ++st.rejected_non_finite;
    return;
  }
  if (std::abs(m.depth_m) > params_.depth.max_depth_m) {
    ++st.rejected_invalid;
    return;
  }
  if (!params_.depth.enabled) {
    ++st.ignored;
    return;
  }
  process(Sensor::kDepth, m.stamp, Payload(m));
}

void Ekf::add_dvl(const DvlSample& m) {
  SensorStats& st = stats_.sensors[static_cast<int>(Sensor::kDvl)];
  ++st.received;
  if (!m.velocity_m_s.allFinite()) {
    ++st.rejected_non_finite;
    return;
  }
  if (!m.valid || m.velocity_m_s.norm() > params_.dvl.max_speed_m_s) {
    ++st.rejected_invalid;
    return;
  }
  if (!params_.dvl.enabled) {
    ++st.ignored;
    return;
  }
  process(Sensor::kDvl, m.stamp, Payload(m));
}

void Ekf::add_rig_pose(const RigPoseMeasurement& m) {
  SensorStats& st = stats_.sensors[static_cast<int>(Sensor::kRigPose)];
  ++st.received;
  if (!m.X_WG.matrix().allFinite() || !m.covariance.allFinite() || !std::isfinite(m.reprojection_rms_px)) {
    ++st.rejected_non_finite;
    return;
  }
  const Eigen::RowVector4d bottom = m.X_WG.matrix().row(3);
  const bool latency_ok = m.delivery_stamp >= m.capture_stamp &&
                          to_seconds(m.delivery_stamp - m.capture_stamp) <= params_.rig_pose.max_latency_s;
  if (!rotation_ok(m.X_WG.linear()) || !bottom.isApprox(Eigen::RowVector4d(0, 0, 0, 1)) ||
      !covariance_ok(m.covariance) || !latency_ok || m.tags_used < 0 || m.reprojection_rms_px < 0.0) {
    ++st.rejected_invalid;
    return;
  }
  if (!params_.rig_pose.enabled) {
    ++st.ignored;
    return;
  }
  process(Sensor::kRigPose, m.capture_stamp, Payload(m));
}

void Ekf::initialize(const Pose3& X_WB, Time stamp) {
  history_.clear();
  FilterState s;
  s.has_imu = cur_.has_imu;
  s.last_imu = cur_.last_imu;
  Nominal x = initial_nominal();
  x.q_WB = Eigen::Quaterniond(X_WB.linear()).normalized();
  x.p_W = X_WB.translation();
  x.v_W = Vector3d::Zero();
  initialize_state(s, stamp, x, nullptr);
  cur_ = s;
  ++stats_.initializations;
  record(stamp, EventKind::kInitialized, "initialize() called");
}

NavState Ekf::state() const { return to_nav(cur_); }

NavState Ekf::predict_to(Time t) const {
  const FilterState* base = nullptr;
  if (t >= cur_.t) {
    base = &cur_;
  } else {
    for (std::size_t k = history_.size(); k-- > 0;) {
      if (history_[k].stamp <= t) {
        base = &history_[k].after;
        break;
      }
    }
  }
  if (base == nullptr) {
    NavState n;
    n.stamp = t;
    n.valid = false;
    return n;
  }
  FilterState s = *base;
  propagate(s, t, nullptr);
  NavState n = to_nav(s);
  n.stamp = t;
  if (!healthy(s, false)) n.valid = false;
  return n;
}

NavState Ekf::to_nav(const FilterState& s) const {
  NavState n;
  n.stamp = s.t;
  n.valid = s.initialized;
  const Matrix3d R = s.x.q_WB.toRotationMatrix();
  n.p_WB_m = s.x.p_W;
  n.q_WB = s.x.q_WB;
  n.v_B_m_s = R.transpose() * s.x.v_W;
  n.w_B_rad_s = s.x.w_B;
  // [p, theta, v_B, w_B] from the error state; v_B = R^T v_W depends on the attitude error too.
  Eigen::Matrix<double, 12, kErrorDim> J = Eigen::Matrix<double, 12, kErrorDim>::Zero();
  J.block<3, 3>(0, I::p).setIdentity();
  J.block<3, 3>(3, I::theta).setIdentity();
  J.block<3, 3>(6, I::theta) = skew(n.v_B_m_s);
  J.block<3, 3>(6, I::v) = R.transpose();
  J.block<3, 3>(9, I::w).setIdentity();
  n.covariance = J * s.P * J.transpose();
  return n;
}

// ---- history -------------------------------------------------------------------------------

void Ekf::process(Sensor sensor, Time stamp, const Payload& m) {
  current_sensor_ = sensor;
  const bool have_history = !history_.empty();
  const Time latest = have_history ? history_.back().stamp : cur_.t;
  const bool in_order = have_history ? stamp >= latest : (!cur_.initialized || stamp >= cur_.t);

  if (!in_order && params_.reset_on_time_jump_s > 0.0 && latest - stamp > from_seconds(params_.reset_on_time_jump_s)) {
    ++stats_.resets;
    record(stamp, EventKind::kTimeJumpReset, std::string("time jumped back by ") +
                                                 std::to_string(to_seconds(latest - stamp)) + " s on " +
                                                 sensor_name(sensor) + ": filter restarted");
    history_.clear();
    cur_ = FilterState{};
    cur_.t = stamp;
    process(sensor, stamp, m);
    return;
  }

  if (in_order) {
    Outcome o;
    if (have_history) {
      o = apply(cur_, m, true, history_.back().after);  // cur_ == back().after before the step
    } else {
      const FilterState before = cur_;
      o = apply(cur_, m, true, before);
    }
    Entry& e = history_.push_back_slot();
    e.stamp = stamp;
    e.m = m;
    e.after = cur_;
    note_outcome(sensor, o, false);
    trim_history();
    return;
  }

  if (!have_history || stamp < history_.front().stamp) {
    ++stats_.sensors[static_cast<int>(sensor)].too_old;
    return;
  }

  // Roll back to the newest entry not younger than the measurement, fuse it there, replay.
  std::size_t idx = history_.size();
  while (idx > 0 && history_[idx - 1].stamp > stamp) --idx;  // idx >= 1: front().stamp <= stamp
  FilterState s = history_[idx - 1].after;
  const Outcome o = apply(s, m, true, history_[idx - 1].after);
  std::size_t pos = history_.insert(idx, Entry{stamp, m, s});
  for (std::size_t j = pos + 1; j < history_.size(); ++j) {
    apply(s, history_[j].m, false, history_[j - 1].after);
    history_[j].after = s;
    ++stats_.replayed;
  }
  cur_ = s;
  ++stats_.rollbacks;
  note_outcome(sensor, o, true);
  trim_history();
}

void Ekf::trim_history() {
  while (history_.size() > 1 && history_.front().stamp < history_.back().stamp - history_length_) history_.pop_front();
}

void Ekf::note_outcome(Sensor sensor, Outcome o, bool delayed) {
  SensorStats& st = stats_.sensors[static_cast<int>(sensor)];
  switch (o) {
    case Outcome::kAccepted:
      ++st.accepted;
      if (delayed) ++st.delayed;
      break;
    case Outcome::kOutlier: ++st.rejected_outlier; break;
    case Outcome::kBeforeInit: ++st.before_init; break;
    case Outcome::kIgnored: ++st.ignored; break;
    case Outcome::kNumerical: ++st.failed_numerically; break;
  }
}

void Ekf::record(Time t, EventKind kind, std::string what) {
  if (stats_.events.size() >= EkfStats::kMaxEvents) stats_.events.erase(stats_.events.begin());
  stats_.events.push_back(EkfEvent{t, kind, std::move(what)});
}

// ---- one step ------------------------------------------------------------------------------

Ekf::Outcome Ekf::apply(FilterState& s, const Payload& m, bool first_time, const FilterState& before) {
  Outcome o = Outcome::kIgnored;
  if (const auto* imu = std::get_if<ImuSample>(&m)) {
    o = apply_imu(s, *imu, first_time);
  } else if (const auto* d = std::get_if<DepthSample>(&m)) {
    o = apply_depth(s, *d, first_time);
  } else if (const auto* v = std::get_if<DvlSample>(&m)) {
    o = apply_dvl(s, *v, first_time);
  } else if (const auto* r = std::get_if<RigPoseMeasurement>(&m)) {
    o = apply_rig_pose(s, *r, first_time);
  }
  if (o == Outcome::kNumerical) {
    reset_after_failure(s, before, "innovation covariance not positive definite");
  } else if (s.initialized) {
    // Finiteness and a positive diagonal every step; the Cholesky test of positive
    // definiteness (the costly part) once per health_check_period_s.
    const bool full = to_seconds(s.t - s.last_full_check) >= params_.health_check_period_s;
    if (!healthy(s, full)) {
      reset_after_failure(s, before, "non-finite state or covariance not positive definite");
      if (o == Outcome::kAccepted) o = Outcome::kNumerical;
    } else if (full) {
      s.last_full_check = s.t;
    }
  }
  return o;
}

bool Ekf::maybe_initialize_from_config(FilterState& s, Time t, bool first_time) {
  if (s.initialized) return true;
  if (params_.init_mode != InitMode::kInitialState) return false;
  initialize_state(s, t, initial_nominal(), nullptr);
  if (first_time) {
    ++stats_.initializations;
    record(t, EventKind::kInitialized, "initialized from the configured initial state");
  }
  return true;
}

Ekf::Outcome Ekf::apply_imu(FilterState& s, const ImuSample& m, bool first_time) {
  if (!maybe_initialize_from_config(s, m.stamp, first_time)) {
    s.last_imu = m;
    s.has_imu = true;
    s.t = std::max(s.t, m.stamp);
    return Outcome::kBeforeInit;
  }
  if (s.has_imu && to_seconds(m.stamp - s.last_imu.stamp) > params_.imu.max_gap_s) {
    if (first_time) {
      ++stats_.imu_gaps;
      record(m.stamp, EventKind::kImuGap,
             "IMU gap of " + std::to_string(to_seconds(m.stamp - s.last_imu.stamp)) + " s bridged kinematically");
    }
  }
  if (s.has_imu && m.stamp > s.last_imu.stamp && to_seconds(m.stamp - s.last_imu.stamp) <= params_.imu.max_gap_s) {
    s.imu_period_s = to_seconds(m.stamp - s.last_imu.stamp);
  }
  propagate(s, m.stamp, &m);
  s.last_imu = m;
  s.has_imu = true;
  s.x.w_B = R_BI_ * (m.gyro_rad_s - s.x.bg);
  if (!gravity_alignment(s, m, first_time)) return Outcome::kNumerical;
  return Outcome::kAccepted;
}

bool Ekf::gravity_alignment(FilterState& s, const ImuSample& m, bool first_time) {
  const GravityAlignmentParams& gp = params_.gravity_alignment;
  if (!gp.enabled) return true;
  // Decide on window means: single samples are too noisy to tell "quiet" from "moving", and the
  // mean is also the better measurement.
  if (s.win_count == 0) s.win_start = m.stamp;
  s.win_accel_sum += m.accel_m_s2;
  s.win_gyro_sum += m.gyro_rad_s;
  ++s.win_count;
  if (to_seconds(m.stamp - s.win_start) < gp.update_period_s) return true;
  const Vector3d accel_mean = s.win_accel_sum / s.win_count;
  const Vector3d gyro_mean = s.win_gyro_sum / s.win_count;
  const Time window_start = s.win_start;
  s.win_accel_sum.setZero();
  s.win_gyro_sum.setZero();
  s.win_count = 0;
  const Vector3d f = accel_mean - s.x.ba;
  const Vector3d w = gyro_mean - s.x.bg;
  const bool quiet =
      std::abs(f.norm() - params_.gravity_m_s2) < gp.accel_tolerance_m_s2 && w.norm() < gp.gyro_tolerance_rad_s;
  if (!quiet) {
    s.quiet_since = -1;
    return true;
  }
  if (s.quiet_since < 0) s.quiet_since = window_start;
  if (to_seconds(m.stamp - s.quiet_since) < gp.quiet_duration_s) return true;

  // A quiet IMU reads the reaction to gravity: f_I = R_IB R_WB^T (-g e_z) + b_a.
  const Matrix3d R_IB = R_BI_.transpose();
  const Vector3d u = s.x.q_WB.toRotationMatrix().transpose() * Vector3d(0, 0, -params_.gravity_m_s2);
  const Vector3d r = accel_mean - (R_IB * u + s.x.ba);
  Eigen::Matrix<double, 3, kErrorDim> H = Eigen::Matrix<double, 3, kErrorDim>::Zero();
  H.block<3, 3>(0, I::theta) = R_IB * skew(u);
  H.block<3, 3>(0, I::ba).setIdentity();
  const Matrix3d R = Matrix3d::Identity() * (gp.noise_std_m_s2 * gp.noise_std_m_s2);
  const Outcome o = correct<3>(s, r, H, R, gp.rejection_threshold);
  if (first_time) {
    ++stats_.sensors[static_cast<int>(Sensor::kGravity)].received;
    note_outcome(Sensor::kGravity, o, false);
  }
  return o != Outcome::kNumerical;
}

Ekf::Outcome Ekf::apply_depth(FilterState& s, const DepthSample& m, bool first_time) {
  if (!maybe_initialize_from_config(s, m.stamp, first_time)) return Outcome::kBeforeInit;
  propagate(s, m.stamp, nullptr);
  const Matrix3d R = s.x.q_WB.toRotationMatrix();
  const Vector3d& r_B = params_.depth.p_BP_m;
  const double z_pred = s.x.p_W.z() + (R * r_B).z() - params_.depth.surface_z_m;
  Eigen::Matrix<double, 1, 1> r;
  r(0) = m.depth_m - z_pred;
  Eigen::Matrix<double, 1, kErrorDim> H = Eigen::Matrix<double, 1, kErrorDim>::Zero();
  H(0, I::p + 2) = 1.0;
  // p_sensor = p + R exp(dtheta) r_B  =>  d p_sensor / d dtheta = -R [r_B]x
  H.block<1, 3>(0, I::theta) = -(R * skew(r_B)).row(2);
  Eigen::Matrix<double, 1, 1> Rm;
  Rm(0, 0) = params_.depth.noise_std_m * params_.depth.noise_std_m;
  return correct<1>(s, r, H, Rm, params_.depth.rejection_threshold);
}

Ekf::Outcome Ekf::apply_dvl(FilterState& s, const DvlSample& m, bool first_time) {
  if (!maybe_initialize_from_config(s, m.stamp, first_time)) return Outcome::kBeforeInit;
  propagate(s, m.stamp, nullptr);
  const Matrix3d R = s.x.q_WB.toRotationMatrix();
  const Matrix3d R_DB = R_BD_.transpose();
  const Vector3d v_B = R.transpose() * s.x.v_W;
  // The DVL moves with the body at its lever arm: v_D = R_DB (v_B + w_B x r_BD).
  const Vector3d pred = R_DB * (v_B + s.x.w_B.cross(p_BD_));
  Eigen::Matrix<double, 3, kErrorDim> Hf = Eigen::Matrix<double, 3, kErrorDim>::Zero();
  Hf.block<3, 3>(0, I::v) = R_DB * R.transpose();
  Hf.block<3, 3>(0, I::theta) = R_DB * skew(v_B);
  Hf.block<3, 3>(0, I::w) = -R_DB * skew(p_BD_);
  const DvlParams& dp = params_.dvl;
  const std::array<bool, 3> sel{dp.mask.x, dp.mask.y, dp.mask.z};
  Vector3d r = Vector3d::Zero();
  Matrix3d Rm = Matrix3d::Identity();  // masked rows stay padded (see correct())
  for (int k = 0; k < 3; ++k) {
    if (sel[k]) {
      r(k) = m.velocity_m_s(k) - pred(k);
      Rm(k, k) = dp.noise_std_m_s(k) * dp.noise_std_m_s(k);
    } else {
      Hf.row(k).setZero();
    }
  }
  return correct<3>(s, r, Hf, Rm, dp.rejection_threshold);
}

Ekf::Outcome Ekf::apply_rig_pose(FilterState& s, const RigPoseMeasurement& m, bool first_time) {
  const RigPoseParams& rp = params_.rig_pose;
  // The measured body pose: X_WB = X_WG * X_BG^-1, with its covariance carried
  // through the extrinsic (rig rotation error n -> body rotation error R_BR n; the lever arm
  // turns rotation error into position error).
  const Matrix3d R_Wr = m.X_WG.linear();
  const Matrix3d R_Bm = R_Wr * R_BG_.transpose();
  const Vector3d p_Bm = m.X_WG.translation() - R_Bm * p_BG_;
  Matrix6d J = Matrix6d::Zero();
  J.block<3, 3>(0, 0) = R_BG_;
  J.block<3, 3>(3, 0) = R_Bm * skew(p_BG_) * R_BG_;
  J.block<3, 3>(3, 3).setIdentity();
  Matrix6d C = J * (rp.covariance_scale * m.covariance) * J.transpose();  // [rot, pos], body
  for (int k = 0; k < 3; ++k) {
    C(k, k) += rp.min_attitude_std_rad * rp.min_attitude_std_rad;
    C(3 + k, 3 + k) += rp.min_position_std_m * rp.min_position_std_m;
  }

  if (!s.initialized) {
    if (params_.init_mode == InitMode::kFirstPose) {
      // Only a pose from enough tags, or a run of consistent poses from fewer (a single tag's
      // planar flip would start the filter ~1 rad off in yaw), starts the filter.
      const InitializationParams& ip = params_.initialization;
      std::string why;
      if (m.tags_used >= ip.min_tags) {
        s.init_run = {};
        if (first_time) why = "initialized from a rig pose of " + std::to_string(m.tags_used) + " tags";
      } else {
        extend_run(s.init_run, m.capture_stamp, p_Bm, R_Bm, C, ip.position_tolerance_m, ip.rotation_tolerance_rad,
                   ip.consistency_chi2, ip.max_gap_s);
        if (s.init_run.count < ip.consistent_poses) return Outcome::kBeforeInit;
        if (first_time) {
          why = "initialized from " + std::to_string(s.init_run.count) + " consistent rig poses of " +
                std::to_string(m.tags_used) + " tag(s)";
        }
      }
      Nominal x = initial_nominal();
      x.q_WB = Eigen::Quaterniond(R_Bm).normalized();
      x.p_W = p_Bm;
      x.v_W = R_Bm * params_.initial.v_B_m_s;
      initialize_state(s, m.capture_stamp, x, &C);
      if (first_time) {
        ++stats_.initializations;
        record(m.capture_stamp, EventKind::kInitialized, std::move(why));
      }
      return Outcome::kAccepted;
    }
    if (!maybe_initialize_from_config(s, m.capture_stamp, first_time)) return Outcome::kBeforeInit;
  }
  propagate(s, m.capture_stamp, nullptr);

  const Matrix3d R_hat = s.x.q_WB.toRotationMatrix();
  // Full 6-row model, ordered [x, y, z, rot0, rot1, rot2]; rows are then picked by the mask.
  Vector6d r6;
  Eigen::Matrix<double, 6, kErrorDim> H6 = Eigen::Matrix<double, 6, kErrorDim>::Zero();
  Matrix6d R6;
  r6.head<3>() = p_Bm - s.x.p_W;
  H6.block<3, 3>(0, I::p).setIdentity();
  Matrix3d T_rot = Matrix3d::Identity();  // measurement rotation noise -> residual rows
  if (rp.mask.full_rotation()) {
    // Rotation-vector residual log(R_hat^T R_meas) ~ dtheta + n (no Euler singularity).
    r6.tail<3>() = so3_log(R_hat.transpose() * R_Bm);
    H6.block<3, 3>(3, I::theta).setIdentity();
  } else {
    // Euler residuals: the selected angles only (robot_localization's 4-DoF mask).
    const Vector3d rpy_m = rpy_from_rotation(R_Bm);
    const Vector3d rpy_h = rpy_from_rotation(R_hat);
    for (int k = 0; k < 3; ++k) r6(3 + k) = angle_diff(rpy_m(k), rpy_h(k));
    H6.block<3, 3>(3, I::theta) = euler_rate_matrix(rpy_h);
    T_rot = euler_rate_matrix(rpy_m);
  }
  // Reorder C ([rot, pos]) to [pos, rot] and map rotation noise into residual coordinates.
  Matrix6d Tm = Matrix6d::Zero();
  Tm.block<3, 3>(0, 3).setIdentity();
  Tm.block<3, 3>(3, 0) = T_rot;
  R6 = Tm * C * Tm.transpose();

  const std::array<bool, 6> sel{rp.mask.x, rp.mask.y, rp.mask.z, rp.mask.roll, rp.mask.pitch, rp.mask.yaw};
  for (int k = 0; k < 6; ++k) {
    if (sel[k]) continue;  // pad: no residual, no Jacobian, unit noise uncorrelated with the rest
    r6(k) = 0.0;
    H6.row(k).setZero();
    R6.row(k).setZero();
    R6.col(k).setZero();
    R6(k, k) = 1.0;
  }
  const Outcome o = correct<6>(s, r6, H6, R6, rp.rejection_threshold);
  if (o == Outcome::kAccepted) {
    s.reject_run = {};
  } else if (o == Outcome::kOutlier && params_.pose_reset.enabled) {
    // Sustained, self-consistent rejection: the filter, not the camera, is wrong (see
    // PoseResetParams). Reset the pose to the measurement.
    const PoseResetParams& pr = params_.pose_reset;
    extend_run(s.reject_run, m.capture_stamp, p_Bm, R_Bm, C, pr.position_tolerance_m, pr.rotation_tolerance_rad,
               0.0, pr.max_gap_s);
    if (s.reject_run.count >= pr.min_rejected_poses &&
        to_seconds(s.reject_run.last - s.reject_run.first) >= pr.min_duration_s) {
      const int run = s.reject_run.count;
      const double dyaw = angle_diff(rpy_from_rotation(R_Bm).z(), rpy_from_rotation(R_hat).z());
      const double dp = (p_Bm - s.x.p_W).norm();
      reset_pose(s, p_Bm, R_Bm, C);
      if (first_time) {
        ++stats_.pose_resets;
        stats_.last_pose_reset_stamp = m.capture_stamp;
        record(m.capture_stamp, EventKind::kPoseReset,
               std::string(params_.pose_reset.attitude == PoseResetAttitude::kYaw
                               ? "pose reset (position and yaw; roll and pitch kept) to the rig pose after "
                               : "pose reset to the rig pose after ") +
                   std::to_string(run) + " consistent rejected poses (yaw moved " +
                   std::to_string(dyaw) + " rad, position " + std::to_string(dp) + " m)");
      }
    }
  }
  return o;
}

void Ekf::reset_pose(FilterState& s, const Vector3d& p_WB, const Matrix3d& R_WB_meas, const Matrix6d& C_meas) const {
  Matrix3d R_WB = R_WB_meas;
  Matrix6d C = C_meas;  // [rotation (right-multiplied error), position]
  if (params_.pose_reset.attitude == PoseResetAttitude::kYaw) {
    // Yaw from the pose, roll and pitch kept. The covariance is assembled in ZYX Euler coordinates
    // (d rpy = T(rpy) dtheta): the filter's roll/pitch block, the measurement's yaw and position
    // block, no correlation between the two; then mapped back to the error state's dtheta.
    const Vector3d rpy_f = rpy_from_rotation(s.x.q_WB.toRotationMatrix());
    const Vector3d rpy_m = rpy_from_rotation(R_WB_meas);
    const Vector3d rpy_n(rpy_f.x(), rpy_f.y(), rpy_m.z());
    R_WB = rotation_from_rpy(rpy_n.x(), rpy_n.y(), rpy_n.z());
    const Matrix3d T_f = euler_rate_matrix(rpy_f);
    const Matrix3d S_f = T_f * s.P.block<3, 3>(I::theta, I::theta) * T_f.transpose();
    Matrix6d A = Matrix6d::Identity();
    A.block<3, 3>(0, 0) = euler_rate_matrix(rpy_m);
    const Matrix6d E_m = A * C_meas * A.transpose();
    Matrix6d E = E_m;
    E.block<2, 6>(0, 0).setZero();
    E.block<6, 2>(0, 0).setZero();
    E.block<2, 2>(0, 0) = S_f.block<2, 2>(0, 0);
    Matrix6d B = Matrix6d::Identity();
    B.block<3, 3>(0, 0) = euler_rate_matrix(rpy_n).inverse();
    C = B * E * B.transpose();
  }
  // The velocity is kept in the body frame (what the DVL and the IMU constrain): v_W turns with the
  // attitude, dv_W = M dv_W_old with M = R_new R_old^T.
  const Matrix3d M = R_WB * s.x.q_WB.toRotationMatrix().transpose();
  s.x.p_W = p_WB;
  s.x.q_WB = Eigen::Quaterniond(R_WB).normalized();
  s.x.v_W = M * s.x.v_W;
  s.P.middleRows<3>(I::v) = M * s.P.middleRows<3>(I::v);
  s.P.middleCols<3>(I::v) = s.P.middleCols<3>(I::v) * M.transpose();
  // Position and attitude: the measurement's covariance, uncorrelated with everything else.
  s.P.middleRows<6>(I::p).setZero();
  s.P.middleCols<6>(I::p).setZero();
  s.P.block<3, 3>(I::theta, I::theta) = C.block<3, 3>(0, 0);
  s.P.block<3, 3>(I::p, I::p) = C.block<3, 3>(3, 3);
  s.P.block<3, 3>(I::p, I::theta) = C.block<3, 3>(3, 0);
  s.P.block<3, 3>(I::theta, I::p) = C.block<3, 3>(0, 3);
  symmetrize(s.P);
  s.reject_run = {};
}

// ---- prediction ----------------------------------------------------------------------------

void Ekf::propagate(FilterState& s, Time t, const ImuSample* next) const {
  if (!s.initialized || t <= s.t) return;
  const double dt = to_seconds(t - s.t);
  const bool imu_fresh = params_.imu.enabled && s.has_imu && to_seconds(t - s.last_imu.stamp) <= params_.imu.max_gap_s;
  if (imu_fresh) {
    propagate_strapdown(s, dt, next != nullptr ? *next : s.last_imu);
  } else {
    propagate_kinematic(s, dt);
  }
  s.t = t;
}

void Ekf::propagate_strapdown(FilterState& s, double dt, const ImuSample& next) const {
  const ImuParams& ip = params_.imu;
  Nominal& x = s.x;
  // Trapezoidal over the interval between the held sample and the next one (equal to a
  // zero-order hold when predicting between samples).
  const Vector3d w0 = R_BI_ * (s.last_imu.gyro_rad_s - x.bg);
  const Vector3d w1 = R_BI_ * (next.gyro_rad_s - x.bg);
  const Vector3d w_mean = 0.5 * (w0 + w1);
  // Specific force at the body origin: remove the centripetal term of the IMU lever arm
  // (the angular-acceleration term is neglected; see docs/estimation.md).
  const Vector3d f0 = R_BI_ * (s.last_imu.accel_m_s2 - x.ba) - w0.cross(w0.cross(p_BI_));
  const Vector3d f1 = R_BI_ * (next.accel_m_s2 - x.ba) - w1.cross(w1.cross(p_BI_));
  const Vector3d f_mean = 0.5 * (f0 + f1);
  const Matrix3d R0 = x.q_WB.toRotationMatrix();
  const Matrix3d dR = so3_exp(w_mean * dt);
  const Matrix3d R1 = R0 * dR;
  const Vector3d g(0.0, 0.0, params_.gravity_m_s2);
  const Vector3d a_mean = 0.5 * (R0 * f0 + R1 * f1) + g;

  x.p_W += x.v_W * dt + 0.5 * a_mean * dt * dt;
  x.v_W += a_mean * dt;
  x.q_WB = (x.q_WB * Eigen::Quaterniond(dR)).normalized();
  x.w_B = w1;

  const Matrix3d Rf = R0 * skew(f_mean);
  const Matrix3d RRbi = R0 * R_BI_;
  std::array<Block, 9> b;
  b[0] = {I::p, I::v, Matrix3d::Identity() * dt};
  b[1] = {I::p, I::theta, -0.5 * Rf * dt * dt};
  b[2] = {I::p, I::ba, -0.5 * RRbi * dt * dt};
  b[3] = {I::theta, I::theta, dR.transpose() - Matrix3d::Identity()};
  b[4] = {I::theta, I::bg, -R_BI_ * dt};
  b[5] = {I::v, I::theta, -Rf * dt};
  b[6] = {I::v, I::ba, -RRbi * dt};
  // w_B follows the gyro: dw = -R_BI db_g - n_g, so its row is replaced, not propagated.
  b[7] = {I::w, I::w, -Matrix3d::Identity()};
  b[8] = {I::w, I::bg, -R_BI_};
  transform_covariance(s.P, b.data(), static_cast<int>(b.size()));

  const double qg = ip.gyro_noise_density_rad_s_sqrt_hz * ip.gyro_noise_density_rad_s_sqrt_hz;
  const double qa = ip.accel_noise_density_m_s2_sqrt_hz * ip.accel_noise_density_m_s2_sqrt_hz;
  add_white_accel(s.P, I::p, I::v, qa, dt);
  add_diag(s.P, I::theta, qg * dt);
  // Per-sample rate noise of the gyro (density^2 * bandwidth). The bandwidth is the IMU's sample
  // rate, 1 / (the interval between the held sample and the next one), not 1 / dt: a prediction to
  // a camera or depth stamp between two samples is a partial step, and qg / dt_partial would add
  // far more rate noise than one sample has (without bound as the partial step shrinks).
  add_diag(s.P, I::w, qg / (s.imu_period_s > 0.0 ? s.imu_period_s : dt));
  add_diag(s.P, I::bg, ip.gyro_bias_random_walk_rad_s2_sqrt_hz * ip.gyro_bias_random_walk_rad_s2_sqrt_hz * dt);
  add_diag(s.P, I::ba, ip.accel_bias_random_walk_m_s3_sqrt_hz * ip.accel_bias_random_walk_m_s3_sqrt_hz * dt);
  symmetrize(s.P);
}

void Ekf::propagate_kinematic(FilterState& s, double dt) const {
  Nominal& x = s.x;
  const Matrix3d dR = so3_exp(x.w_B * dt);
  x.p_W += x.v_W * dt;
  x.q_WB = (x.q_WB * Eigen::Quaterniond(dR)).normalized();

  std::array<Block, 3> b;
  b[0] = {I::p, I::v, Matrix3d::Identity() * dt};
  b[1] = {I::theta, I::theta, dR.transpose() - Matrix3d::Identity()};
  b[2] = {I::theta, I::w, Matrix3d::Identity() * dt};
  transform_covariance(s.P, b.data(), static_cast<int>(b.size()));

  const KinematicModelParams& kp = params_.kinematic;
  add_white_accel(s.P, I::p, I::v, kp.accel_noise_density_m_s2_sqrt_hz * kp.accel_noise_density_m_s2_sqrt_hz, dt);
  add_white_accel(s.P, I::theta, I::w,
                  kp.angular_accel_noise_density_rad_s2_sqrt_hz * kp.angular_accel_noise_density_rad_s2_sqrt_hz, dt);
  if (params_.imu.enabled) {
    const ImuParams& ip = params_.imu;
    add_diag(s.P, I::bg, ip.gyro_bias_random_walk_rad_s2_sqrt_hz * ip.gyro_bias_random_walk_rad_s2_sqrt_hz * dt);
    add_diag(s.P, I::ba, ip.accel_bias_random_walk_m_s3_sqrt_hz * ip.accel_bias_random_walk_m_s3_sqrt_hz * dt);
  }
  symmetrize(s.P);
}

// ---- correction ----------------------------------------------------------------------------

template <int N>
Ekf::Outcome Ekf::correct(FilterState& s, const Eigen::Matrix<double, N, 1>& r,
                          const Eigen::Matrix<double, N, kErrorDim>& H, const Eigen::Matrix<double, N, N>& R,
                          double threshold) const {
  using RowsX = Eigen::Matrix<double, N, kErrorDim>;
  using Square = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  if (!r.allFinite() || !H.allFinite()) return Outcome::kNumerical;
  // Small fixed sizes: coefficient-based (lazy) products beat Eigen's blocked GEMM here.
  // H is block-sparse (2-3 of its six 3-column blocks are non-zero): form H P and H P H^T
  // from the non-zero blocks only.
  RowsX HP = RowsX::Zero();
  std::array<int, 6> active{};
  int n_active = 0;
  for (int b = 0; b < kErrorDim / 3; ++b) {
    if (H.template middleCols<3>(3 * b).cwiseAbs().maxCoeff() > 0.0) active[n_active++] = b;
  }
  for (int k = 0; k < n_active; ++k) {
    HP.noalias() += H.template middleCols<3>(3 * active[k]).lazyProduct(s.P.template middleRows<3>(3 * active[k]));
  }
  Square S = R;
  for (int k = 0; k < n_active; ++k) {
    S.noalias() += HP.template middleCols<3>(3 * active[k]).lazyProduct(H.template middleCols<3>(3 * active[k]).transpose());
  }
  const Eigen::LLT<Square> llt(S);
  if (llt.info() != Eigen::Success) return Outcome::kNumerical;
  // S^-1 = L^-T L^-1 from the Cholesky factor (N <= 6 right-hand sides instead of 18).
  Square L_inv = Square::Identity();
  llt.matrixL().solveInPlace(L_inv);
  const Square S_inv = L_inv.transpose().lazyProduct(L_inv);
  const Vec Sinv_r = S_inv * r;
  const double d2 = r.dot(Sinv_r);
  if (!std::isfinite(d2)) return Outcome::kNumerical;
  if (d2 > threshold * threshold) return Outcome::kOutlier;

  const ErrorVector dx = HP.transpose() * Sinv_r;  // K r with K = P H^T S^-1
  const RowsX Kt = S_inv.lazyProduct(HP);           // K^T
  if (params_.covariance_update == CovarianceUpdate::kJoseph) {
    const ErrorCovariance A = ErrorCovariance::Identity() - Kt.transpose() * H;
    s.P = A * s.P * A.transpose() + Kt.transpose() * R * Kt;
  } else {
    s.P.noalias() -= Kt.transpose().lazyProduct(HP);
  }
  symmetrize(s.P);

  Nominal& x = s.x;
  x.p_W += dx.segment<3>(I::p);
  x.q_WB = (x.q_WB * Eigen::Quaterniond(so3_exp(dx.segment<3>(I::theta)))).normalized();
  x.v_W += dx.segment<3>(I::v);
  x.w_B += dx.segment<3>(I::w);
  x.bg += dx.segment<3>(I::bg);
  x.ba += dx.segment<3>(I::ba);
  return Outcome::kAccepted;
}

// ---- initialisation and health -------------------------------------------------------------

Ekf::Nominal Ekf::initial_nominal() const {
  const InitialState& in = params_.initial;
  Nominal x;
  x.p_W = in.p_WB_m;
  x.q_WB = quaternion_from_rpy(in.rpy_rad.x(), in.rpy_rad.y(), in.rpy_rad.z());
  x.v_W = x.q_WB * in.v_B_m_s;
  x.w_B = Vector3d::Zero();
  x.bg = in.gyro_bias_rad_s;
  x.ba = in.accel_bias_m_s2;
  return x;
}

void Ekf::initialize_state(FilterState& s, Time t, const Nominal& x, const Matrix6d* pose_cov) const {
  s.t = t;
  s.initialized = true;
  s.x = x;
  s.P = P0_;
  if (pose_cov != nullptr) {
    s.P.block<3, 3>(I::theta, I::theta) = pose_cov->block<3, 3>(0, 0);
    s.P.block<3, 3>(I::p, I::p) = pose_cov->block<3, 3>(3, 3);
    s.P.block<3, 3>(I::p, I::theta) = pose_cov->block<3, 3>(3, 0);
    s.P.block<3, 3>(I::theta, I::p) = pose_cov->block<3, 3>(0, 3);
  }
  s.quiet_since = -1;
  s.last_full_check = t;
  s.init_run = {};
  s.reject_run = {};
  s.win_count = 0;
  s.win_accel_sum.setZero();
  s.win_gyro_sum.setZero();
}

bool Ekf::healthy(const FilterState& s, bool full_check) const {
  const Nominal& x = s.x;
  if (!x.p_W.allFinite() || !finite(x.q_WB) || !x.v_W.allFinite() || !x.w_B.allFinite() || !x.bg.allFinite() ||
      !x.ba.allFinite() || !s.P.allFinite()) {
    return false;
  }
  if ((s.P.diagonal().array() <= 0.0).any()) return false;
  if (full_check) {
    const Eigen::LLT<ErrorCovariance> llt(s.P);
    if (llt.info() != Eigen::Success) return false;
  }
  return true;
}

void Ekf::reset_after_failure(FilterState& s, const FilterState& before, const char* why) {
  ++stats_.resets;
  record(s.t, EventKind::kReset, std::string(why) + " after " + sensor_name(current_sensor_) + ": filter reset");
  FilterState r;
  r.t = std::max(s.t, before.t);
  r.has_imu = before.has_imu;
  r.last_imu = before.last_imu;
  r.imu_period_s = before.imu_period_s;
  // Keep the last good pose (if it is one) and restart everything else from the configuration,
  // with the initial covariance: the filter no longer claims to know where it is.
  if (before.initialized && before.x.p_W.allFinite() && finite(before.x.q_WB)) {
    Nominal x = initial_nominal();
    x.p_W = before.x.p_W;
    x.q_WB = before.x.q_WB;
    x.v_W = Vector3d::Zero();
    initialize_state(r, r.t, x, nullptr);
  }
  s = r;
}

}  // namespace netpen::estimation
