// NFC: A1 stability for the paper's gains, convergence at the rate A1's eigenvalues predict on the
// nominal plant, exact tracking under model matching, and rejection of unstable/singular setups.
#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "netpen/control/nfc.hpp"
#include "netpen/core/angles.hpp"
#include "plant4.hpp"

namespace netpen::control {
namespace {

using testing::State4;

NfcParams paper_params() { return NfcParams{}; }  // defaults are the paper's numbers

NfcParams consistent_params() {
  NfcParams p;
  p.nominal.mass_diag << 17.0, 24.2, 26.07, 0.28;
  p.nominal.coriolis_m11_kg = 17.0;
  p.nominal.coriolis_m22_kg = 24.2;
  p.nominal.linear_damping << 4.03, 6.22, 5.18, 0.07;
  p.nominal.quadratic_damping << 18.18, 21.66, 36.99, 1.55;
  p.nominal.weight_N = 112.8;
  p.nominal.buoyancy_N = 114.8;
  return p;
}

// Roots of s^2 + b s + c (real, distinct for the paper's gains), slow one first.
std::pair<double, double> quadratic_roots(double b, double c) {
  const double disc = std::sqrt(b * b - 4 * c);
  return {(-b + disc) / 2, (-b - disc) / 2};
}

TEST(Nfc, PaperGainsGiveHurwitzA1) {
  const Nfc nfc(paper_params(), WrenchLimiter::unlimited());
  for (double psi : {0.0, 0.7, -2.5}) {
    const Eigen::EigenSolver<Matrix8d> es(nfc.A1(Vector4d::Zero(), psi), false);
    for (int i = 0; i < 8; ++i) EXPECT_LT(es.eigenvalues()[i].real(), 0.0) << "psi " << psi;
  }
}

TEST(Nfc, A1EigenvaluesMatchHandDerivation) {
  // At hover, axis j decouples into eps'' = k1 eps + (k2 - d_j/m_j) eps', i.e.
  // s^2 + (d_j/m_j - k2) s - k1 = 0 (an independent scalar derivation of A1's spectrum).
  const NfcParams p = paper_params();
  const Nfc nfc(p, WrenchLimiter::unlimited());
  const Eigen::EigenSolver<Matrix8d> es(nfc.A1(), false);
  std::vector<double> got, want;
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(es.eigenvalues()[i].imag(), 0.0, 1e-9);
    got.push_back(es.eigenvalues()[i].real());
  }
  for (int j = 0; j < 4; ++j) {
    const auto [s1, s2] = quadratic_roots(p.nominal.linear_damping[j] / p.nominal.mass_diag[j] - p.gains.k2[j], -p.gains.k1[j]);
    want.push_back(s1);
    want.push_back(s2);
  }
  std::sort(got.begin(), got.end());
  std::sort(want.begin(), want.end());
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(got[i], want[i], 1e-6 * std::abs(want[i]));
}

TEST(Nfc, LiteralPaperSignIsRejectedAsUnstable) {
  NfcParams p = paper_params();
  p.gains.k1 = -p.gains.k1;  // K = [-K1, -K2] with the printed negative K1, K2
  p.gains.k2 = -p.gains.k2;
  EXPECT_THROW({ Nfc n(p, WrenchLimiter::unlimited()); }, std::invalid_argument);
  try {
    validate_nfc(p.nominal, p.gains);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("Hurwitz"), std::string::npos);
  }
  NfcParams q = paper_params();
  q.gains.k2[3] = 0.0;  // undamped except for the tiny model damping: still stable
  EXPECT_NO_THROW(validate_nfc(q.nominal, q.gains));
  q.gains.k2[3] = 3.0;  // k2 > d/m: negative total damping in yaw
  EXPECT_THROW(validate_nfc(q.nominal, q.gains), std::invalid_argument);
}

