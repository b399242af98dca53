#include <random>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/model/rov4dof.hpp"

namespace netpen::model {
namespace {

Rov4DofParams paper_params() {
  Rov4DofParams p;  // the paper's NFC nominal model plus quadratic damping and buoyancy, so every term is exercised
  p.quadratic_damping = Vector4d(18.18, 21.66, 36.99, 1.55);
  p.weight_N = 112.8;
  p.buoyancy_N = 114.8;
  return p;
}

TEST(Rov4Dof, JIsOrthogonalWithUnitDeterminant) {
  for (double psi : {-3.0, -1.2, 0.0, 0.4, 2.9, 7.5}) {
    const Matrix4d J = Rov4Dof::J(psi);
    EXPECT_TRUE((J.transpose() * J).isApprox(Matrix4d::Identity(), 1e-14)) << psi;
    EXPECT_NEAR(J.determinant(), 1.0, 1e-14);
    EXPECT_TRUE(Rov4Dof::J_inv(psi).isApprox(J.inverse(), 1e-14));
  }
}

TEST(Rov4Dof, JDotMatchesFiniteDifference) {
  const double psi = 0.7, r = -0.9, h = 1e-6;
  // J(psi(t)) with psi_dot = r: dJ/dt = r dJ/dpsi, by central difference.
  const Matrix4d fd = (Rov4Dof::J(psi + r * h) - Rov4Dof::J(psi - r * h)) / (2 * h);
  EXPECT_TRUE(Rov4Dof::J_dot(psi, r).isApprox(fd, 1e-8));
}

TEST(Rov4Dof, MatricesHaveThePaperStructure) {
  const Rov4Dof m(paper_params());
  const Vector4d nu(0.3, -0.2, 0.1, 0.5);
  const Matrix4d C = m.C(nu);
  EXPECT_DOUBLE_EQ(C(0, 3), -12.5 * -0.2);
  EXPECT_DOUBLE_EQ(C(1, 3), 12.5 * 0.3);
  EXPECT_DOUBLE_EQ(C(3, 0), 12.5 * -0.2);
  EXPECT_DOUBLE_EQ(C(3, 1), -12.5 * 0.3);
  EXPECT_NEAR(nu.dot(C * nu), 0.0, 1e-14);  // skew-symmetric: no work
  EXPECT_DOUBLE_EQ(m.D(nu)(0, 0), 5.5 + 18.18 * 0.3);
  EXPECT_DOUBLE_EQ(m.D(nu)(3, 3), 1.0 + 1.55 * 0.5);
  EXPECT_EQ(m.g(), Vector4d(0, 0, 2.0, 0));  // B - W: positive buoyancy
  EXPECT_EQ(m.M(), Matrix4d(Vector4d(25.2, 25.2, 25.2, 0.402).asDiagonal()));
}

TEST(Rov4Dof, WorldFrameGivesTheBodyFrameAccelerations) {
  const Rov4Dof m(paper_params());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector4d eta(u(rng) * 5, u(rng) * 5, u(rng), u(rng) * 3.2);
    const Vector4d nu(u(rng), u(rng), u(rng) * 0.5, u(rng));
    const Vector4d tau(u(rng) * 50, u(rng) * 50, u(rng) * 50, u(rng) * 10);
    const Vector4d tau_d(u(rng) * 5, u(rng) * 5, u(rng) * 5, u(rng));
    const double psi = eta[3];
    const Vector4d nu_dot = m.body_acceleration(nu, tau, tau_d);
    // Independent kinematics: eta_ddot = J nu_dot + J_dot nu.
    const Vector4d expected = Rov4Dof::J(psi) * nu_dot + Rov4Dof::J_dot(psi, nu[3]) * nu;
    const Vector4d eta_dot = Rov4Dof::J(psi) * nu;
    const Vector4d got = m.world_acceleration(eta, eta_dot, Rov4Dof::world_from_body_wrench(psi, tau),
                                              Rov4Dof::world_from_body_wrench(psi, tau_d));
    EXPECT_TRUE(got.isApprox(expected, 1e-10)) << "trial " << trial << "\n" << got.transpose() << "\n" << expected.transpose();
  }
}

TEST(Rov4Dof, WrenchTransformsAreInverse) {
  const Vector4d tau(1, 2, 3, 4);
  EXPECT_TRUE(Rov4Dof::body_from_world_wrench(0.8, Rov4Dof::world_from_body_wrench(0.8, tau)).isApprox(tau, 1e-14));
  // J^-T = J for a rotation: a surge force at psi = 90 deg points east.
  EXPECT_TRUE(Rov4Dof::world_from_body_wrench(kPi / 2, Vector4d(1, 0, 0, 0)).isApprox(Vector4d(0, 1, 0, 0), 1e-14));
}

TEST(Rov4Dof, RejectsBadParameters) {
  Rov4DofParams p;
  p.mass_diag[2] = 0.0;
  EXPECT_THROW(Rov4Dof{p}, std::invalid_argument);
  p = Rov4DofParams{};
  p.linear_damping[0] = -1.0;
  EXPECT_THROW(Rov4Dof{p}, std::invalid_argument);
}

}  // namespace
}  // namespace netpen::model
