// score_flight: the two-process flight score. Checked against errors built in by construction: the
// reference is the truth displaced by a known path-frame error, at a known clock offset.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "netpen/core/angles.hpp"
#include "netpen/mission/flight_score.hpp"

namespace netpen::mission {
namespace {

constexpr Time kMs = 1'000'000;

// A truth track at 1 kHz on its own clock: a slow arc, with the yaw crossing +-pi.
TruthTrack arc_track() {
  TruthTrack tr;
  for (Time t = 0; t <= 20'000 * kMs; t += kMs) {
    const double s = static_cast<double>(t) * 1e-9;
    tr.stamp.push_back(t);
    tr.eta.push_back(Vector4d(1.0 + 0.1 * std::cos(0.3 * s), 2.0 + 0.1 * std::sin(0.3 * s), 0.2 + 0.01 * s,
                              wrap_pi(3.0 + 0.05 * s)));
  }
  return tr;
}

Vector4d truth_at(double s) {
  return Vector4d(1.0 + 0.1 * std::cos(0.3 * s), 2.0 + 0.1 * std::sin(0.3 * s), 0.2 + 0.01 * s,
                  wrap_pi(3.0 + 0.05 * s));
}

TEST(FlightScore, InterpolatesPositionLinearlyAndYawOnTheShortArc) {
  TruthTrack tr;
  tr.stamp = {0, 10};
  tr.eta = {Vector4d(0, 0, 0, 3.1), Vector4d(1, 2, 3, -3.1)};
  Vector4d e;
  ASSERT_TRUE(tr.at(5, e));
  EXPECT_NEAR(e(0), 0.5, 1e-12);
  EXPECT_NEAR(e(2), 1.5, 1e-12);
  EXPECT_NEAR(std::abs(e(3)), M_PI, 1e-9);  // through pi, not through 0
  EXPECT_FALSE(tr.at(11, e));
  EXPECT_FALSE(tr.at(-1, e));
}

TEST(FlightScore, RecoversAKnownPathFrameErrorAtTheTrueOffset) {
  const TruthTrack truth = arc_track();
  const std::int64_t offset = 3'217 * kMs + 400'000;  // truth clock = onboard clock + offset
  std::vector<OnboardRow> rows;
  // Onboard rows at 50 Hz from onboard time 0 to 15 s; the reference is the truth pushed back by a
  // fixed path-frame error (x 0.02 m toward the net, z -0.01 m, yaw -0.03 rad), so the truth's error
  // against it is exactly (0.02, ., -0.01, -0.03) wherever the truth is.
  for (Time t = 0; t < 15'000 * kMs; t += 20 * kMs) {
    const Vector4d eta = truth_at(static_cast<double>(t + offset) * 1e-9);
    OnboardRow row;
    row.stamp = t;
    row.state = t < 2'000 * kMs ? planning::MissionState::kDescend : planning::MissionState::kFollowNet;
    row.reference_valid = true;
    row.nav_valid = true;
    const double yaw_d = wrap_pi(eta(3) + 0.03);
    const double c = std::cos(yaw_d), s = std::sin(yaw_d);
    row.eta_d = Vector4d(eta(0) - c * 0.02, eta(1) - s * 0.02, eta(2) + 0.01, yaw_d);
    row.eta_hat = eta + Vector4d(0.003, -0.004, 0.0, 0.0);  // 5 mm estimate error
    rows.push_back(row);
  }
  const FlightScore s = score_flight(truth, rows, offset, false);
  EXPECT_EQ(s.rows, 750);
  EXPECT_EQ(s.rows_outside_truth, 0);
  EXPECT_EQ(s.x.count(), 650);  // the Descend rows are not scored
  EXPECT_NEAR(s.x.mae(), 0.02, 1e-6);
  EXPECT_NEAR(s.y_along_track.mae(), 0.0, 1e-6);
  EXPECT_NEAR(s.z.mae(), 0.01, 1e-9);
  EXPECT_NEAR(s.yaw.mae(), 0.03, 1e-6);
  EXPECT_NEAR(s.position_error_m.mae(), 0.005, 1e-6);
  EXPECT_EQ(s.final_state, planning::MissionState::kFollowNet);

  // A wrong offset is visible: the score is not independent of the clocks.
  const FlightScore late = score_flight(truth, rows, offset + 500 * kMs, false);
  EXPECT_GT(late.position_error_m.mae(), 0.01);
  // Rows beyond the truth's end are counted, not scored.
  const FlightScore beyond = score_flight(truth, rows, offset + 10'000 * kMs, false);
  EXPECT_GT(beyond.rows_outside_truth, 0);
  EXPECT_EQ(beyond.rows_outside_truth + static_cast<std::int64_t>(beyond.position_error_m.count()), beyond.rows);
}

TEST(FlightScore, FileErrorsNameTheFileAndLine) {
  const auto dir = std::filesystem::temp_directory_path() / ("netpen_flight_score_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "truth.csv") << "t_ns,x_m,y_m,z_m,yaw_rad\n0,0,0,0,0\n5,1,1,1,1\n5,1,1,1,1\n";
  }
  try {
    read_truth_csv(dir / "truth.csv");
    FAIL() << "a repeated stamp was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truth.csv:4: t_ns 5 is not after"), std::string::npos) << e.what();
  }
  {
    std::ofstream(dir / "onboard.csv") << "t_ns,fsm_state,reference_valid,nav_valid,x_m,y_m,z_m,roll_rad,pitch_rad,"
                                          "yaw_rad,x_ref_m,y_ref_m,z_ref_m,yaw_ref_rad\n0,4,1,1,0,0,0,0,0,0,0,0,0,0\n"
                                          "1,42,1,1,0,0,0,0,0,0,0,0,0,0\n";
  }
  try {
    read_onboard_csv(dir / "onboard.csv");
    FAIL() << "an unknown state was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("onboard.csv:3: fsm_state"), std::string::npos) << e.what();
  }
  { std::ofstream(dir / "bad.csv") << "t_ns,x_m\n0,1\n"; }
  EXPECT_THROW(read_truth_csv(dir / "bad.csv"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace netpen::mission
