#pragma once
// Synthetic survey data for the mapping tests and benchmarks: true tag poses on the inside of a
// polygonal cage wall, a vehicle trajectory, and detections made by projecting the true corners
// through vision::CameraModel with seeded pixel noise. Independent of the code under test: it only
// uses the camera model (forward projection, undistortion) and core geometry.
#include <cmath>
#include <random>
#include <vector>

#include "netpen/core/msgs.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::mapping::testing {

inline vision::CameraModel make_camera(bool distorted = true) {
  vision::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = 520;
  k.fy = 515;
  k.cx = 322;
  k.cy = 238;
  if (distorted) {
    k.model = vision::DistortionModel::kPlumbBob;
    k.distortion = {-0.12, 0.03, 0.0005, -0.0003, 0.0};
  }
  // Forward-looking camera: C x = rig y (right), C y = rig z (down), C z = rig x (forward).
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 1, 0);
  R.col(1) = Eigen::Vector3d(0, 0, 1);
  R.col(2) = Eigen::Vector3d(1, 0, 0);
  return vision::CameraModel(k, make_pose(R, Eigen::Vector3d(0.15, 0.02, 0.05)));
}

// A tag on a vertical wall, its face (tag +z) pointing along the horizontal `normal` (NED), printed
// upright (tag +y = world up = NED -z).
inline Pose3 wall_tag_pose(const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double twist = 0.0) {
  const Eigen::Vector3d z = normal.normalized();
  const Eigen::Vector3d y0(0, 0, -1);
  const Eigen::Vector3d x0 = y0.cross(z);
  Eigen::Matrix3d R;
  R.col(0) = x0;
  R.col(1) = y0;
  R.col(2) = z;
  return make_pose(R * Eigen::AngleAxisd(twist, Eigen::Vector3d::UnitZ()).toRotationMatrix(), centre);
}

// `n` tags on the inside of a circle of radius r (NED, centre at the origin), in two rows.
inline TagMap ring_of_tags(int n, double radius_m, double size_m, double depth_top_m, double depth_bottom_m) {
  TagMap map;
  map.bodies.push_back(MapBody{"map", true, {}});
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.14159265358979 * (i / 2) / std::ceil(n / 2.0) + (i % 2) * 0.12;
    const Eigen::Vector3d c(radius_m * std::cos(a), radius_m * std::sin(a), i % 2 ? depth_bottom_m : depth_top_m);
    MapTag t;
    t.id = i;
    t.size_m = size_m;
    t.X_WT = wall_tag_pose(c, -c.cwiseProduct(Eigen::Vector3d(1, 1, 0)), 0.05 * (i % 3 - 1));
    map.bodies.front().tags.push_back(t);
  }
  return map;
}

// Projects one tag: false unless all four corners are in the image (with a margin), in front of the
// camera, and the tag faces the camera.
inline bool observe_tag(const vision::CameraModel& cam, const Pose3& X_WG, const MapTag& tag, double noise_px,
                        std::mt19937& rng, TagObservation* out, double max_range_m = 4.0) {
  const Pose3 X_CT = (X_WG * cam.X_GC()).inverse() * tag.X_WT;
  const Eigen::Vector3d n_cam = X_CT.linear().col(2);
  const Eigen::Vector3d t = X_CT.translation();
  if (t.z() <= 0.1 || t.norm() > max_range_m) return false;
  if (n_cam.dot(-t.normalized()) < 0.2) return false;  // seen from behind or too obliquely
  std::normal_distribution<double> noise(0.0, noise_px);
  TagObservation o;
  o.id = tag.id;
  o.decision_margin = 80;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2d px;
    if (!cam.project(X_CT * tag_corner_in_tag(i, tag.size_m), &px)) return false;
    if (!cam.in_image(px, 5.0)) return false;
    px += Eigen::Vector2d(noise(rng), noise(rng));
    o.corners_px[i] = px;
    o.corners_undistorted_px[i] = cam.undistort_px(px);
  }
  *out = o;
  return true;
}

inline DetectionFrame observe_frame(const vision::CameraModel& cam, const Pose3& X_WG, const TagMap& map,
                                    double noise_px, std::mt19937& rng, Time stamp) {
  DetectionFrame f;
  f.capture_stamp = stamp;
  f.delivery_stamp = stamp + 30'000'000;
  for (const auto& t : map.all_tags()) {
    TagObservation o;
    if (observe_tag(cam, X_WG, t, noise_px, rng, &o)) f.tags.push_back(o);
  }
  return f;
}

// A slow survey: the rig circles at radius r_path inside the ring at two depths, yawing so that
// the forward camera sweeps the wall, with small roll/pitch wobble. Pose at time s (seconds).
inline Pose3 survey_pose(double s, double period_s, double r_path_m, double depth_a_m, double depth_b_m) {
  const double w = 2.0 * 3.14159265358979 / period_s;
  const double a = w * s;
  const double lap = std::floor(s / period_s);
  const double depth = static_cast<int>(lap) % 2 == 0 ? depth_a_m : depth_b_m;
  const Eigen::Vector3d p(r_path_m * std::cos(a), r_path_m * std::sin(a), depth + 0.02 * std::sin(0.7 * s));
  // Face outward toward the wall, with a +-35 deg yaw sweep.
  const double yaw = a + 0.6 * std::sin(0.31 * s);
  const double roll = 0.03 * std::sin(0.5 * s), pitch = 0.04 * std::sin(0.37 * s + 1.0);
  return make_pose(rotation_from_rpy(roll, pitch, yaw), p);
}

struct SyntheticSurvey {
  SurveyRecording rec;
  std::vector<Pose3> truth;  // X_WG per frame
};

inline SyntheticSurvey make_survey(const TagMap& map, int frames, double rate_hz, double noise_px, unsigned seed,
                                   double period_s = 60.0, double r_path_m = 0.8) {
  SyntheticSurvey s;
  std::mt19937 rng(seed);
  const vision::CameraModel cam = make_camera();
  s.rec.cameras.push_back(cam);
  std::normal_distribution<double> an(0.0, 0.01), dn(0.0, 0.002);
  const double g = 9.81;
  const Time dt = period_from_hz(rate_hz);
  for (int i = 0; i < frames; ++i) {
    const Time t = i * dt;
    const Pose3 T = survey_pose(to_seconds(t), period_s, r_path_m, 1.2, 1.4);
    s.truth.push_back(T);
    s.rec.frames.push_back(observe_frame(cam, T, map, noise_px, rng, t));
  }
  // IMU at 4x and depth at 2x the camera rate; the vehicle is slow, so specific force ~ -g.
  for (int i = 0; i < frames * 4; ++i) {
    const Time t = i * dt / 4;
    const Pose3 T = survey_pose(to_seconds(t), period_s, r_path_m, 1.2, 1.4);
    ImuSample m;
    m.stamp = t;
    m.accel_m_s2 = T.linear().transpose() * Eigen::Vector3d(0, 0, -g) + Eigen::Vector3d(an(rng), an(rng), an(rng));
    s.rec.imu.push_back(m);
  }
  for (int i = 0; i < frames * 2; ++i) {
    const Time t = i * dt / 2;
    const Pose3 T = survey_pose(to_seconds(t), period_s, r_path_m, 1.2, 1.4);
    s.rec.depth.push_back(DepthSample{t, T.translation().z() + dn(rng)});
  }
  return s;
}

}  // namespace netpen::mapping::testing
