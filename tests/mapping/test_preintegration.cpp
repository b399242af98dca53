// internal/preintegration.hpp: the gyro + DVL preintegrator's bias Jacobians against central finite
// differences of the integration itself, and its invariants (zero motion, composition at a sample
// boundary, the closed form of a constant turn).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/core/time.hpp"
#include "netpen/mapping/internal/preintegration.hpp"

namespace netpen::mapping::internal {
namespace {

// Log of a unit quaternion as a rotation vector (independent of the code under test).
Eigen::Vector3d log_q(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.normalized());
  return aa.angle() * aa.axis();
}

struct Streams {
  std::vector<ImuSample> imu;
  std::vector<DvlSample> dvl;
};

// A turning, accelerating rig: IMU at imu_hz, DVL at dvl_hz, over [0, duration_s].
Streams make_streams(double duration_s, double imu_hz, double dvl_hz) {
  Streams s;
  const int ni = static_cast<int>(std::round(duration_s * imu_hz));
  for (int k = 0; k <= ni; ++k) {
    const double t = k / imu_hz;
    ImuSample m;
    m.stamp = from_seconds(t);
    m.gyro_rad_s =
        Eigen::Vector3d(0.08 * std::sin(0.9 * t), -0.05 * std::cos(0.6 * t), 0.15 + 0.05 * std::sin(0.3 * t));
    s.imu.push_back(m);
  }
  const int nd = static_cast<int>(std::round(duration_s * dvl_hz));
  for (int k = 0; k <= nd; ++k) {
    const double t = k / dvl_hz;
    DvlSample d;
    d.stamp = from_seconds(t);
    d.valid = true;
    d.velocity_m_s = Eigen::Vector3d(0.4 + 0.1 * std::sin(0.5 * t), 0.05 * std::cos(0.8 * t), -0.02);
    s.dvl.push_back(d);
  }
  return s;
}

TEST(Preintegration, BiasJacobiansMatchCentralDifferences) {
  const double T = 8.0, imu_hz = 200.0;
  const Streams s = make_streams(T, imu_hz, 8.0);
  const DeadReckoner dr(s.imu, s.dvl, 0.5);
  ASSERT_TRUE(dr.usable());
  const Eigen::Vector3d b(0.003, -0.002, 0.001);
  const Time t0 = from_seconds(0.5), t1 = from_seconds(0.5 + 6.0);
  const auto d0 = dr.integrate(t0, t1, b);
  ASSERT_TRUE(d0);
  const double h = 1e-5;  // rad/s
  Eigen::Matrix3d J_R_num, J_p_num;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
    const auto dp = dr.integrate(t0, t1, b + e);
    const auto dm = dr.integrate(t0, t1, b - e);
    ASSERT_TRUE(dp && dm);
    // dR(b + db) = dR(b) exp(J_R db)  =>  J_R e_k = (Log(dR^T dR(b+h)) - Log(dR^T dR(b-h))) / 2h.
    J_R_num.col(k) = (log_q(d0->dR.conjugate() * dp->dR) - log_q(d0->dR.conjugate() * dm->dR)) / (2 * h);
    J_p_num.col(k) = (dp->dp - dm->dp) / (2 * h);
  }
  // The preintegrator drops the right Jacobian of each step (J_r(w dt) = I - [w dt]x / 2 + ...) and
  // takes the start-of-step rotation in J_p: first-order errors of |w| dt / 2 relative per step.
  // Bound: |w|max dt / 2 * duration for J_R (an entry ~ duration), and |v|max * duration times that
  // plus the half-step |v| dt duration for J_p.
  const double dt = 1.0 / imu_hz, dur = 6.0, wmax = 0.25, vmax = 0.52;
  const double tol_R = 0.5 * wmax * dt * dur * 2.0;                        // factor 2: margin on the bound
  const double tol_p = (vmax * dur * tol_R + vmax * dt * dur) * 2.0;
  EXPECT_LT((d0->J_R - J_R_num).cwiseAbs().maxCoeff(), tol_R) << d0->J_R << "\n vs \n" << J_R_num;
  EXPECT_LT((d0->J_p - J_p_num).cwiseAbs().maxCoeff(), tol_p) << d0->J_p << "\n vs \n" << J_p_num;
  // The bound is tight enough to matter: the Jacobians are far from zero and from their negatives.
  EXPECT_GT(J_R_num.norm(), 100 * tol_R);
  EXPECT_GT(J_p_num.norm(), 10 * tol_p);
  EXPECT_GT((d0->J_R + J_R_num).cwiseAbs().maxCoeff(), 100 * tol_R);
  EXPECT_GT((d0->J_p + J_p_num).cwiseAbs().maxCoeff(), 10 * tol_p);
}