TEST(Nfc, RejectsSingularMassAndNonFiniteGains) {
  NfcParams p = paper_params();
  p.nominal.mass_diag[3] = 0.0;
  EXPECT_THROW(validate_nfc(p.nominal, p.gains), std::invalid_argument);
  p = paper_params();
  p.gains.k1[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate_nfc(p.nominal, p.gains), std::invalid_argument);
  p = paper_params();
  p.gains.k2[2] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validate_nfc(p.nominal, p.gains), std::invalid_argument);
}

// Simulates the nominal plant under the NFC from an initial offset; returns eps(t) samples.
std::vector<Vector4d> simulate_offset(const NfcParams& p, const Vector4d& eta_d, const State4& x0, double T,
                                      double h, std::vector<double>* times) {
  const model::Rov4Dof plant(p.nominal);
  Nfc nfc(p, WrenchLimiter::unlimited());
  Reference ref;
  ref.eta_d = eta_d;
  const auto tau = [&](double, const State4& s) { return nfc.compute(testing::nav_from(s), ref, h).tau_B; };
  State4 x = x0;
  std::vector<Vector4d> eps;
  const int n = static_cast<int>(std::lround(T / h));
  for (int k = 0; k <= n; ++k) {
    Vector4d e = x.eta - eta_d;
    e[3] = angle_diff(x.eta[3], eta_d[3]);
    eps.push_back(e);
    times->push_back(k * h);
    x = testing::rk4_step(plant, x, k * h, h, tau);
  }
  return eps;
}

TEST(Nfc, PerAxisDecayRateMatchesDominantEigenvalue) {
  const NfcParams p = paper_params();
  const Nfc nfc(p, WrenchLimiter::unlimited());
  const Vector4d offsets(0.10, -0.08, 0.05, 0.2);
  for (int j = 0; j < 4; ++j) {
    // Dominant (slowest) eigenvalue of A1 restricted to axis j: the eigenvector with support on j.
    const Eigen::EigenSolver<Matrix8d> es(nfc.A1(), true);
    double lambda = -1e9;
    const Eigen::Matrix<std::complex<double>, 8, 8> V = es.eigenvectors();
    for (int i = 0; i < 8; ++i) {
      // The axis an eigenvector belongs to: where its (position, velocity) weight is.
      int axis = 0;
      double best = -1.0;
      for (int a = 0; a < 4; ++a) {
        const double w = std::abs(V(a, i)) + std::abs(V(a + 4, i));
        if (w > best) best = w, axis = a;
      }
      if (axis == j) lambda = std::max(lambda, es.eigenvalues()[i].real());
    }
    State4 x0;
    // Heading 0 makes the hover model exactly diagonal (the paper's D0 has d_x != d_y, so at another
    // heading J D0 J^T couples x and y; that case is in CombinedOffsetFollowsLinearisedA1).
    const Vector4d eta_d(1.0, 2.0, 0.3, 0.0);
    x0.eta = eta_d;
    x0.eta[j] += offsets[j];
    std::vector<double> t;
    const auto eps = simulate_offset(p, eta_d, x0, 3.0, 1e-3, &t);
    // After the fast mode has died (5 fast time constants < 1 s), eps_j ~ c exp(lambda t).
    const double e1 = eps[1000][j], e2 = eps[2000][j];
    ASSERT_GT(e1 / offsets[j], 0.0);
    const double measured = std::log(e2 / e1) / (t[2000] - t[1000]);
    EXPECT_NEAR(measured, lambda, 0.05 * std::abs(lambda)) << "axis " << j;
    // The other axes stay at zero (decoupled at hover, model matching).
    for (int i = 0; i < 4; ++i) {
      if (i != j) {
        EXPECT_NEAR(eps[2000][i], 0.0, 1e-9) << "axis " << j << " leaks into " << i;
      }
    }
  }
}

