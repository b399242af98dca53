// Beyond the paper: the NFC with disturbance observer and the super-twisting SMC, on the nominal
// plant with a constant disturbance the paper's NFC (tau_e0 = 0) cannot remove.
#include <cmath>

#include <gtest/gtest.h>

#include "netpen/control/nfc.hpp"
#include "netpen/control/nfc_dob.hpp"
#include "netpen/control/stsmc.hpp"
#include "netpen/core/angles.hpp"
#include "plant4.hpp"

namespace netpen::control {
namespace {

using testing::State4;

// Runs controller c at 50 Hz on the nominal (paper) plant with constant body disturbance tau_d.
State4 run(Controller& c, const model::Rov4DofParams& mp, const Vector4d& tau_d, double T, ControlOutput* last = nullptr,
           double h = 0.02) {
  const model::Rov4Dof plant(mp);
  State4 x;
  Wrench4 tau = Wrench4::Zero();
  for (int k = 0; k < static_cast<int>(T / h); ++k) {
    const ControlOutput out = c.compute(testing::nav_from(x), Reference{}, h);
    if (last) *last = out;
    tau = out.tau_B;
    for (int i = 0; i < 10; ++i) x = testing::rk4_step(plant, x, 0, h / 10, [&](double, const State4&) { return tau; }, tau_d);
  }
  return x;
}

NfcDobParams soft_dob() {
  NfcDobParams p;
  p.nfc.gains.k1 = Vector4d(-4, -4, -6, -4);
  p.nfc.gains.k2 = Vector4d(-4, -4, -5, -4);
  p.observer_bandwidth_rad_s = Vector4d(2, 2, 2, 2);
  return p;
}

TEST(NfcBaseline, ConstantDisturbanceLeavesPredictedOffset) {
  // Independent derivation: at equilibrium tau_eta = M0 k1 eps = -tau_e, i.e. eps = -tau_d/(k1 m).
  // A body force tau_d = -5 N in x (a push toward +x) gives eps_x = -(-5)/(... ) -> eps = 5/(300*25.2).
  // Run at 1 kHz: with the paper's stiff gains a 50 Hz zero-order hold is at the edge of stability
  // in x (and beyond it in z; see docs/control.md).
  Nfc nfc(NfcParams{}, WrenchLimiter::unlimited());
  const State4 x = run(nfc, model::Rov4DofParams{}, Vector4d(-5, 0, 0, 0), 10.0, nullptr, 0.001);
  EXPECT_NEAR(x.eta[0], 5.0 / (300.0 * 25.2), 1e-7);
}

TEST(NfcDob, EstimatesConstantDisturbanceWithFirstOrderLag) {
  // With the model matching, tau_d_hat obeys d/dt tau_d_hat = L (tau_d - tau_d_hat): after t the
  // estimate is tau_d (1 - exp(-L t)) (up to the Euler discretisation of the observer).
  const NfcDobParams p = soft_dob();
  NfcDob dob(p, WrenchLimiter::unlimited());
  const Vector4d tau_d(-3.0, 2.0, 1.5, -0.3);
  const model::Rov4Dof plant(p.nfc.nominal);
  State4 x;
  const double h = 0.02;
  Wrench4 tau = Wrench4::Zero();
  for (int k = 0; k <= 25; ++k) {  // 0.5 s = one observer time constant
    tau = dob.compute(testing::nav_from(x), Reference{}, h).tau_B;
    if (k == 25) break;
    for (int i = 0; i < 10; ++i) x = testing::rk4_step(plant, x, 0, h / 10, [&](double, const State4&) { return tau; }, tau_d);
  }
  const double expected_fraction = 1.0 - std::exp(-2.0 * 0.5);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(dob.disturbance_estimate_B()[j], expected_fraction * tau_d[j], 0.03 * std::abs(tau_d[j])) << j;
}

TEST(NfcDob, RemovesConstantDisturbanceOffset) {
  NfcDob dob(soft_dob(), WrenchLimiter::unlimited());
  const Vector4d tau_d(-5, 3, 2, -0.2);
  const State4 x = run(dob, model::Rov4DofParams{}, tau_d, 30.0);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(x.eta[j], 0.0, 1e-5) << j;
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(dob.disturbance_estimate_B()[j], tau_d[j], 1e-3) << j;
}

TEST(NfcDob, ReportsEstimateInWorldFrame) {
  // With a heading, the world-frame tau_e the law uses is J(psi) tau_d_hat.
  NfcDob dob(soft_dob(), WrenchLimiter::unlimited());
  State4 x;
  x.eta << 0, 0, 0, 1.0;
  x.nu << 0.1, 0, 0, 0;
  Reference ref;
  ref.eta_d = x.eta;
  dob.compute(testing::nav_from(x), ref, 0.02);
  x.nu << 0.05, 0.02, 0.0, 0.0;  // a velocity change the model does not explain -> a nonzero estimate
  const ControlOutput out = dob.compute(testing::nav_from(x), ref, 0.02);
  ASSERT_GT(dob.disturbance_estimate_B().norm(), 0.0);
  EXPECT_LT((out.disturbance_W - model::Rov4Dof::J(1.0) * dob.disturbance_estimate_B()).norm(), 1e-12);
}

TEST(NfcDob, EstimateIsLimitedAndResetClears) {
  NfcDobParams p = soft_dob();
  p.estimate_limit = Vector4d(1, 1, 1, 0.1);
  NfcDob dob(p, WrenchLimiter::unlimited());
  run(dob, model::Rov4DofParams{}, Vector4d(-5, 0, 0, 0), 10.0);
  EXPECT_NEAR(dob.disturbance_estimate_B()[0], -1.0, 1e-12);
  dob.reset();
  EXPECT_EQ(dob.disturbance_estimate_B(), Vector4d::Zero());
  p.observer_bandwidth_rad_s[0] = 0.0;
  EXPECT_THROW(validate_nfc_dob(p), std::invalid_argument);
}

TEST(Stsmc, ConvergesAndRejectsConstantDisturbance) {
  StsmcParams p;
  Stsmc c(p, WrenchLimiter::unlimited());
  const Vector4d tau_d(-4, 2, 3, -0.2);
  ControlOutput last;
  const State4 x = run(c, model::Rov4DofParams{}, tau_d, 60.0, &last);
  // The twisting integrator ends up holding the disturbance: M w = -tau_d (nominal model).
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(x.eta[j], 0.0, 2e-3) << j;
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(c.twisting_state()[j] * p.nominal.mass_diag[j], tau_d[j], 0.05 * std::abs(tau_d[j]) + 1e-3) << j;
  // Reported as the world-frame tau_e it compensates (heading ~0, so world = body here).
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(last.disturbance_W[j], tau_d[j], 0.05 * std::abs(tau_d[j]) + 1e-3) << j;
}

TEST(Stsmc, RejectsBadParameters) {
  StsmcParams p;
  p.k2[1] = -1.0;
  EXPECT_THROW(validate_stsmc(p), std::invalid_argument);
  p = StsmcParams{};
  p.nominal.mass_diag[0] = 0.0;
  EXPECT_THROW(validate_stsmc(p), std::invalid_argument);
}

}  // namespace
}  // namespace netpen::control