TEST(Preintegration, FirstOrderBiasCorrectionPredictsReintegration) {
  // What the map problem relies on: correcting a link with J_R, J_p instead of integrating again.
  const Streams s = make_streams(10.0, 200.0, 8.0);
  const DeadReckoner dr(s.imu, s.dvl, 0.5);
  const Eigen::Vector3d b0(0.002, 0.001, -0.001), db(2e-4, -3e-4, 1e-4);
  const Time t0 = from_seconds(1.0), t1 = from_seconds(6.0);
  const auto a = dr.integrate(t0, t1, b0);
  const auto c = dr.integrate(t0, t1, b0 + db);
  ASSERT_TRUE(a && c);
  const Eigen::Vector3d phi = a->J_R * db;
  const Eigen::Quaterniond R_pred = a->dR * Eigen::Quaterniond(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
  const Eigen::Vector3d p_pred = a->dp + a->J_p * db;
  // Without the correction the error is |J db| ~ 5 s * 4e-4 rad/s = 2e-3 rad; with it, second order.
  EXPECT_GT(log_q(a->dR.conjugate() * c->dR).norm(), 1e-3);
  EXPECT_LT(log_q(R_pred.conjugate() * c->dR).norm(), 2e-5);
  EXPECT_GT((a->dp - c->dp).norm(), 1e-3);
  EXPECT_LT((p_pred - c->dp).norm(), 5e-5);
}

TEST(Preintegration, ZeroMotionIsIdentityWithClosedFormJacobians) {
  Streams s = make_streams(4.0, 100.0, 5.0);
  const Eigen::Vector3d b(0.01, -0.02, 0.005);
  for (ImuSample& m : s.imu) m.gyro_rad_s = b;  // the gyro reads only its bias
  for (DvlSample& d : s.dvl) d.velocity_m_s.setZero();
  const DeadReckoner dr(s.imu, s.dvl, 0.5);
  const auto d = dr.integrate(from_seconds(0.5), from_seconds(3.5), b);
  ASSERT_TRUE(d);
  EXPECT_LT(log_q(d->dR).norm(), 1e-15);
  EXPECT_LT(d->dp.norm(), 1e-15);
  // At zero rate each step is J_R <- J_R - I dt: J_R = -T I; with v = 0, J_p = 0.
  EXPECT_LT((d->J_R + 3.0 * Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(d->J_p.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_DOUBLE_EQ(d->duration_s, 3.0);
  EXPECT_DOUBLE_EQ(d->distance_m, 0.0);
}

TEST(Preintegration, ConstantTurnMatchesClosedForm) {
  // Constant yaw rate w, constant forward speed v: a circular arc. dR = Rz(w T), and
  // dp = (v / w) (sin wT, 1 - cos wT, 0). Midpoint rotation in each step: second-order accurate.
  const double w = 0.2, v = 0.5, T = 5.0;
  Streams s = make_streams(6.0, 200.0, 10.0);
  for (ImuSample& m : s.imu) m.gyro_rad_s = Eigen::Vector3d(0, 0, w);
  for (DvlSample& d : s.dvl) d.velocity_m_s = Eigen::Vector3d(v, 0, 0);
  const DeadReckoner dr(s.imu, s.dvl, 0.5);
  const auto d = dr.integrate(from_seconds(0.5), from_seconds(0.5 + T), Eigen::Vector3d::Zero());
  ASSERT_TRUE(d);
  EXPECT_NEAR(log_q(d->dR).z(), w * T, 1e-12);
  EXPECT_LT(log_q(d->dR).head<2>().norm(), 1e-12);
  const Eigen::Vector3d p_true(v / w * std::sin(w * T), v / w * (1 - std::cos(w * T)), 0);
  EXPECT_LT((d->dp - p_true).norm(), 1e-6);
  EXPECT_NEAR(d->distance_m, v * T, 1e-12);
}

TEST(Preintegration, ComposesAtASampleBoundary) {
  const Streams s = make_streams(10.0, 200.0, 8.0);
  const DeadReckoner dr(s.imu, s.dvl, 0.5);
  const Eigen::Vector3d b(0.001, 0.002, -0.003);
  const Time t0 = from_seconds(1.0), t1 = from_seconds(4.0), t2 = from_seconds(7.5);  // IMU stamps
  const auto a = dr.integrate(t0, t1, b), c = dr.integrate(t1, t2, b), ac = dr.integrate(t0, t2, b);
  ASSERT_TRUE(a && c && ac);
  EXPECT_LT(log_q((a->dR * c->dR).conjugate() * ac->dR).norm(), 1e-12);
  EXPECT_LT((a->dp + a->dR * c->dp - ac->dp).norm(), 1e-12);
  // J_R is affine in the incoming J_R: J_R(0,2) = dR(1,2)^T J_R(0,1) + J_R(1,2).
  EXPECT_LT((c->dR.toRotationMatrix().transpose() * a->J_R + c->J_R - ac->J_R).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(a->distance_m + c->distance_m, ac->distance_m, 1e-12);
}

TEST(Preintegration, GapsBreakTheLink) {
  Streams s = make_streams(10.0, 100.0, 5.0);
  // Remove one second of IMU samples.
  std::vector<ImuSample> imu;
  for (const ImuSample& m : s.imu) {
    if (m.stamp < from_seconds(4.0) || m.stamp > from_seconds(5.0)) imu.push_back(m);
  }
  const DeadReckoner dr(imu, s.dvl, 0.5);
  EXPECT_FALSE(dr.integrate(from_seconds(3.0), from_seconds(6.0), Eigen::Vector3d::Zero()));
  EXPECT_TRUE(dr.integrate(from_seconds(1.0), from_seconds(3.5), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(dr.integrate(from_seconds(3.0), from_seconds(3.0), Eigen::Vector3d::Zero()));
}

TEST(Preintegration, LinkSigmasFollowTheNoiseModel) {
  MapBuilderParams::Odometry o;
  o.gyro_noise_density = 1e-3;
  o.gyro_bias_random_walk = 1e-4;
  o.dvl_noise_density = 2e-3;
  o.dvl_bias_m_s = 1e-3;
  const double T = 10, d = 4, extra = 5e-4;
  const auto [s_rot, s_pos] = link_sigmas(o, T, d, extra);
  const double var_rot = 1e-6 * T + 1e-8 * T * T * T / 3 + 25e-8 * T * T;
  EXPECT_NEAR(s_rot, std::sqrt(var_rot), 1e-15);
  EXPECT_NEAR(s_pos, std::sqrt(4e-6 * T + 1e-6 * T * T + var_rot * d * d / 3), 1e-15);
}

}  // namespace
}  // namespace netpen::mapping::internal
