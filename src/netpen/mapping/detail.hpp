#pragma once
// Ceres building blocks shared by the map builder and the localizer (internal to mapping).
//
// Rotations are stored as Eigen quaternions (x, y, z, w) and perturbed on the RIGHT by a rotation
// vector, R = R_hat * exp(dtheta), so that a tangent-space covariance from ceres::Covariance is
// already in the ordering core/msgs.hpp documents for RigPoseMeasurement. (Ceres' own
// EigenQuaternionManifold perturbs on the left by half a rotation vector.)
//
// Corner residuals are computed on ideal (undistorted) pinhole pixels, where the projection is a
// closed form that autodiff handles, and whitened by W = J_d / sigma_px, J_d the 2x2 Jacobian of the
// camera's distortion map at the measured corner. To first order this equals the reprojection error
// in distorted pixels divided by sigma (distort(u_pred) - distort(u_meas) ~= J_d (u_pred - u_meas)),
// i.e. the residual goes "through the distortion model" while OpenCV keeps doing the lens numerics.
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/autodiff_manifold.h>
#include <ceres/loss_function.h>
#include <ceres/rotation.h>
#include <ceres/solver.h>

#include "netpen/core/geometry.hpp"
#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::mapping::detail {

// Quaternion (Eigen x,y,z,w storage) times exp(delta), delta a rotation vector.
struct RightQuaternionPlus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    const T theta2 = delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2];
    T dq[4];  // x, y, z, w
    if (theta2 > T(1e-16)) {
      const T theta = sqrt(theta2);
      const T s = sin(theta * T(0.5)) / theta;
      dq[0] = s * delta[0];
      dq[1] = s * delta[1];
      dq[2] = s * delta[2];
      dq[3] = cos(theta * T(0.5));
    } else {
      dq[0] = T(0.5) * delta[0];
      dq[1] = T(0.5) * delta[1];
      dq[2] = T(0.5) * delta[2];
      dq[3] = T(1.0);
    }
    const Eigen::Map<const Eigen::Quaternion<T>> q(x);
    const Eigen::Map<const Eigen::Quaternion<T>> d(dq);
    Eigen::Map<Eigen::Quaternion<T>> out(x_plus_delta);
    out = (q * d).normalized();
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qy(y);
    const Eigen::Map<const Eigen::Quaternion<T>> qx(x);
    const Eigen::Quaternion<T> d = qx.conjugate() * qy;
    const T wxyz[4] = {d.w(), d.x(), d.y(), d.z()};
    ceres::QuaternionToAngleAxis(wxyz, y_minus_x);
    return true;
  }
};

using RightQuaternionManifold = ceres::AutoDiffManifold<RightQuaternionPlus, 4, 3>;

// A pose as one block [qx qy qz qw px py pz], tangent [dtheta (right), dp]. One block per rig pose
// keeps the rig poses an independent set for Ceres' Schur elimination.
struct PosePlus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    RightQuaternionPlus().Plus(x, delta, x_plus_delta);
    for (int i = 0; i < 3; ++i) x_plus_delta[4 + i] = x[4 + i] + delta[3 + i];
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    RightQuaternionPlus().Minus(y, x, y_minus_x);
    for (int i = 0; i < 3; ++i) y_minus_x[3 + i] = y[4 + i] - x[4 + i];
    return true;
  }
};
using PoseManifold = ceres::AutoDiffManifold<PosePlus, 7, 6>;

// Distorted-pixel whitening for one measured corner: W = J_d(u_ideal) / sigma. False if the camera's
// forward model is undefined there (then the observation is unusable).
bool corner_whitening(const vision::CameraModel& camera, const Eigen::Vector2d& ideal_px, double sigma_px,
                      Eigen::Matrix2d* W);

// One tag observation through one camera: 4 corners, 8 residuals. Parameters:
// pose_map_rig (7, PoseManifold), q_map_tag, p_map_tag, q_rig_cam, p_rig_cam.
struct TagCornersResidual {
  std::array<Eigen::Vector3d, 4> p_tag;       // corners in the tag frame
  std::array<Eigen::Vector2d, 4> u_meas;      // measured ideal pixels
  std::array<Eigen::Matrix2d, 4> W;           // whitening
  double fx = 0, fy = 0, cx = 0, cy = 0;

