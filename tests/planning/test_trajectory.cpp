#include <gtest/gtest.h>

#include <cmath>

#include "netpen/core/angles.hpp"
#include "netpen/planning/trajectory.hpp"
#include "test_shapes.hpp"

namespace netpen::planning {
namespace {

double brute_distance(const Polygon2& poly, const Eigen::Vector2d& p) {
  double best = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

MissionParams base_params(double standoff, std::vector<double> depths) {
  MissionParams p;
  p.standoff_m = standoff;
  p.depths_m = std::move(depths);
  return p;
}

struct Plan {
  NetBoundary net;
  OffsetPath path;
  MissionParams params;
  Trajectory traj;
};

Plan make_plan(const NetBoundary& net, const MissionParams& params, const Vector4d& launch) {
  OffsetOptions o;
  o.reflex_join = params.reflex_join;
  OffsetPath path = offset_inward(net, params.standoff_m, o);
  Trajectory traj = plan_inspection(net, path, params, launch, 0);
  return {net, path, params, traj};
}

struct Stats {
  double max_pos_jump_m = 0, max_yaw_jump = 0, max_vel_jump = 0, max_yaw_rate_jump = 0;
  double max_fd_vel_err = 0, max_fd_acc_err = 0;
  double straight_standoff_err = 0, arc_standoff_err = 0, min_net_distance = 1e9;
  double cruise_speed_min = 1e9, cruise_speed_max = 0;
  int cruise_samples = 0, straight_samples = 0;
  double max_facing_err = 0;      // body x vs the direction to the nearest net point
  double min_sway_along_y = 1e9;  // velocity . body y on cruising straights (sign = sway side)
  double max_surge_speed = 0;     // |velocity . body x| on straights
  double max_speed_xy = 0, max_speed_z = 0, max_yaw_rate = 0;
  double worst_acc_t = 0;
};

// Samples the trajectory every `stride` seconds (default h) and measures everything the acceptance
// asks for, with derivatives taken by central differences of eta over +-h (independent of the
// analytic eta_dot). Segment boundaries are checked exactly by expect_continuous_at_boundaries.
Stats measure(const Plan& plan, double h, double stride = 0.0) {
  if (stride <= 0.0) stride = h;
  Stats s;
  const Trajectory& tr = plan.traj;
  const double T = tr.duration_s();
  const double d = plan.params.standoff_m;
  for (double t = h; t < T - h; t += stride) {
    const Reference r0 = tr.sample_at(t - h), r1 = tr.sample_at(t), r2 = tr.sample_at(t + h);
    s.max_pos_jump_m = std::max(s.max_pos_jump_m, (r2.eta_d.head<3>() - r1.eta_d.head<3>()).norm());
    s.max_yaw_jump = std::max(s.max_yaw_jump, std::abs(angle_diff(r2.eta_d[3], r1.eta_d[3])));
    s.max_vel_jump = std::max(s.max_vel_jump, (r2.eta_dot_d.head<3>() - r1.eta_dot_d.head<3>()).norm());
    s.max_yaw_rate_jump = std::max(s.max_yaw_rate_jump, std::abs(r2.eta_dot_d[3] - r1.eta_dot_d[3]));
    Vector4d fd_vel = (r2.eta_d - r0.eta_d) / (2 * h);
    fd_vel[3] = angle_diff(r2.eta_d[3], r0.eta_d[3]) / (2 * h);
    s.max_fd_vel_err = std::max(s.max_fd_vel_err, (fd_vel - r1.eta_dot_d).cwiseAbs().maxCoeff());
    const Vector4d fd_acc = (r2.eta_dot_d - r0.eta_dot_d) / (2 * h);
    const double acc_err = (fd_acc - r1.eta_ddot_d).cwiseAbs().maxCoeff();
    if (acc_err > s.max_fd_acc_err) {
      s.max_fd_acc_err = acc_err;
      s.worst_acc_t = t;
    }
    s.max_speed_xy = std::max(s.max_speed_xy, r1.eta_dot_d.head<2>().norm());
    s.max_speed_z = std::max(s.max_speed_z, std::abs(r1.eta_dot_d[2]));
    s.max_yaw_rate = std::max(s.max_yaw_rate, std::abs(r1.eta_dot_d[3]));

    const SegmentInfo info = tr.info_at(t);
    const Eigen::Vector2d p = r1.eta_d.head<2>();
    const double dist = brute_distance(plan.net.polygon(), p);
    const bool following = info.kind == SegmentKind::kStraight || info.kind == SegmentKind::kArc ||
                           info.kind == SegmentKind::kTurn;
    if (following) s.min_net_distance = std::min(s.min_net_distance, dist);
    const Eigen::Vector2d bx(std::cos(r1.eta_d[3]), std::sin(r1.eta_d[3])), by(-bx.y(), bx.x());
    if (info.kind == SegmentKind::kStraight) {
      ++s.straight_samples;
      s.straight_standoff_err = std::max(s.straight_standoff_err, std::abs(dist - d));
      // The net point straight ahead along body x is at the stand-off.
      s.max_facing_err = std::max(s.max_facing_err, brute_distance(plan.net.polygon(), p + d * bx));
      const SegmentInfo i0 = tr.info_at(t - h), i2 = tr.info_at(t + h);
      if (i0.index == info.index && i2.index == info.index) {
        s.max_surge_speed = std::max(s.max_surge_speed, std::abs(fd_vel.head<2>().dot(bx)));
      }
      if (info.cruising && i0.cruising && i2.cruising && i0.index == info.index && i2.index == info.index) {
        const double v = (r2.eta_d.head<2>() - r0.eta_d.head<2>()).norm() / (2 * h);
        s.cruise_speed_min = std::min(s.cruise_speed_min, v);
        s.cruise_speed_max = std::max(s.cruise_speed_max, v);
        s.min_sway_along_y = std::min(s.min_sway_along_y, fd_vel.head<2>().dot(by));
        ++s.cruise_samples;
      }
      EXPECT_NEAR((info.net_normal_W - bx).norm(), 0.0, 1e-9);
    }
    if (info.kind == SegmentKind::kArc) s.arc_standoff_err = std::max(s.arc_standoff_err, std::abs(dist - d));
  }
  return s;
}

// Values at both sides of every segment boundary agree (no jumps hidden between samples).
void expect_continuous_at_boundaries(const Trajectory& tr) {
  for (std::size_t i = 1; i < tr.segments().size(); ++i) {
    const double tb = tr.segments()[i].t0_s;
    const Reference a = tr.segments()[i - 1].sample(tb), b = tr.segments()[i].sample(tb);
    EXPECT_LT((a.eta_d.head<3>() - b.eta_d.head<3>()).norm(), 1e-6) << "segment " << i;
    EXPECT_LT(std::abs(angle_diff(a.eta_d[3], b.eta_d[3])), 1e-6) << "segment " << i;
    EXPECT_LT((a.eta_dot_d - b.eta_dot_d).norm(), 1e-9) << "segment " << i;
    EXPECT_LT((a.eta_ddot_d - b.eta_ddot_d).norm(), 1e-9) << "segment " << i;
  }
}

void expect_smooth(const Stats& s, const MissionParams& p, double h) {
  const double vmax = std::max({p.speed_m_s, p.transit_speed_m_s, p.vertical_speed_m_s});
  EXPECT_LE(s.max_pos_jump_m, vmax * h * 1.0001);
  EXPECT_LE(s.max_yaw_jump, p.max_yaw_rate_rad_s * h * 1.0001);
  // Velocity changes at most by (tangential + centripetal acceleration) * h.
  EXPECT_LE(s.max_vel_jump, 3.0 * p.max_accel_m_s2 * h);
  EXPECT_LE(s.max_yaw_rate_jump, p.max_yaw_accel_rad_s2 * h * 1.0001);
  // eta_dot_d is the derivative of eta_d and eta_ddot_d that of eta_dot_d, up to the central
  // difference's truncation (jerk * h^2 / 6, and jerk * h / 2 where the jerk switches); a step of
  // 1 mm/s in eta_dot_d would show as 0.05 m/s^2 here.
  ASSERT_LE(h, 0.01);
  EXPECT_LT(s.max_fd_vel_err, 1e-4);
  EXPECT_LT(s.max_fd_acc_err, 1e-2) << "worst at t = " << s.worst_acc_t;
  EXPECT_LE(s.max_speed_xy, std::max(p.speed_m_s, p.transit_speed_m_s) * (1 + 1e-9));
  EXPECT_LE(s.max_speed_z, p.vertical_speed_m_s * (1 + 1e-9));
  EXPECT_LE(s.max_yaw_rate, p.max_yaw_rate_rad_s * (1 + 1e-9));
}

void expect_net_following(const Stats& s, const MissionParams& p) {
  ASSERT_GT(s.cruise_samples, 100);
  EXPECT_LT(s.straight_standoff_err, 1e-3);
  EXPECT_LT(s.arc_standoff_err, 1e-3);
  EXPECT_GT(s.min_net_distance, p.standoff_m - 1e-3);
  EXPECT_GE(s.cruise_speed_min, 0.99 * p.speed_m_s);
  EXPECT_LE(s.cruise_speed_max, 1.01 * p.speed_m_s);
  EXPECT_LT(s.max_facing_err, 1e-3);
  EXPECT_LT(s.max_surge_speed, 1e-6);  // all motion along body y on straights
}

TEST(Trajectory, TankLoopTwoLayers) {
  const auto net = NetBoundary::from_polygon(test::tank_rectangle(), 0.0, 0.61);
  auto params = base_params(0.5, {0.2, 0.4});
  params.start_fraction = 0.3;
  const Plan plan = make_plan(net, params, Vector4d(1.3, 0.85, 0.0, 0.4));
  const double h = 0.01;
  const Stats s = measure(plan, h);
  expect_smooth(s, params, h);
  expect_net_following(s, params);
  EXPECT_GT(s.min_sway_along_y, 0.099);  // sway right (+body y)
  expect_continuous_at_boundaries(plan.traj);
  // Structure: descend, approach, 5 straights + 4 corner turns per lap, one change of layer,
  // return, surface.
  int straights = 0, turns = 0, changes = 0;
  for (const auto& seg : plan.traj.segments()) {
    straights += seg.kind == SegmentKind::kStraight;
    turns += seg.kind == SegmentKind::kTurn;
    changes += seg.kind == SegmentKind::kChangeLayer;
  }
  EXPECT_EQ(straights, 10);
  EXPECT_EQ(turns, 8);
  EXPECT_EQ(changes, 1);
  EXPECT_EQ(plan.traj.segments().front().kind, SegmentKind::kDescend);
  EXPECT_EQ(plan.traj.segments().back().kind, SegmentKind::kSurface);
  const Vector4d end = plan.traj.end_eta();
  EXPECT_NEAR(end[0], 1.3, 1e-9);
  EXPECT_NEAR(end[1], 0.85, 1e-9);
  EXPECT_NEAR(end[2], 0.0, 1e-9);
  // Lap length: along-track distance at the end of layer 0 is the offset loop's perimeter.
  double along = 0;
  for (const auto& seg : plan.traj.segments()) {
    if (seg.layer == 0 && seg.kind == SegmentKind::kStraight) along = seg.info(seg.t1_s(), 0).along_track_m;
  }
  EXPECT_NEAR(along, 2 * (1.59 + 0.70), 1e-6);
}

TEST(Trajectory, SeaCageCircleTwoLayers) {
  const auto net = NetBoundary::from_circle({0, 0}, 25.0, 0.05, 0.0, 10.0);
  auto params = base_params(1.0, {2.0, 5.0});
  const Plan plan = make_plan(net, params, Vector4d(0, 0, 0, 0));
  const double h = 0.01;
  const Stats s = measure(plan, h, 0.07);  // ~40k samples over the 3000 s mission
  expect_smooth(s, params, h);
  expect_net_following(s, params);
  expect_continuous_at_boundaries(plan.traj);
}

TEST(Trajectory, LShapeAndStarRoundCorners) {
  for (const auto& poly : {test::l_shape(), test::star()}) {
    const auto net = NetBoundary::from_polygon(poly, 0.0, 5.0);
    auto params = base_params(0.8, {1.0});
    const Eigen::Vector2d c = net.centroid_m();
    const Plan plan = make_plan(net, params, Vector4d(c.x(), c.y(), 0.0, 0.0));
    const double h = 0.01;
    const Stats s = measure(plan, h, 0.03);
    expect_smooth(s, params, h);
    expect_net_following(s, params);
    expect_continuous_at_boundaries(plan.traj);
    int arcs = 0;
    for (const auto& seg : plan.traj.segments()) arcs += seg.kind == SegmentKind::kArc;
    EXPECT_EQ(arcs, poly.size() == 6 ? 1 : 5);
  }
}

TEST(Trajectory, BlendedCornersStayOutsideTheStandoff) {
  const auto net = NetBoundary::from_polygon(test::tank_rectangle(), 0.0, 0.61);
  auto params = base_params(0.5, {0.3});
  params.corner_mode = CornerMode::kBlend;
  params.blend_radius_m = 0.2;
  params.start_fraction = 0.5;
  const Plan plan = make_plan(net, params, Vector4d(1.3, 0.85, 0.0, 0.0));
  const double h = 0.01;
  const Stats s = measure(plan, h);
  expect_smooth(s, params, h);
  expect_net_following(s, params);
  expect_continuous_at_boundaries(plan.traj);
  int fillets = 0, rotations = 0;
  for (const auto& seg : plan.traj.segments()) {
    fillets += seg.shape == Segment::Shape::kArc;
    rotations += seg.shape == Segment::Shape::kRotate;
  }
  EXPECT_EQ(fillets, 4);
  EXPECT_EQ(rotations, 0);
  // The fillet midpoint of a right-angle corner is r (sqrt 2 - 1) inside the sharp corner, i.e.
  // d + r (1 - 1/sqrt 2) from each wall (independent geometry).
  for (const auto& seg : plan.traj.segments()) {
    if (seg.shape != Segment::Shape::kArc) continue;
    const Eigen::Vector2d mid = seg.sample(0.5 * (seg.t0_s + seg.t1_s())).eta_d.head<2>();
    EXPECT_NEAR(brute_distance(net.polygon(), mid), 0.5 + 0.2 * (1 - std::sqrt(0.5)), 1e-6);
  }
}

TEST(Trajectory, TankLineSinglePassFacesTheNet) {
  const auto net = NetBoundary::from_polygon(test::tank_rectangle(), 0.0, 0.61);
  auto params = base_params(0.5, {0.305});
  params.mode = MissionMode::kLine;
  params.start_edge = 0;
  params.start_fraction = 0.1;
  params.end_fraction = 0.9;
  const Plan plan = make_plan(net, params, Vector4d(1.3, 0.85, 0.0, 0.0));
  int straights = 0;
  for (const auto& seg : plan.traj.segments()) {
    if (seg.kind != SegmentKind::kStraight) continue;
    ++straights;
    const Reference a = seg.sample(seg.t0_s), b = seg.sample(seg.t1_s());
    // Edge 0 runs (0,0)->(2.59,0); its offset line y = 0.5 spans x in [0.5, 2.09].
    EXPECT_NEAR(a.eta_d[0], 0.5 + 0.1 * 1.59, 1e-5);
    EXPECT_NEAR(b.eta_d[0], 0.5 + 0.9 * 1.59, 1e-5);
    EXPECT_NEAR(a.eta_d[1], 0.5, 1e-5);
    EXPECT_NEAR(a.eta_d[2], 0.305, 1e-12);
    EXPECT_NEAR(a.eta_d[3], -kPi / 2, 1e-12);  // facing -y, the wall at y = 0
  }
  EXPECT_EQ(straights, 1);
  const double h = 0.01;
  const Stats s = measure(plan, h);
  expect_smooth(s, params, h);
  expect_net_following(s, params);
  EXPECT_GT(s.min_sway_along_y, 0.099);
}

TEST(Trajectory, SwayLeftReversesTravel) {
  const auto net = NetBoundary::from_polygon(test::tank_rectangle(), 0.0, 0.61);
  auto params = base_params(0.5, {0.3});
  params.sway = SwayDirection::kLeft;
  params.start_fraction = 0.5;
  const Plan plan = make_plan(net, params, Vector4d(1.3, 0.85, 0.0, 0.0));
  const double h = 0.01;
  const Stats s = measure(plan, h);
  expect_net_following(s, params);
  EXPECT_LT(s.min_sway_along_y, -0.099);  // every cruising straight moves along -body y
}

TEST(Trajectory, LineModeAlternatesPassesAcrossLayers) {
  const auto net = NetBoundary::from_polygon(test::tank_rectangle(), 0.0, 0.61);
  auto params = base_params(0.5, {0.2, 0.4});
  params.mode = MissionMode::kLine;
  const Plan plan = make_plan(net, params, Vector4d(1.3, 0.85, 0.0, 0.0));
  std::vector<Eigen::Vector2d> dirs;
  for (const auto& seg : plan.traj.segments()) {
    if (seg.kind == SegmentKind::kStraight) dirs.push_back(seg.dir);
  }
  ASSERT_EQ(dirs.size(), 2u);
  EXPECT_NEAR(dirs[0].dot(dirs[1]), -1.0, 1e-9);
}

TEST(SmoothProfile, RestToRestWithBoundedAcceleration) {
  // Long: reaches the cruise speed; duration = L / v + T_ramp with T_ramp = 1.5 v / a.
  const SmoothProfile p(2.0, 0.1, 0.05);
  EXPECT_NEAR(p.duration_s(), 2.0 / 0.1 + 1.5 * 0.1 / 0.05, 1e-12);
  double max_acc = 0;
  for (double t = 0; t <= p.duration_s(); t += 1e-3) max_acc = std::max(max_acc, std::abs(p.at(t).s_ddot));
  EXPECT_NEAR(max_acc, 0.05, 1e-6);
  EXPECT_NEAR(p.at(p.duration_s()).s, 2.0, 1e-12);
  // Short: the ramps meet; the peak speed follows from L = 1.5 v^2 / a.
  const SmoothProfile q(0.03, 0.1, 0.05);
  EXPECT_NEAR(q.peak_speed(), std::sqrt(0.03 * 0.05 / 1.5), 1e-12);
  EXPECT_NEAR(q.at(0.5 * q.duration_s()).s, 0.015, 1e-12);
  // Speed is the derivative of position (central differences).
  for (double t = 0.01; t < q.duration_s(); t += 0.01) {
    EXPECT_NEAR((q.at(t + 1e-6).s - q.at(t - 1e-6).s) / 2e-6, q.at(t).s_dot, 1e-7);
  }
  EXPECT_THROW(SmoothProfile(-1.0, 0.1, 0.1), PlanningError);
  EXPECT_THROW(SmoothProfile(1.0, 0.0, 0.1), PlanningError);
}

TEST(Trajectory, MoveReachesItsGoalAlongTheShortYaw) {
  MotionLimits lim;
  const Segment s = make_move(SegmentKind::kApproach, Vector4d(0, 0, 1, 3.0), Vector4d(2, 1, 1.5, -3.0), lim);
  const Vector4d e = s.end_eta();
  EXPECT_NEAR((e.head<3>() - Eigen::Vector3d(2, 1, 1.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(angle_diff(e[3], -3.0), 0.0, 1e-12);
  EXPECT_NEAR(s.delta[3], 2 * kPi - 6.0, 1e-12);  // through pi, not through 0
}

}  // namespace
}  // namespace netpen::planning
