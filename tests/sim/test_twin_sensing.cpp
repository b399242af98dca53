// The honest twin's sensing half (issue 15): flat-port refraction, rolling shutter, frame stamps,
// IMU misalignment and scale, the depth sensor, and the per-seed draws of perturbation_sensing.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <Eigen/Geometry>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/sim/perturbation.hpp"
#include "netpen/sim/sensors/camera_renderer.hpp"
#include "netpen/sim/sensors/camera_test_scene.hpp"
#include "netpen/sim/sensors/flat_port.hpp"
#include "netpen/sim/sensors/nav_sensors.hpp"
#include "netpen/sim/sim_world.hpp"

namespace netpen::sim {
namespace {

// ---------------- flat port ----------------

TEST(FlatPort, BendsRaysAsSnellsLawByHand) {
  // Air rays at 10, 30 and 50 deg; water angles from sin(theta_w) = sin(theta_a) / 1.333, worked out
  // by hand: tan(theta_w) = 0.131388, 0.404638, 0.702213.
  const double tan_air[3] = {0.17632698070846498, 0.5773502691896257, 1.19175359259421};
  const double tan_water[3] = {0.13138829599122115, 0.4046376326522695, 0.7022126380589703};
  for (int i = 0; i < 3; ++i) {
    // Along an oblique azimuth: the ray stays in its plane through the axis.
    const Eigen::Vector2d dir(0.6, -0.8);
    const Eigen::Vector2d w = water_ray_from_air(tan_air[i] * dir, 1.333);
    EXPECT_NEAR(w.norm(), tan_water[i], 1e-12);
    EXPECT_NEAR(w.normalized().dot(dir), 1.0, 1e-12);
    const Eigen::Vector2d back = air_ray_from_water(w, 1.333);
    EXPECT_NEAR((back - tan_air[i] * dir).norm(), 0.0, 1e-12);
  }
  // Beyond the critical angle (48.6 deg in water) no air ray exists.
  EXPECT_TRUE(std::isnan(air_ray_from_water(Eigen::Vector2d(std::tan(deg_to_rad(49.0)), 0.0), 1.333).x()));
}

TEST(FlatPort, ParaxialRaysAreTheAirRaysScaledByOneOverN) {
  // Near the axis refraction is a focal scaling by n: relative error O(r^2).
  for (const double r : {1e-2, 1e-3, 1e-4}) {
    const Eigen::Vector2d w = water_ray_from_air(Eigen::Vector2d(r, 0.0), 1.333);
    EXPECT_NEAR(w.x() * 1.333 / r, 1.0, r * r);  // (n^2 - 1) / 2 r^2 < r^2
  }
}

TEST(FlatPort, ViewpointMatchesARayTraceAndTheParaxialFormula) {
  FlatPort port;  // d 10 mm, t 6 mm, n_port 1.49, n_water 1.333
  // Paraxial: d (1 - n_w) + t (1 - n_w / n_g) = -3.33 mm + 0.63 mm.
  EXPECT_NEAR(paraxial_centre_z_m(port), -0.0026977852348993286, 1e-15);
  EXPECT_NEAR(virtual_centre_z_m(port, 1e-6), paraxial_centre_z_m(port), 1e-9);
  // A ray at 40 deg in air, traced through both faces by hand: its water ray crosses the axis
  // 4.46 mm behind the lens, 1.76 mm behind the paraxial viewpoint (the caustic).
  EXPECT_NEAR(virtual_centre_z_m(port, std::tan(deg_to_rad(40.0))), -0.004456762578724353, 1e-12);
}

TEST(FlatPort, AirLensFitReproducesTheInWaterCalibration) {
  const SimWorld w = load_sim_world("tank");
  const vision::CameraModel& cam = w.cameras.front();
  FlatPort port;
  port.enabled = true;
  const AirLensFit fit = fit_air_lens(cam, port);
  port.air_lens = fit.air_lens;
  // Near the axis the air lens is the water focal length over n.
  EXPECT_NEAR(fit.air_lens.fx * port.n_water / cam.intrinsics().fx, 1.0, 0.02);
  // The residual the onboard model cannot represent: small but not zero (docs/camera-sim.md).
  EXPECT_LT(fit.rms_px, 1.0);
  EXPECT_GT(fit.max_px, 0.0);
  // With the reference range at infinity the pixel's ray is Snell's direction alone, and pixel <->
  // water ray are inverses of each other across the image.
  FlatPort far = port;
  far.reference_range_m = 1e12;
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(3, 3), Eigen::Vector2d(320, 240), Eigen::Vector2d(630, 470)}) {
    const Eigen::Vector2d r = water_ray_for_pixel(far, px);
    ASSERT_TRUE(r.allFinite());
    EXPECT_NEAR((pixel_for_water_ray(far, r) - px).norm(), 0.0, 1e-6);
    // At the reference range the single-viewpoint ray meets the true ray: the true ray leaves the
    // axis at z_v(theta) along Snell's direction d; 0.5 m along it, the point seen from z_v0.
    const Eigen::Vector3d d = Eigen::Vector3d(r.x(), r.y(), 1.0).normalized();
    const double th_w = std::acos(d.z());
    const double s_a = port.n_water * std::sin(th_w);
    const double z_v = virtual_centre_z_m(port, s_a / std::sqrt(1 - s_a * s_a));
    const Eigen::Vector3d P = Eigen::Vector3d(0, 0, z_v) + 0.5 * d - Eigen::Vector3d(0, 0, paraxial_centre_z_m(port));
    const Eigen::Vector2d near = water_ray_for_pixel(port, px);
    EXPECT_NEAR((near - Eigen::Vector2d(P.x() / P.z(), P.y() / P.z())).norm(), 0.0, 1e-9) << px.transpose();
  }
  // At the centre the port's ray and the calibration's agree to a small fraction of a pixel.
  Eigen::Vector2d px;
  const Eigen::Vector2d r = water_ray_for_pixel(port, Eigen::Vector2d(320, 240));
  ASSERT_TRUE(cam.project(Eigen::Vector3d(r.x(), r.y(), 1.0), &px));
  EXPECT_LT((px - Eigen::Vector2d(320, 240)).norm(), 0.5);
}