  template <typename T>
  bool operator()(const T* pose_mr, const T* q_mt, const T* p_mt, const T* q_rc, const T* p_rc, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const T* q_mr = pose_mr;
    const T* p_mr = pose_mr + 4;
    const Eigen::Map<const Eigen::Quaternion<T>> R_mr(q_mr), R_mt(q_mt), R_rc(q_rc);
    const Eigen::Map<const V3> t_mr(p_mr), t_mt(p_mt), t_rc(p_rc);
    // Compose T_cam_tag once, then map the four corners.
    const Eigen::Quaternion<T> R_cr = R_rc.conjugate();
    const Eigen::Quaternion<T> R_rm = R_mr.conjugate();
    const Eigen::Quaternion<T> R_ct = R_cr * R_rm * R_mt;
    const V3 t_ct = R_cr * (R_rm * (t_mt - t_mr) - t_rc);
    for (int i = 0; i < 4; ++i) {
      const V3 p_c = R_ct * p_tag[i].cast<T>() + t_ct;
      if (p_c.z() <= T(1e-6)) return false;  // behind the camera: reject this step
      const T u = T(fx) * p_c.x() / p_c.z() + T(cx) - T(u_meas[i].x());
      const T v = T(fy) * p_c.y() / p_c.z() + T(cy) - T(u_meas[i].y());
      residual[2 * i] = T(W[i](0, 0)) * u + T(W[i](0, 1)) * v;
      residual[2 * i + 1] = T(W[i](1, 0)) * u + T(W[i](1, 1)) * v;
    }
    return true;
  }
};

// The localizer's version: map and extrinsics fixed, corners given in the map frame.
// Parameters: q_map_rig, p_map_rig.
struct RigCornersResidual {
  std::array<Eigen::Vector3d, 4> p_map;
  std::array<Eigen::Vector2d, 4> u_meas;
  std::array<Eigen::Matrix2d, 4> W;
  Eigen::Matrix3d R_cam_rig = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_cam_rig = Eigen::Vector3d::Zero();
  double fx = 0, fy = 0, cx = 0, cy = 0;

  template <typename T>
  bool operator()(const T* q_mr, const T* p_mr, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> R_mr(q_mr);
    const Eigen::Map<const V3> t_mr(p_mr);
    const Eigen::Quaternion<T> R_rm = R_mr.conjugate();
    for (int i = 0; i < 4; ++i) {
      const V3 p_r = R_rm * (p_map[i].cast<T>() - t_mr);
      const V3 p_c = R_cam_rig.cast<T>() * p_r + t_cam_rig.cast<T>();
      if (p_c.z() <= T(1e-6)) return false;
      const T u = T(fx) * p_c.x() / p_c.z() + T(cx) - T(u_meas[i].x());
      const T v = T(fy) * p_c.y() / p_c.z() + T(cy) - T(u_meas[i].y());
      residual[2 * i] = T(W[i](0, 0)) * u + T(W[i](0, 1)) * v;
      residual[2 * i + 1] = T(W[i](1, 0)) * u + T(W[i](1, 1)) * v;
    }
    return true;
  }
};

// Gravity prior on roll and pitch. At rest an accelerometer reads the specific force f = -g, which
// points up: in the rig, f_rig = R_rig_map * (0, 0, -1) (NED). Residual: (f_pred - f_meas) on the two
// axes orthogonal to the measured unit direction, divided by sigma (small-angle: radians of tilt).
struct GravityResidual {
  Eigen::Vector3d f_meas_unit;
  Eigen::Matrix<double, 2, 3> P;  // rows: an orthonormal basis orthogonal to f_meas, divided by sigma