TEST(Nfc, CombinedOffsetFollowsLinearisedA1) {
  // All axes offset at once on the consistent (coupled, quadratic-damped, buoyant) nominal model:
  // the nonlinear response stays close to exp(A1 t) e0 with A1 at the reference heading.
  const NfcParams p = consistent_params();
  const Nfc nfc(p, WrenchLimiter::unlimited());
  const Vector4d eta_d(0.5, -1.0, 0.4, 0.6);
  State4 x0;
  x0.eta = eta_d + Vector4d(0.02, -0.015, 0.01, 0.03);
  std::vector<double> t;
  const auto eps = simulate_offset(p, eta_d, x0, 2.0, 1e-3, &t);
  Eigen::Matrix<double, 8, 1> e0 = Eigen::Matrix<double, 8, 1>::Zero();
  e0.head<4>() = eps[0];
  const Matrix8d A1 = nfc.A1(Vector4d::Zero(), eta_d[3]);
  for (int k : {100, 300, 600, 1000, 2000}) {
    const Eigen::Matrix<double, 8, 1> lin = (A1 * t[k]).exp() * e0;
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(eps[k][j], lin[j], 0.05 * std::abs(e0[j])) << "t " << t[k] << " axis " << j;
  }
}

TEST(Nfc, ModelMatchingTracksMovingReferenceExactly) {
  // Started on a curved, accelerating reference, the nominal plant stays on it: this checks the
  // world-frame feedforward (M_eta, C_eta with J_dot, D_eta, g_eta) against the body-frame model.
  const NfcParams p = consistent_params();
  const model::Rov4Dof plant(p.nominal);
  Nfc nfc(p, WrenchLimiter::unlimited());
  const auto reference = [](double t) {
    Reference r;
    r.eta_d << 0.3 * std::sin(0.5 * t), 0.1 * t + 0.2 * std::cos(0.3 * t), 0.5 + 0.1 * std::sin(0.7 * t), 0.4 * std::sin(0.4 * t);
    r.eta_dot_d << 0.15 * std::cos(0.5 * t), 0.1 - 0.06 * std::sin(0.3 * t), 0.07 * std::cos(0.7 * t), 0.16 * std::cos(0.4 * t);
    r.eta_ddot_d << -0.075 * std::sin(0.5 * t), -0.018 * std::cos(0.3 * t), -0.049 * std::sin(0.7 * t), -0.064 * std::sin(0.4 * t);
    return r;
  };
  const Reference r0 = reference(0.0);
  State4 x;
  x.eta = r0.eta_d;
  x.nu = model::Rov4Dof::J(r0.eta_d[3]).transpose() * r0.eta_dot_d;
  const double h = 1e-3;
  const auto tau = [&](double ts, const State4& s) { return nfc.compute(testing::nav_from(s), reference(ts), h).tau_B; };
  double worst = 0.0;
  for (int k = 0; k < 5000; ++k) {
    x = testing::rk4_step(plant, x, k * h, h, tau);
    const Reference r = reference((k + 1) * h);
    Vector4d e = x.eta - r.eta_d;
    e[3] = angle_diff(x.eta[3], r.eta_d[3]);
    worst = std::max(worst, e.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-7);
}

// Spectral radius of one axis of the sampled loop: plant m a = -d v + F with F = m (k1 x + k2 v) held
// over dt (zero-order hold), discretised exactly with the matrix exponential.
double sampled_spectral_radius(double k1, double k2, double d_over_m, double dt) {
  Eigen::Matrix3d Ac = Eigen::Matrix3d::Zero();  // [x, v, a_held]: a_held is constant over the step
  Ac(0, 1) = 1.0;
  Ac(1, 1) = -d_over_m;
  Ac(1, 2) = 1.0;
  const Eigen::Matrix3d Phi = (Ac * dt).exp();
  Eigen::Matrix2d Ad = Phi.topLeftCorner<2, 2>();
  const Eigen::Vector2d Bd = Phi.topRightCorner<2, 1>();
  const Eigen::Matrix2d closed = Ad + Bd * Eigen::RowVector2d(k1, k2);
  return closed.eigenvalues().cwiseAbs().maxCoeff();
}

TEST(Nfc, PaperDepthGainsNeedMoreThan50HzSampling) {
  // A finding, not a property of the code: the continuous A1 is Hurwitz, but sampled at the
  // runner's 50 Hz the paper's depth gains (k2 = -300 1/s, k2 dt = -6) are unstable and surge is at
  // the edge; 200 Hz is stable. docs/control.md explains the consequences for the paper comparison.
  const NfcParams p = paper_params();
  const Vector4d dm = p.nominal.linear_damping.cwiseQuotient(p.nominal.mass_diag);
  EXPECT_GT(sampled_spectral_radius(p.gains.k1[2], p.gains.k2[2], dm[2], 0.02), 1.0);
  EXPECT_GT(sampled_spectral_radius(p.gains.k1[0], p.gains.k2[0], dm[0], 0.02), 0.99);
  for (int j = 0; j < 4; ++j) EXPECT_LT(sampled_spectral_radius(p.gains.k1[j], p.gains.k2[j], dm[j], 0.005), 1.0) << j;
  // Sanity of the discretisation: a slow loop sampled fast has the continuous eigenvalue's modulus.
  const auto [s1, s2] = quadratic_roots(2.0 + 0.1, 1.0);
  EXPECT_NEAR(sampled_spectral_radius(-1.0, -2.0, 0.1, 1e-3), std::exp(s1 * 1e-3), 1e-6);
  (void)s2;
}

TEST(Nfc, LawMatchesHandComputedWrenchAtHover) {
  // At rest with yaw psi and a pure x offset, tau_eta = M0 k1 eps (+ nothing else), tau = J^T tau_eta.
  const NfcParams p = paper_params();
  Nfc nfc(p, WrenchLimiter::unlimited());
  State4 s;
  s.eta << 0.01, 0.0, 0.0, kPi / 2;
  Reference ref;
  ref.eta_d << 0.0, 0.0, 0.0, kPi / 2;
  const ControlOutput out = nfc.compute(testing::nav_from(s), ref, 0.02);
  // World force F_x = 25.2 * -300 * 0.01 = -75.6 N (south). At psi = 90 deg body x points east and
  // body y points south, so tau_B = R^T F_W = [F_y, -F_x] = [0, +75.6].
  EXPECT_NEAR(out.tau_B[0], 0.0, 1e-9);
  EXPECT_NEAR(out.tau_B[1], 75.6, 1e-9);
  EXPECT_NEAR(out.error_eta[0], 0.01, 1e-15);
  EXPECT_FALSE(out.saturated);
}

TEST(Nfc, RejectsBadInputWithoutCrashing) {
  Nfc nfc(paper_params(), WrenchLimiter::unlimited());
  State4 s;
  NavState n = testing::nav_from(s);
  n.p_WB_m.x() = std::numeric_limits<double>::quiet_NaN();
  const ControlOutput out = nfc.compute(n, Reference{}, 0.02);
  EXPECT_TRUE(out.rejected_input);
  EXPECT_EQ(out.tau_B, Wrench4::Zero());
  EXPECT_EQ(nfc.compute(testing::nav_from(s), Reference{}, 0.0).rejected_input, true);
  EXPECT_EQ(nfc.stats().rejected_inputs, 2);
  EXPECT_EQ(nfc.stats().steps, 0);
}

TEST(Nfc, SaturationIsReportedAndTimed) {
  Nfc nfc(paper_params(), WrenchLimiter::box(Vector4d(50, 50, 50, 5)));
  State4 s;
  s.eta << 0.0, 0.0, 0.1, 0.0;  // 0.1 m depth error: 25.2 * 1500 * 0.1 = 3780 N demanded
  const ControlOutput out = nfc.compute(testing::nav_from(s), Reference{}, 0.02);
  EXPECT_TRUE(out.saturated);
  EXPECT_NEAR(out.tau_B_unsaturated[2], -3780.0, 1e-9);
  EXPECT_NEAR(out.tau_B[2], -50.0, 1e-12);
  EXPECT_NEAR(out.saturation_scale[2], 50.0 / 3780.0, 1e-12);
  EXPECT_NEAR(nfc.stats().saturated_time_s, 0.02, 1e-15);
}

}  // namespace
}  // namespace netpen::control