// ---------------- rolling shutter ----------------

TEST(RollingShutter, RayShiftIsTheMotionOfAStaticPointOverTheRowTime) {
  // A static point at P (in C at the capture stamp); after dt the camera has moved by v dt and turned
  // by w dt, so the point is at R(w dt)^T (P - v dt) in the new camera frame. Its normalised
  // coordinates change by the predicted shift, to first order in dt.
  const Eigen::Vector3d P(0.3, -0.2, 1.5);
  const Eigen::Vector3d v(0.2, -0.1, 0.05), w(0.3, -0.6, 0.4);
  const double dt = 1e-4;
  const Eigen::Matrix3d R = Eigen::AngleAxisd((w * dt).norm(), w.normalized()).toRotationMatrix();
  const Eigen::Vector3d Q = R.transpose() * (P - v * dt);
  const Eigen::Vector2d exact(Q.x() / Q.z() - P.x() / P.z(), Q.y() / Q.z() - P.y() / P.z());
  const Eigen::Vector2d predicted =
      CameraRenderer::rolling_shutter_ray_shift(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z()), dt, v, w, P.z());
  EXPECT_NEAR((predicted - exact).norm(), 0.0, 1e-3 * exact.norm());
}

// The sub-pixel column of the dark-to-bright edge nearest `near_px` in row j (linear interpolation of
// the half-level crossing).
double edge_column(const ImageU8& img, int j, double near_px) {
  const int W = img.width;
  const auto at = [&](int i) { return static_cast<double>(img.pixels[static_cast<std::size_t>(j) * W + i]); };
  double best = NAN, best_d = 1e9;
  for (int i = 1; i < W; ++i) {
    const double a = at(i - 1), b = at(i);
    const double mid = 0.5 * (70.0 + 150.0);
    if ((a - mid) * (b - mid) < 0 && std::abs(b - a) > 30) {
      const double x = i - 1 + (mid - a) / (b - a);
      if (std::abs(x - near_px) < best_d) best_d = std::abs(x - near_px), best = x;
    }
  }
  return best;
}