  template <typename T>
  bool operator()(const T* pose_mr, T* residual) const {  // pose block (7); uses its rotation
    const Eigen::Map<const Eigen::Quaternion<T>> R_mr(pose_mr);
    const Eigen::Matrix<T, 3, 1> f_pred = R_mr.conjugate() * Eigen::Matrix<T, 3, 1>(T(0), T(0), T(-1));
    const Eigen::Matrix<T, 3, 1> d = f_pred - f_meas_unit.cast<T>();
    for (int r = 0; r < 2; ++r) residual[r] = T(P(r, 0)) * d.x() + T(P(r, 1)) * d.y() + T(P(r, 2)) * d.z();
    return true;
  }
};

// Depth prior: the depth sensor at lever arm l (rig frame) is at NED z = depth.
struct DepthResidual {
  double depth_m = 0;
  Eigen::Vector3d lever_rig_m = Eigen::Vector3d::Zero();
  double inv_sigma = 1;

  template <typename T>
  bool operator()(const T* pose_mr, T* residual) const {  // pose block (7)
    const Eigen::Map<const Eigen::Quaternion<T>> R_mr(pose_mr);
    const Eigen::Matrix<T, 3, 1> l = R_mr * lever_rig_m.cast<T>();
    residual[0] = (pose_mr[6] + l.z() - T(depth_m)) * T(inv_sigma);
    return true;
  }
};

// Net-mount prior: a tag fixed to a net panel lies on the panel's vertical plane {x : n.x = d}
// (n unit, horizontal; d already includes the mounting offset) and faces along s n (s = +-1, the
// side it was found facing). Residual [(n.p - d) / sigma_pos; (z_tag x s n) / sigma_rot]: the cross
// product's norm is sin of the angle between the tag's face normal and the panel normal (3
// components of rank 2). Parameters: tag rotation (4, Eigen order), tag position (3).
struct NetPlaneResidual {
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();  // s already applied: the direction the tag faces
  double d_m = 0;                                // plane offset along n (of the unsigned normal n_0: d = s d_0)
  double inv_sigma_pos = 1;
  double inv_sigma_rot = 1;

  template <typename T>
  bool operator()(const T* q_mt, const T* p_mt, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> R_mt(q_mt);
    const Eigen::Map<const V3> t_mt(p_mt);
    const V3 nn = n.cast<T>();
    residual[0] = (nn.dot(t_mt) - T(d_m)) * T(inv_sigma_pos);
    const V3 z = R_mt * V3(T(0), T(0), T(1));
    const V3 c = z.cross(nn);
    for (int i = 0; i < 3; ++i) residual[1 + i] = c[i] * T(inv_sigma_rot);
    return true;
  }
};

// The panel of `net` nearest to the horizontal position p (point-to-segment distance), as the
// unit horizontal normal n (either orientation) and offset d with n.x = d on the panel's plane.
// False if the net has fewer than two vertices.
bool nearest_net_panel(const Polygon2& polygon, const Eigen::Vector2d& p, Eigen::Vector2d* n, double* d,
                       double* distance_m);

// Odometry between two rig poses a, b from dead reckoning with gyro bias b0:
// measured dR = R_a^T R_b and dp = R_a^T (p_b - p_a), first-order in the bias correction
// db = bias - b0 (IMU preintegration): dR(b) = dR exp(J_R db), dp(b) = dp + J_p db.
// Residual [Log(dR(b)^T R_a^T R_b) / sigma_rot; (R_a^T (p_b - p_a) - dp(b)) / sigma_pos].
// Parameters: pose_a (7), pose_b (7), gyro bias (3).
struct OdometryResidual {
  Eigen::Quaterniond dR = Eigen::Quaterniond::Identity();
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J_R = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_p = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
  double inv_sigma_rot = 1;
  double inv_sigma_pos = 1;

  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, const T* bias, T* residual) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using Q = Eigen::Quaternion<T>;
    const Eigen::Map<const Q> R_a(pose_a), R_b(pose_b);
    const Eigen::Map<const V3> p_a(pose_a + 4), p_b(pose_b + 4), b(bias);
    const V3 db = b - b0.cast<T>();
    const V3 phi = J_R.cast<T>() * db;
    T qc[4];  // w, x, y, z
    ceres::AngleAxisToQuaternion(phi.data(), qc);
    const Q corr(qc[0], qc[1], qc[2], qc[3]);
    const Q meas = dR.cast<T>() * corr;
    const Q err = meas.conjugate() * (R_a.conjugate() * R_b);
    const T wxyz[4] = {err.w(), err.x(), err.y(), err.z()};
    T rot[3];
    ceres::QuaternionToAngleAxis(wxyz, rot);
    const V3 dp_pred = R_a.conjugate() * (p_b - p_a);
    const V3 dp_meas = dp.cast<T>() + J_p.cast<T>() * db;
    for (int i = 0; i < 3; ++i) {
      residual[i] = rot[i] * T(inv_sigma_rot);
      residual[3 + i] = (dp_pred[i] - dp_meas[i]) * T(inv_sigma_pos);
    }
    return true;
  }
};

