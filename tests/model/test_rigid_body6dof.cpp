#include <random>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "netpen/model/rigid_body6dof.hpp"

namespace netpen::model {
namespace {

Vector6d random6(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vector6d v;
  for (int i = 0; i < 6; ++i) v[i] = u(rng);
  return v;
}

TEST(RigidBody6Dof, MassMatrixIsSymmetricPositiveDefinite) {
  const RigidBody6Dof b(RigidBodyParams{});
  EXPECT_TRUE(b.M().isApprox(b.M().transpose(), 1e-15));
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(b.M());
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  // m + X_udot in surge (Wu 2018: 11.5 + 5.5).
  EXPECT_DOUBLE_EQ(b.M()(0, 0), 17.0);
  // The CG offset couples surge and pitch: M_RB(0, 4) = m z_g.
  EXPECT_NEAR(b.M()(0, 4), 11.5 * 0.02, 1e-15);
}

TEST(RigidBody6Dof, CoriolisMatricesAreSkewAndMatchTheVectorForms) {
  const RigidBody6Dof b(RigidBodyParams{});
  std::mt19937_64 rng(3);
  for (int i = 0; i < 50; ++i) {
    const Vector6d nu = random6(rng, 1.0);
    EXPECT_NEAR(nu.dot(b.C_RB(nu) * nu), 0.0, 1e-12);
    EXPECT_NEAR(nu.dot(b.C_A(nu) * nu), 0.0, 1e-12);
    EXPECT_TRUE((b.C_A(nu) + b.C_A(nu).transpose()).isZero(1e-14));
    EXPECT_TRUE(b.coriolis_rb_vector(nu).isApprox(b.C_RB(nu) * nu, 1e-12));
    EXPECT_TRUE(b.coriolis_a_vector(nu).isApprox(b.C_A(nu) * nu, 1e-12));
    EXPECT_TRUE(b.damping_vector(nu).isApprox(b.D(nu) * nu, 1e-12));
  }
}

TEST(RigidBody6Dof, WithoutMunkMomentOnlyTheMomentRowsChange) {
  RigidBodyParams p;
  const RigidBody6Dof full(p);
  p.munk_moment = false;
  const RigidBody6Dof no_munk(p);
  std::mt19937_64 rng(9);
  const Vector6d nu = random6(rng, 1.0);
  const Vector6d d = full.coriolis_a_vector(nu) - no_munk.coriolis_a_vector(nu);
  EXPECT_TRUE(d.head<3>().isZero(1e-15));
  const Eigen::Vector3d v = nu.head<3>();
  EXPECT_TRUE(d.tail<3>().isApprox(v.cross(p.added_mass.head<3>().cwiseProduct(v)), 1e-12));
  EXPECT_TRUE(no_munk.coriolis_a_vector(nu).isApprox(no_munk.C_A(nu) * nu, 1e-12));
}

TEST(RigidBody6Dof, CoriolisRbIsTheNewtonEulerTerm) {
  // Independent derivation: for a body rotating at w with origin velocity v, the rate of change of
  // linear momentum in B contains m (w x v + w x (w x r_g)) and the angular part
  // m r_g x (w x v) + w x (I_O w).
  RigidBodyParams p;
  p.r_g_B_m = {0.01, -0.02, 0.03};
  const RigidBody6Dof b(p);
  const Eigen::Vector3d v(0.3, -0.1, 0.2), w(0.4, 0.5, -0.6);
  const Eigen::Matrix3d S = skew(p.r_g_B_m);
  const Eigen::Matrix3d I_O = Eigen::Matrix3d(p.inertia_diag_kg_m2.asDiagonal()) - p.mass_kg * S * S;
  Vector6d nu;
  nu << v, w;
  const Vector6d c = b.coriolis_rb_vector(nu);
  EXPECT_TRUE(c.head<3>().isApprox(p.mass_kg * (w.cross(v) + w.cross(w.cross(p.r_g_B_m))), 1e-12));
  EXPECT_TRUE(c.tail<3>().isApprox(p.mass_kg * p.r_g_B_m.cross(w.cross(v)) + w.cross(I_O * w), 1e-12));
}

TEST(RigidBody6Dof, RestoringForcesAtLevelAndTilted) {
  const RigidBodyParams p;
  const RigidBody6Dof b(p);
  const Vector6d g0 = b.restoring(Eigen::Matrix3d::Identity());
  // Level: heave entry B - W (same sign convention as the 4-DoF g), no moments.
  EXPECT_NEAR(g0[2], p.buoyancy_N - p.weight_N, 1e-12);
  EXPECT_NEAR(g0.tail<3>().norm(), 0.0, 1e-12);
  // Rolled by phi, the CG below the origin gives a righting moment -W z_g sin(phi) (Fossen 4.1).
  const double phi = 0.3;
  const Vector6d g1 = b.restoring(rotation_from_rpy(phi, 0, 0));
  EXPECT_NEAR(g1[3], p.weight_N * p.r_g_B_m.z() * std::sin(phi), 1e-12);
}

TEST(RigidBody6Dof, AccelerationSolvesTheEquationOfMotion) {
  const RigidBody6Dof b(RigidBodyParams{});
  std::mt19937_64 rng(11);
  for (int i = 0; i < 20; ++i) {
    const Vector6d nu = random6(rng, 1.0), tau = random6(rng, 20.0);
    const Eigen::Matrix3d R = rotation_from_rpy(0.2 * i / 20.0, -0.1, 1.0 * i);
    const Eigen::Vector3d vc(0.1, -0.2, 0.05);
    const Vector6d nu_dot = b.acceleration(nu, R, vc, tau);
    // Residual of M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D nu_r + g = tau,
    // with nu_r_dot = nu_dot - [-w x v_c_B; 0] (current constant in W).
    Vector6d nu_r = nu;
    const Eigen::Vector3d vcB = R.transpose() * vc;
    nu_r.head<3>() -= vcB;
    Vector6d nu_c_dot = Vector6d::Zero();
    nu_c_dot.head<3>() = -nu.tail<3>().cross(vcB);
    const Vector6d lhs = b.M_RB() * nu_dot + b.C_RB(nu) * nu + b.M_A() * (nu_dot - nu_c_dot) + b.C_A(nu_r) * nu_r +
                         b.D(nu_r) * nu_r + b.restoring(R);
    EXPECT_TRUE(lhs.isApprox(tau, 1e-10));
  }
}

TEST(RigidBody6Dof, RejectsBadParameters) {
  RigidBodyParams p;
  p.mass_kg = -1.0;
  EXPECT_THROW(RigidBody6Dof{p}, std::invalid_argument);
  p = RigidBodyParams{};
  p.quadratic_damping[3] = -0.5;
  EXPECT_THROW(RigidBody6Dof{p}, std::invalid_argument);
}

}  // namespace
}  // namespace netpen::model