TEST(RollingShutter, EachRowShowsItsOwnExposureTime) {
  // A camera yawing (about its y axis) past a tag: with a rolling shutter row j is seen t_j =
  // (j / (H - 1) - 1/2) readout later than the stamp, so a vertical edge moves by
  // fx (1 + x^2) w t_j px (rotation: the same at every depth) against the global-shutter image.
  WorldSpec world = camera_test::example_world(0.3, false);
  const vision::CameraModel cam = camera_test::example_camera(false);
  CameraSimParams global = CameraSimParams::clear_water();
  global.antialias_samples = 4;
  CameraSimParams rolling = global;
  rolling.rolling_shutter_readout_s = 0.1;
  const CameraRenderer g(world, cam, global), r(world, cam, rolling);
  const Pose3 X_WC = camera_test::look_at(Eigen::Vector3d(2.6, 1.5, 1.0), Eigen::Vector3d(4.0, 1.5, 1.0));
  const Eigen::Vector3d v = Eigen::Vector3d::Zero(), w(0.0, 1.0, 0.0);
  const ImageU8 a = g.render(X_WC, v, w, 1), b = r.render(X_WC, v, w, 1);
  int checked = 0;
  for (const int j : {150, 200, 240, 280, 330}) {
    const double u0 = edge_column(a, j, 250.0);
    if (std::isnan(u0)) continue;
    const double u1 = edge_column(b, j, u0);
    ASSERT_FALSE(std::isnan(u1)) << "row " << j;
    const double x = (u0 - cam.intrinsics().cx) / cam.intrinsics().fx;
    const double t_j = (j / 479.0 - 0.5) * 0.1;
    const double expected = cam.intrinsics().fx * (-(1 + x * x) * w.y()) * t_j;
    EXPECT_NEAR(u1 - u0, expected, 0.15 + 0.05 * std::abs(expected)) << "row " << j;
    ++checked;
  }
  EXPECT_GE(checked, 3);
  // At rest a rolling shutter changes nothing.
  EXPECT_EQ(g.render(X_WC, v, Eigen::Vector3d::Zero(), 1).pixels, r.render(X_WC, v, Eigen::Vector3d::Zero(), 1).pixels);
}

// ---------------- frame stamps ----------------

TEST(FrameStamps, ToldStampIsCapturePlusOffsetPlusJitter) {
  CameraSimParams p;
  p.seed = 5;
  EXPECT_EQ(p.told_capture_stamp(1'000'000'000, 3), 1'000'000'000);
  p.stamp_offset_s = 0.012;
  p.stamp_jitter_s = 0.004;
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double e = to_seconds(p.told_capture_stamp(0, static_cast<std::uint64_t>(k))) - 0.012;
    sum += e, sum2 += e * e;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.004 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.004, 0.004 * 0.03);
  EXPECT_EQ(p.told_capture_stamp(7, 11), p.told_capture_stamp(7, 11));
}

// ---------------- IMU and depth ----------------