// Prior on the gyro bias: (bias - mean) / sigma.
struct BiasPriorResidual {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double inv_sigma = 1;
  template <typename T>
  bool operator()(const T* bias, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = (bias[i] - T(mean[i])) * T(inv_sigma);
    return true;
  }
};

// Random walk between consecutive piecewise-constant gyro-bias segments: (b_next - b_prev) / sigma.
struct BiasRandomWalkResidual {
  double inv_sigma = 1;
  template <typename T>
  bool operator()(const T* b_prev, const T* b_next, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = (b_next[i] - b_prev[i]) * T(inv_sigma);
    return true;
  }
};

// ---- pinhole helpers on ideal pixels ---------------------------------------------------------

struct Pinhole {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  static Pinhole of(const vision::CameraModel& c) {
    const auto& k = c.intrinsics();
    return {k.fx, k.fy, k.cx, k.cy};
  }
  // False if behind the camera.
  bool project(const Eigen::Vector3d& p_c, Eigen::Vector2d* u) const {
    if (!(p_c.z() > 1e-6)) return false;
    *u = {fx * p_c.x() / p_c.z() + cx, fy * p_c.y() / p_c.z() + cy};
    return true;
  }
};

// RMS over the 4 corners of (projection of the tag at T_cam_tag) - ideal_px, in ideal pixels;
// +inf if a corner is behind the camera.
double corners_rms_px(const Pinhole& cam, const Pose3& T_cam_tag, double size_m,
                      const std::array<Eigen::Vector2d, 4>& ideal_px);

// The two IPPE solutions for a square tag, best first, from vision::estimate_tag_pose (OpenCV
// SOLVEPNP_IPPE_SQUARE on the ideal pixels, with its OpenCV 4.6 workarounds) with every acceptance
// gate open: mapping decides flips and outliers itself, with more information than one detection.
struct TagPoseCandidates {
  std::array<Pose3, 2> T_cam_tag{Pose3::Identity(), Pose3::Identity()};
  std::array<double, 2> rms_px{0.0, 0.0};
  int count = 0;                 // 1 or 2
  double ambiguity_ratio = 1.0;  // rms[1] / rms[0] (large = unambiguous); inf with one solution
};
bool tag_pose_candidates(const vision::CameraModel& camera, const TagObservation& t, double size_m,
                         TagPoseCandidates* out);

// ---- robust rig pose from tags with known poses (localizer core; the builder's initialiser) -----

enum class RobustLossKind { kNone, kHuber, kCauchy };
// A new loss object for Ceres (caller or Problem owns it); nullptr for kNone.
ceres::LossFunction* make_loss(RobustLossKind kind, double scale);

struct RigObs {
  int camera = 0;
  int id = -1;
  Pose3 T_map_tag = Pose3::Identity();
  double size_m = 0.0;
  std::array<Eigen::Vector2d, 4> ideal_px{};
  std::array<Eigen::Matrix2d, 4> W{};  // whitening (corner_whitening)
  TagPoseCandidates cand;
};

