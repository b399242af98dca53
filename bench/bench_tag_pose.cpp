// Cost of one tag's pose from its four corners (vision::estimate_tag_pose: both IPPE solutions,
// each polished to its least-squares optimum), the per-detection step of the onboard localizer and
// of every map build (mapping::internal::tag_pose_candidates). 256 noisy views of a 0.1 m tag at
// 0.5-3 m, 0-60 deg off axis, 0.5 px corner noise, on a 640x480 pinhole; one core.
// Run with --benchmark_repetitions=5 and read the _min rows on a loaded machine.
#include <algorithm>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "netpen/core/angles.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/vision/camera_model.hpp"
#include "netpen/vision/tag_pose.hpp"

namespace {

using namespace netpen;

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

constexpr double kTagSizeM = 0.1;

vision::CameraModel camera() {
  vision::CameraIntrinsics in;
  in.width_px = 640;
  in.height_px = 480;
  in.fx = in.fy = 500.0;
  in.cx = 320.0;
  in.cy = 240.0;
  return vision::CameraModel(in);
}

std::vector<TagObservation> views() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<TagObservation> out;
  while (out.size() < 256) {
    const double z = 0.5 + 1.25 * (u(rng) + 1.0);
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), 0.2 * u(rng)).normalized();
    const double tilt = deg_to_rad(60.0) * 0.5 * (u(rng) + 1.0);
    Pose3 X_CT = Pose3::Identity();
    X_CT.linear() = (Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, axis))
                        .toRotationMatrix();
    X_CT.translation() = Eigen::Vector3d(0.3 * z * u(rng), 0.2 * z * u(rng), z);
    TagObservation t;
    t.id = static_cast<int>(out.size());
    bool inside = true;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d p = X_CT * tag_corner_in_tag(i, kTagSizeM);
      const Eigen::Vector2d px(500.0 * p.x() / p.z() + 320.0 + noise(rng), 500.0 * p.y() / p.z() + 240.0 + noise(rng));
      inside = inside && px.x() > 0 && px.x() < 640 && px.y() > 0 && px.y() < 480;
      t.corners_px[i] = t.corners_undistorted_px[i] = px;
    }
    if (inside) out.push_back(t);
  }
  return out;
}

void BM_TagPose(benchmark::State& state) {
  const vision::CameraModel cam = camera();
  const std::vector<TagObservation> obs = views();
  const vision::TagPoseParams params;
  std::size_t i = 0;
  for (auto _ : state) {
    const vision::TagPoseResult r = vision::estimate_tag_pose(obs[i], kTagSizeM, cam, params);
    benchmark::DoNotOptimize(r.solutions[0].X_CT);
    i = (i + 1) % obs.size();
  }
}

}  // namespace

BENCHMARK(BM_TagPose)->Unit(benchmark::kMicrosecond)->ComputeStatistics("min", min_of);
BENCHMARK_MAIN();