TEST(ImuTwin, MisalignmentRotatesAKnownRateAndScaleMultipliesIt) {
  ImuParams p;
  p.gyro_noise_density = p.gyro_bias_random_walk = p.accel_noise_density = p.accel_bias_random_walk = 0.0;
  // The IMU turned 90 deg about body x: its y axis is body z, so a yaw rate about body z reads on
  // its +y axis (R_BI^T (0, 0, w) = (0, w, 0)), scaled by its y scale factor.
  p.X_BI = make_pose(Eigen::Matrix3d(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero());
  p.gyro_scale = Eigen::Vector3d(1.0, 1.02, 1.0);
  ImuSim imu(p, 1);
  TruthState t;
  t.w_B_rad_s = Eigen::Vector3d(0, 0, 0.5);
  const auto s = imu.measure(t);
  ASSERT_TRUE(s);
  EXPECT_NEAR((s->gyro_rad_s - Eigen::Vector3d(0, 0.51, 0)).norm(), 0.0, 1e-12);
  // Level and at rest the specific force is (0, 0, -g) in B: R_BI^T (0, 0, -g) = (0, -g, 0) in I.
  EXPECT_NEAR((s->accel_m_s2 - Eigen::Vector3d(0, -p.gravity_m_s2, 0)).norm(), 0.0, 1e-9);
}

TEST(DepthTwin, QuantisesInStepsOfItsResolutionAndDrifts) {
  DepthParams p;
  p.noise_m = 0.0;
  p.resolution_m = 0.002;
  DepthSim d(p, 1);
  TruthState t;
  std::map<long, int> levels;
  for (int i = 0; i < 1000; ++i) {
    t.p_WB_m.z() = 0.5 + 1e-5 * i;  // 10 mm in 10 um steps
    const double z = d.measure(t)->depth_m;
    const double steps = z / 0.002;
    EXPECT_NEAR(steps, std::round(steps), 1e-9);
    EXPECT_LE(std::abs(z - t.p_WB_m.z()), 0.001 + 1e-12);
    levels[std::lround(steps)]++;
  }
  EXPECT_EQ(levels.size(), 6u);  // 0.500 .. 0.510 m: levels 250 .. 255
  DepthParams q;
  q.noise_m = 0.0;
  q.drift_m_per_s = 1e-5;
  DepthSim e(q, 1);
  t.p_WB_m.z() = 0.5;
  t.stamp = from_seconds(100.0);
  EXPECT_NEAR(e.measure(t)->depth_m, 0.501, 1e-12);
}

// ---------------- the draws ----------------

SimWorld tank_with(const std::string& selection) {
  SimWorld w = load_sim_world("tank");
  w.perturbations.enabled = true;
  w.perturbations.selection = PerturbationSelection::parse(selection);
  return w;
}

double value(const PerturbationDraw& d, const std::string& name) {
  const std::optional<double> v = d.find(name);
  if (!v) ADD_FAILURE() << "no draw named " << name;
  return v.value_or(NAN);
}

TEST(SensingDraws, ReproduciblePerSeedAndIndependentOfOtherEffects) {
  const SimWorld design = tank_with("all");
  PerturbationDraw a, b, c;
  const SimWorld wa = draw_true_world(design, 7, &a);
  const SimWorld wb = draw_true_world(design, 7, &b);
  ASSERT_EQ(a.values.size(), b.values.size());
  for (std::size_t i = 0; i < a.values.size(); ++i) EXPECT_EQ(a.values[i], b.values[i]);
  EXPECT_EQ(wa.world.tags[3].X_WT.matrix(), wb.world.tags[3].X_WT.matrix());
  // Selecting one effect draws exactly what "all" draws for it.
  draw_true_world(tank_with("camera.intrinsics"), 7, &c);
  EXPECT_EQ(value(c, "camera.focal_rel_error"), value(a, "camera.focal_rel_error"));
  for (const auto& [n, v] : c.values) EXPECT_EQ(n.rfind("camera.", 0), 0u) << n;
  // The applied draws: the true camera, tags, IMU and depth sensor differ from the design.
  EXPECT_NE(wa.cameras.front().intrinsics().fx, design.cameras.front().intrinsics().fx);
  EXPECT_NE(wa.cameras.front().X_GC().translation(), design.cameras.front().X_GC().translation());
  EXPECT_NE(wa.world.tags[0].size_m, design.world.tags[0].size_m);
  EXPECT_TRUE(wa.camera_sim.port.enabled);
  EXPECT_EQ(wa.camera_sim.rolling_shutter_readout_s, 0.03);
  EXPECT_EQ(wa.sensors.depth.resolution_m, 0.002);
  EXPECT_NE(wa.sensors.imu.gyro_scale, Eigen::Vector3d::Ones());
  // The design itself is untouched, and "none" is the design.
  EXPECT_FALSE(design.camera_sim.port.enabled);
  PerturbationDraw nd;
  const SimWorld wn = draw_true_world(tank_with("none"), 7, &nd);
  EXPECT_TRUE(nd.values.empty());
  EXPECT_EQ(wn.world.tags[0].X_WT.matrix(), design.world.tags[0].X_WT.matrix());
}

TEST(SensingDraws, FollowTheirDistributionsOverSeeds) {
  // 1000 seeds (no refraction: the fit is the slow part): every normal draw has mean 0 within 4
  // standard errors and its configured sigma within 10 %.
  const SimWorld design = tank_with("camera.intrinsics,camera.mount,tags.scale,imu,depth.offset,depth.drift");
  const std::map<std::string, double> sigma{{"camera.focal_rel_error", 0.003},
                                            {"camera.cx_px_error", 2.0},
                                            {"camera.mount_dx_m", 0.002},
                                            {"camera.mount_rot_z_rad", deg_to_rad(0.5)},
                                            {"tags.scale_common_rel", 0.003},
                                            {"imu.misalignment_y_rad", deg_to_rad(0.5)},
                                            {"imu.gyro_scale_rel_x", 0.01},
                                            {"imu.accel_scale_rel_z", 0.005},
                                            {"depth.offset_m", 0.005},
                                            {"depth.drift_m_per_s", 1e-5}};
  std::map<std::string, std::pair<double, double>> sums;
  const int n = 1000;
  for (int s = 0; s < n; ++s) {
    PerturbationDraw d;
    draw_true_world(design, static_cast<std::uint64_t>(s), &d);
    for (const auto& [name, v] : d.values) {
      if (!sigma.count(name)) continue;
      sums[name].first += v;
      sums[name].second += v * v;
    }
  }
  ASSERT_EQ(sums.size(), sigma.size());
  for (const auto& [name, s] : sigma) {
    const double mean = sums[name].first / n;
    const double sd = std::sqrt(sums[name].second / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 4 * s / std::sqrt(n)) << name;
    EXPECT_NEAR(sd / s, 1.0, 0.1) << name;
  }
}

TEST(SensingDraws, OutOfRangeValuesNameFileLineAndKey) {
  const auto node = io::YamlNode::parse_string(
      "enabled: true\nsensing:\n  camera:\n    intrinsics: {focal_sigma_rel: 0.5}\n", "w.yaml");
  try {
    parse_perturbation_spec(node);
    FAIL() << "accepted a 50 % focal-length sigma";
  } catch (const io::ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("w.yaml:4"), std::string::npos) << m;
    EXPECT_NE(m.find("focal_sigma_rel"), std::string::npos) << m;
  }
  const auto typo = io::YamlNode::parse_string("sensing:\n  depth:\n    ofset: {sigma_m: 0.01}\n", "w.yaml");
  try {
    parse_perturbation_spec(typo);
    FAIL() << "accepted an unknown effect";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("w.yaml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ofset"), std::string::npos) << e.what();
  }
  const auto negative = io::YamlNode::parse_string("sensing:\n  tags:\n    flatness: {tilt_sigma_deg: -1}\n", "w.yaml");
  EXPECT_THROW(parse_perturbation_spec(negative), io::ConfigError);
}

TEST(SensingDraws, SelectionNamesAreChecked) {
  EXPECT_TRUE(PerturbationSelection::parse("camera,tags.scale,thrusters,battery.sag,water").unknown_items().empty());
  const auto bad = PerturbationSelection::parse("camera.refractoin,imu,thruster,plant.hydro").unknown_items();
  ASSERT_EQ(bad.size(), 3u);
  EXPECT_EQ(bad[0], "camera.refractoin");
  EXPECT_EQ(bad[1], "thruster");
  EXPECT_EQ(bad[2], "plant.hydro");
  // Both halves' effects are known, each once.
  const auto names = known_effect_names();
  EXPECT_EQ(names.size(), sensing_effect_names().size() + actuation_effect_names().size());
}

}  // namespace
}  // namespace netpen::sim