// Fills obs.ideal_px/W/cand from a detection; false if unusable (non-finite, degenerate, lens).
bool prepare_rig_obs(const vision::CameraModel& camera, const TagObservation& t, double sigma_px, RigObs* obs);
// The corner part of prepare_rig_obs (ideal_px, W, id; finite corners, lens whitening, a quad that
// is not degenerate), without the per-tag IPPE candidates (a warm-started frame does not need them).
bool prepare_rig_corners(const vision::CameraModel& camera, const TagObservation& t, double sigma_px, RigObs* obs);

// Solver options of every single-rig-pose refinement (6 unknowns: dense QR, one thread, tight
// tolerances, silent).
ceres::Solver::Options rig_solver_options(int max_iterations);

// The refinement's residual functor for one prepared observation seen by `cam`.
RigCornersResidual make_rig_residual(const RigObs& o, const vision::CameraModel& cam);

// Distorted-pixel corner RMS of one residual functor at a rig pose (to first order, through the
// whitening); +inf if a corner is behind the camera.
double whitened_rms_px(const RigCornersResidual& r, const Pose3& T_map_rig, double sigma_px);

// How a single-tag frame's two-fold ambiguity was decided; kAmbiguous: it could not be, no pose.
enum class FlipRule { kNotSingle, kPrevious, kGravity, kError, kAmbiguous };

struct RigSolveOptions {
  RobustLossKind loss = RobustLossKind::kHuber;
  double loss_scale = 2.0;
  double sigma_px = 0.5;
  double consensus_px = 20.0;
  double reject_px = 2.5;
  int max_iterations = 10;
  std::optional<Pose3> previous;           // recent previous estimate, if any
  double prev_max_rotation_rad = 0.26;
  Eigen::Vector3d up_rig = Eigen::Vector3d(0, 0, -1);  // unit specific force in the rig
  double max_tilt_rad = 0.52;
  // Single tag, flip undecided by previous estimate and gravity: accept the lower-error solution only
  // if the other's chi2 (sum of squared corner errors / sigma^2) is larger by this; otherwise no pose.
  double min_flip_chi2_gap = 16.0;
  bool compute_covariance = true;
};

struct RigSolveResult {
  bool ok = false;
  Pose3 T_map_rig = Pose3::Identity();
  Matrix6d covariance = Matrix6d::Identity();  // [rotation (right), position]
  std::vector<bool> used;                       // per input observation
  int used_count = 0;
  double rms_px = 0.0;                          // distorted-pixel RMS over used corners
  FlipRule flip = FlipRule::kNotSingle;
};

RigSolveResult solve_rig_pose(const std::vector<RigObs>& obs, const std::vector<vision::CameraModel>& cameras,
                              const RigSolveOptions& opt);

// solve_rig_pose's last step, from a starting pose: Ceres refinement over the residuals in `use`
// (opt's loss, iterations), then every residual above opt.reject_px is dropped and the rest solved
// again until the set settles (at most 3 rounds, then one last solve). Covariance (when
// opt.compute_covariance): (J^T J)^-1 in the tangent space [dtheta (right), dp], J the robustified
// Jacobian at the solution from Problem::EvaluateResidualBlock — the quantity ceres::Covariance
// (DENSE_SVD, loss applied) returns, whose set-up costs more than this 6-unknown solve; a
// reciprocal condition number below 1e-14 (its default) is rank deficient: not ok. ok = false also
// when a solve fails or no residual is left. used/used_count/rms_px as in RigSolveResult.
RigSolveResult refine_rig_pose(const std::vector<RigCornersResidual>& res, std::vector<bool> use, const Pose3& T0,
                               const RigSolveOptions& opt);

// Angle between the rig's predicted specific-force direction and up_rig.
double tilt_rad(const Eigen::Matrix3d& R_map_rig, const Eigen::Vector3d& up_rig);
double rotation_distance_rad(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B);

// Quaternion storage helpers.
inline std::array<double, 4> to_qstore(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {q.x(), q.y(), q.z(), q.w()};
}
inline Eigen::Matrix3d from_qstore(const double* q) {
  return Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
}

}  // namespace netpen::mapping::detail
