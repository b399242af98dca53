// bench_tagslam: netpen's map builder on TagSLAM projects, with the TagSLAM configuration
// (config/mapping/map-builder-tagslam.yaml: every epoch a keyframe).
//  - BM_TagSlamCase/test_2, /test_7: a shared regression case read (bag, bz2) and built, as
//    `netpen tagslam-compare` does (skipped without ../shared/testdata/tagslam). Goal (issue 16): <= 2 s.
//  - BM_TagSlamConfig16kFrames2Cameras55Tags: a synthetic survey of the held-back run's size (16,000
//    frames at 20 Hz, two cameras 40 deg apart, 55 tags on a ring, 0.3 px corner noise, no IMU or
//    depth as in a TagSLAM project), the second camera's extrinsics under a prior as camera_poses.yaml
//    gives it. The survey is generated outside the timed region; the map error against truth is printed.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include "netpen/core/angles.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/tagslam/compare.hpp"
#include "synthetic.hpp"

namespace {

using namespace netpen;

mapping::MapBuilderParams tagslam_config() {
  return mapping::load_map_builder_params(NETPEN_CONFIG_DIR "/mapping/map-builder-tagslam.yaml");
}

void BM_TagSlamCase(benchmark::State& state, const char* name) {
  const std::filesystem::path dir = std::filesystem::path(NETPEN_SHARED_DIR) / "testdata" / "tagslam" / name;
  if (!std::filesystem::exists(dir / "tagslam.yaml")) {
    state.SkipWithError(("no " + dir.string() + " (TagSLAM test data)").c_str());
    return;
  }
  const mapping::MapBuilderParams base = tagslam_config();
  tagslam::CaseComparison c;
  for (auto _ : state) c = tagslam::compare_case(dir, base);
  state.counters["frames"] = c.run.frames;
  state.counters["tags"] = c.tags_mapped;
  state.counters["position_rms_mm"] = 1e3 * c.position_rms_m;
  state.counters["rig_ate_mm"] = 1e3 * c.rig_ate_m;
  state.counters["read_s"] = c.run.read_s;
  state.counters["build_s"] = c.run.build_s;
}
BENCHMARK_CAPTURE(BM_TagSlamCase, test_2, "test_2")->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_TagSlamCase, test_7, "test_7")->Unit(benchmark::kSecond)->Iterations(1);

void BM_TagSlamConfig16kFrames2Cameras55Tags(benchmark::State& state) {
  const mapping::TagMap truth = mapping::testing::ring_of_tags(55, 1.5, 0.1, 1.15, 1.45);
  auto survey = mapping::testing::make_survey(truth, 16000, 20.0, 0.3, 5);
  mapping::SurveyRecording& rec = survey.rec;
  rec.imu.clear();
  rec.depth.clear();
  // The second camera: the first turned 40 deg to the right about the rig's z axis.
  const vision::CameraModel& cam0 = rec.cameras.front();
  const Pose3 X_GC1 = make_pose(rotation_from_rpy(0, 0, deg_to_rad(40.0)) * cam0.X_GC().linear(),
                                cam0.X_GC().translation() + Eigen::Vector3d(0, 0.1, 0));
  rec.cameras.push_back(vision::CameraModel(cam0.intrinsics(), X_GC1));
  std::mt19937 rng(6);
  const std::size_t n = rec.frames.size();
  for (std::size_t i = 0; i < n; ++i) {
    DetectionFrame f = mapping::testing::observe_frame(rec.cameras[1], survey.truth[i], truth, 0.3, rng,
                                                       rec.frames[i].capture_stamp);
    f.camera_index = 1;
    rec.frames.push_back(std::move(f));
  }
  mapping::MapBuilderParams p = tagslam_config();
  p.reference_tag_id = 0;
  p.T_map_reference_tag = truth.find(0)->X_WT;
  p.use_gravity_prior = false;
  p.use_depth_prior = false;
  p.optimize_extrinsics = true;
  mapping::MapBuilderParams::ExtrinsicsPrior ep;
  ep.X_GC = X_GC1;
  ep.sqrt_information = Eigen::Matrix<double, 6, 6>::Identity() * 100.0;  // 1 cm / 10 mrad
  p.extrinsics_priors = {std::nullopt, ep};
  mapping::MapBuildReport rep;
  mapping::TagMap map;
  for (auto _ : state) map = mapping::MapBuilder(p).build(rec, &rep);
  double ps = 0, rs = 0;
  for (const auto& t : map.all_tags()) {
    const auto* g = truth.find(t.id);
    ps += (t.X_WT.translation() - g->X_WT.translation()).squaredNorm();
    rs += std::pow(rad_to_deg(Eigen::AngleAxisd(t.X_WT.linear().transpose() * g->X_WT.linear()).angle()), 2);
  }
  const double nt = static_cast<double>(map.tag_count());
  state.counters["frames"] = rep.frames;
  state.counters["keyframes"] = rep.keyframes;
  state.counters["tags"] = nt;
  state.counters["observations_used"] = rep.observations_used;
  state.counters["position_rms_mm"] = 1e3 * std::sqrt(ps / nt);
  state.counters["rotation_rms_deg"] = std::sqrt(rs / nt);
  state.counters["reprojection_rms_px"] = rep.reprojection_rms_px;
}
BENCHMARK(BM_TagSlamConfig16kFrames2Cameras55Tags)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
