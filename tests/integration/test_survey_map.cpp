// End-to-end, first half: a short scripted survey of the tank-line scenario (rendered camera and
// AprilTag detection; the pilot steers from truth, the recording holds only sensor data), the tag
// map built from it, checked against the world, and saved for the closed-loop tests (the ctest
// fixture `tank_line_map`, file NETPEN_INTEGRATION_MAP).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/mission/scenario.hpp"
#include "netpen/mission/survey.hpp"

namespace netpen::mission {
namespace {

TEST(TankLineSurvey, MapFromAShortSurveyIsAccurateAgainstTheWorld) {
  std::filesystem::remove(NETPEN_INTEGRATION_MAP);
  const Scenario sc = load_scenario(std::string(NETPEN_CONFIG_DIR) + "/scenarios/tank-line.yaml");
  // A short survey: one lap at one stand-off and the scenario's two depths.
  Scenario survey_sc = sc;
  survey_sc.survey.standoffs_m = {0.5};
  survey_sc.survey.speed_m_s = 0.2;
  SurveyOptions so;
  so.show_progress = false;
  const SurveyResult r = run_survey(survey_sc, so);
  ASSERT_FALSE(r.interrupted);
  ASSERT_GT(r.recording.frames.size(), 100u);
  const mapping::TagMap map = mapping::MapBuilder(sc.onboard.map_builder).build(r.recording);

  int mapped = 0;
  double sum_sq = 0.0;
  for (const auto& t : sc.sim.world.tags) {
    if (const auto* m = map.find(t.id)) {
      sum_sq += (m->X_WT.translation() - t.X_WT.translation()).squaredNorm();
      ++mapped;
    }
  }
  ASSERT_GT(mapped, 10);
  const double rms_m = std::sqrt(sum_sq / mapped);
  std::printf("[integration] map: %d tags, position RMS %.2f mm against the world\n", mapped, 1e3 * rms_m);
  // A regression bound that catches a broken builder (docs/mapping.md has the measured figures).
  EXPECT_LT(rms_m, 0.03);
  mapping::save_tag_map(map, NETPEN_INTEGRATION_MAP);
}

}  // namespace
}  // namespace netpen::mission
