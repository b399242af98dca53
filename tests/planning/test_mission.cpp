#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>

#include "netpen/core/angles.hpp"
#include "netpen/planning/mission.hpp"

namespace netpen::planning {
namespace {

using S = MissionState;

// A 6 x 6 m net, 1 m stand-off (a 4 x 4 m loop), brisk limits so that a whole mission is ~150 s.
NetBoundary square_net() { return NetBoundary::from_polygon({{0, 0}, {6, 0}, {6, 6}, {0, 6}}, 0.0, 4.0); }

MissionParams fast_params() {
  MissionParams p;
  p.standoff_m = 1.0;
  p.depths_m = {1.0, 2.0};
  p.start_fraction = 0.5;
  p.speed_m_s = 0.5;
  p.max_accel_m_s2 = 0.5;
  p.max_yaw_rate_rad_s = 1.0;
  p.max_yaw_accel_rad_s2 = 1.0;
  p.transit_speed_m_s = 0.5;
  p.vertical_speed_m_s = 0.5;
  p.hold_ramp_s = 1.0;
  p.arrival_timeout_s = 5.0;
  p.localization.resume_after_s = 0.5;
  p.localization.abort_after_lost_s = 5.0;
  p.localization.wait_timeout_s = 10.0;
  p.saturation.abort_after_s = 3.0;
  return p;
}

// The step's context handed to a case's script, which may spoil the inputs.
struct Ctx {
  double t_s = 0;            // since the run began
  S state = S::kIdle;        // state before this step
  double in_state_s = 0;     // time in that state
  int visits = 0;            // how many times that state has been entered
  MissionOutput last;        // previous output
};

struct Case {
  std::string name;
  std::function<void(MissionParams&)> tweak_params = [](MissionParams&) {};
  Vector4d launch = Vector4d(3, 3, 0, 0);
  std::function<void(const Ctx&, MissionInput&)> script = [](const Ctx&, MissionInput&) {};
  std::vector<std::pair<S, S>> expected;  // must appear in this order (other transitions may interleave)
  S final_state = S::kDone;
  std::string final_reason;               // fragment of the last transition's reason
};

NavState nav_at(const Vector4d& eta) {
  NavState n;
  n.valid = true;
  n.p_WB_m = eta.head<3>();
  n.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(eta[3], Eigen::Vector3d::UnitZ()));
  n.covariance = 1e-4 * Eigen::Matrix<double, 12, 12>::Identity();
  return n;
}

struct RunResult {
  std::vector<Transition> transitions;
  S final_state = S::kIdle;
  bool finished = false;
  int rejected = 0;
  double max_pos_step = 0, max_vel_step = 0;
  Vector4d final_eta_d = Vector4d::Zero();
  std::vector<MissionOutput> outputs;
};

RunResult run_case(const Case& c, double max_time_s = 400.0) {
  MissionParams p = fast_params();
  c.tweak_params(p);
  Mission m(square_net(), p);
  RunResult r;
  const Time dt = from_seconds(0.1);
  Vector4d vehicle = c.launch;  // an ideal vehicle: it is where the last reference was
  Ctx ctx;
  Time state_since = 0;
  std::map<S, int> visits;
  visits[S::kIdle] = 1;
  for (Time now = 0; to_seconds(now) < max_time_s; now += dt) {
    MissionInput in;
    in.now = now;
    in.nav = nav_at(vehicle);
    in.last_pose_stamp = now;
    ctx.t_s = to_seconds(now);
    ctx.state = m.state();
    ctx.in_state_s = to_seconds(now - state_since);
    ctx.visits = visits[m.state()];
    c.script(ctx, in);
    const MissionOutput out = m.step(in);
    if (out.transition) {
      state_since = now;
      ++visits[out.transition->to];
      EXPECT_EQ(out.transition->stamp, now);
      EXPECT_FALSE(out.transition->reason.empty());
      EXPECT_NE(out.transition->from, out.transition->to);
    }
    if (out.reference_valid && ctx.last.reference_valid) {
      const Vector4d d = out.reference.eta_d - ctx.last.reference.eta_d;
      r.max_pos_step = std::max(r.max_pos_step, d.head<3>().norm());
      r.max_vel_step = std::max(r.max_vel_step, (out.reference.eta_dot_d - ctx.last.reference.eta_dot_d).norm());
    }
    if (out.reference_valid) vehicle = out.reference.eta_d;
    ctx.last = out;
    r.outputs.push_back(out);
    if (m.finished()) break;
  }
  r.transitions = m.transitions();
  r.final_state = m.state();
  r.finished = m.finished();
  r.rejected = m.rejected_inputs();
  r.final_eta_d = ctx.last.reference.eta_d;
  return r;
}

std::string describe(const std::vector<Transition>& ts) {
  std::string s;
  for (const auto& t : ts) s += std::string(to_string(t.from)) + "->" + to_string(t.to) + " (" + t.reason + ")\n";
  return s;
}

// The state table of docs/mission-fsm.md; every row must be exercised by some case below.
const std::set<std::pair<S, S>>& documented_transitions() {
  static const std::set<std::pair<S, S>> t = {
      {S::kIdle, S::kWaitForLocalization},  {S::kWaitForLocalization, S::kDescend},
      {S::kWaitForLocalization, S::kApproach}, {S::kWaitForLocalization, S::kAbort},
      {S::kDescend, S::kApproach},          {S::kApproach, S::kFollowNet},
      {S::kFollowNet, S::kTurnCorner},      {S::kTurnCorner, S::kFollowNet},
      {S::kFollowNet, S::kChangeLayer},     {S::kTurnCorner, S::kChangeLayer},
      {S::kChangeLayer, S::kFollowNet},     {S::kFollowNet, S::kReturn},
      {S::kFollowNet, S::kSurface},         {S::kReturn, S::kSurface},
      {S::kSurface, S::kDone},
      {S::kDescend, S::kHold},              {S::kApproach, S::kHold},
      {S::kFollowNet, S::kHold},            {S::kTurnCorner, S::kHold},
      {S::kChangeLayer, S::kHold},          {S::kReturn, S::kHold},
      {S::kSurface, S::kHold},
      {S::kHold, S::kDescend},              {S::kHold, S::kApproach},
      {S::kHold, S::kFollowNet},            {S::kHold, S::kTurnCorner},
      {S::kHold, S::kChangeLayer},          {S::kHold, S::kReturn},
      {S::kHold, S::kSurface},              {S::kHold, S::kAbort},
      {S::kFollowNet, S::kAbort},           {S::kApproach, S::kAbort},
      {S::kDescend, S::kAbort},
  };
  return t;
}

// Loses the localizer pose for `duration` seconds, the first time `state` has lasted `after` s.
std::function<void(const Ctx&, MissionInput&)> lose_pose_in(S state, double after, double duration) {
  auto lost_at = std::make_shared<double>(-1.0);
  return [=](const Ctx& c, MissionInput& in) {
    if (*lost_at < 0 && c.state == state && c.in_state_s >= after) *lost_at = c.t_s;
    if (*lost_at >= 0 && c.t_s < *lost_at + duration) in.last_pose_stamp = from_seconds(*lost_at) - from_seconds(0.5);
  };
}

Case make_case(const std::string& name, std::vector<std::pair<S, S>> expected, S final_state = S::kDone,
               const std::string& final_reason = "") {
  Case c;
  c.name = name;
  c.expected = std::move(expected);
  c.final_state = final_state;
  c.final_reason = final_reason;
  return c;
}

std::vector<Case> cases() {
  std::vector<Case> v;
  v.push_back(make_case("nominal two layers, start mid-edge",
                        {{S::kIdle, S::kWaitForLocalization}, {S::kWaitForLocalization, S::kDescend},
                         {S::kDescend, S::kApproach}, {S::kApproach, S::kFollowNet},
                         {S::kFollowNet, S::kTurnCorner}, {S::kTurnCorner, S::kFollowNet},
                         {S::kFollowNet, S::kChangeLayer}, {S::kChangeLayer, S::kFollowNet},
                         {S::kFollowNet, S::kReturn}, {S::kReturn, S::kSurface}, {S::kSurface, S::kDone}},
                        S::kDone, "trajectory complete"));
  {
    Case c = make_case("start at a corner: turn before changing layer",
                       {{S::kTurnCorner, S::kChangeLayer}, {S::kChangeLayer, S::kFollowNet}});
    c.tweak_params = [](MissionParams& p) { p.start_fraction = 0.0; };
    v.push_back(c);
  }
  {
    Case c = make_case("no return, launch already at depth",
                       {{S::kWaitForLocalization, S::kApproach}, {S::kFollowNet, S::kSurface}, {S::kSurface, S::kDone}});
    c.tweak_params = [](MissionParams& p) { p.return_to_launch = false; };
    c.launch = Vector4d(3, 3, 1.0, 0.0);
    v.push_back(c);
  }
  {
    Case c = make_case("manual start", {{S::kIdle, S::kWaitForLocalization}, {S::kSurface, S::kDone}});
    c.tweak_params = [](MissionParams& p) { p.auto_start = false; };
    c.script = [](const Ctx& x, MissionInput& in) {
      in.start_requested = x.t_s >= 2.0;
      if (x.t_s < 2.0) {
        EXPECT_EQ(x.state, S::kIdle);
      }
    };
    v.push_back(c);
  }
  // Hold with resume from every active state.
  for (S s : {S::kDescend, S::kApproach, S::kFollowNet, S::kTurnCorner, S::kChangeLayer, S::kReturn, S::kSurface}) {
    Case c = make_case(std::string("hold and resume in ") + to_string(s), {{s, S::kHold}, {S::kHold, s}});
    c.script = lose_pose_in(s, 0.3, 2.0);
    v.push_back(c);
  }
  {
    Case c = make_case("hold on covariance, resume below the hysteresis level",
                       {{S::kFollowNet, S::kHold}, {S::kHold, S::kFollowNet}});
    c.script = [](const Ctx& x, MissionInput& in) {
      if (x.t_s > 20 && x.t_s < 24) in.position_cov_trace_m2 = 0.1;    // > max 0.05
      if (x.t_s >= 24 && x.t_s < 26) {
        in.position_cov_trace_m2 = 0.03;  // < max but > resume 0.02: still holding
        if (x.t_s > 24.5) {
          EXPECT_EQ(x.state, S::kHold);
        }
      }
    };
    v.push_back(c);
  }
  {
    // The stack's IMU watchdog: sensors_ok false holds with its reason, and the plan resumes after.
    Case c = make_case("navigation sensors silent: hold, resume", {{S::kFollowNet, S::kHold}, {S::kHold, S::kFollowNet}});
    c.script = [](const Ctx& x, MissionInput& in) {
      if (x.t_s > 20 && x.t_s < 22) {
        in.sensors_ok = false;
        in.sensors_problem = "IMU silent for 0.3 s";
      }
      if (x.t_s > 21.5 && x.t_s < 22) {
        EXPECT_EQ(x.state, S::kHold);
      }
    };
    v.push_back(c);
  }
  {
    Case c = make_case("NaN estimate is rejected and holds", {{S::kFollowNet, S::kHold}, {S::kHold, S::kFollowNet}});
    c.script = [](const Ctx& x, MissionInput& in) {
      if (x.t_s > 20 && x.t_s < 21) in.nav.p_WB_m.x() = std::nan("");
    };
    v.push_back(c);
  }
  {
    Case c = make_case("abort: localization lost too long", {{S::kFollowNet, S::kHold}, {S::kHold, S::kAbort}},
                       S::kAbort, "localization lost for");
    c.script = lose_pose_in(S::kFollowNet, 1.0, 1e9);
    v.push_back(c);
  }
  {
    Case c = make_case("abort: geofence breach of the estimate", {{S::kFollowNet, S::kAbort}}, S::kAbort,
                       "too close to the net");
    c.script = [](const Ctx& x, MissionInput& in) {
      if (x.state == S::kFollowNet && x.in_state_s > 1.0) {
        in.nav.p_WB_m.head<2>() += 0.8 * x.last.segment.net_normal_W;  // 0.2 m from the net < 0.3 m
      }
    };
    v.push_back(c);
  }
  {
    Case c = make_case("abort: estimate below max depth", {{S::kDescend, S::kAbort}}, S::kAbort, "too deep");
    c.script = [](const Ctx& x, MissionInput& in) {
      if (x.state == S::kDescend) in.nav.p_WB_m.z() = 4.5;
    };
    v.push_back(c);
  }
  {
    Case c = make_case("abort: thrusters saturated too long", {{S::kFollowNet, S::kAbort}}, S::kAbort,
                       "thrusters saturated");
    c.script = [](const Ctx& x, MissionInput& in) {
      if (x.t_s > 20) in.thruster_saturation_fraction = 0.9;
    };
    v.push_back(c);
  }
  {
    Case c = make_case("a short saturation burst does not abort", {{S::kSurface, S::kDone}});
    c.script = [](const Ctx& x, MissionInput& in) {
      if (x.t_s > 20 && x.t_s < 22.5) in.thruster_saturation_fraction = 1.0;
      if (x.t_s > 30 && x.t_s < 31) in.thruster_saturation_fraction = std::nan("");
    };
    v.push_back(c);
  }
  {
    Case c = make_case("abort: never arrives at the approach goal", {{S::kApproach, S::kAbort}}, S::kAbort,
                       "not arrived");
    c.script = [](const Ctx& x, MissionInput& in) {
      if (x.state == S::kApproach) in.nav = nav_at(Vector4d(3, 3, 1, 0));  // stuck where it descended
    };
    v.push_back(c);
  }
  {
    Case c = make_case("abort: localization never available", {{S::kWaitForLocalization, S::kAbort}}, S::kAbort,
                       "not available");
    c.script = [](const Ctx&, MissionInput& in) { in.last_pose_stamp = -1; };
    v.push_back(c);
  }
  {
    Case c = make_case("abort: the plan from the launch point breaches the geofence",
                       {{S::kWaitForLocalization, S::kAbort}}, S::kAbort, "breaches the geofence");
    c.launch = Vector4d(0.1, 3, 0, 0);
    v.push_back(c);
  }
  return v;
}

TEST(Mission, TableDrivenTransitions) {
  std::set<std::pair<S, S>> seen;
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const RunResult r = run_case(c);
    for (const auto& t : r.transitions) {
      seen.insert({t.from, t.to});
      EXPECT_TRUE(documented_transitions().count({t.from, t.to}))
          << "undocumented transition " << to_string(t.from) << "->" << to_string(t.to);
    }
    // Expected transitions, in order.
    std::size_t k = 0;
    for (const auto& t : r.transitions) {
      if (k < c.expected.size() && t.from == c.expected[k].first && t.to == c.expected[k].second) ++k;
    }
    EXPECT_EQ(k, c.expected.size()) << describe(r.transitions);
    EXPECT_EQ(r.final_state, c.final_state) << describe(r.transitions);
    EXPECT_TRUE(r.finished);
    if (!c.final_reason.empty()) {
      ASSERT_FALSE(r.transitions.empty());
      EXPECT_NE(r.transitions.back().reason.find(c.final_reason), std::string::npos) << describe(r.transitions);
    }
    // The reference never jumps: at most max speed * dt in position, bounded change in rate.
    EXPECT_LE(r.max_pos_step, 0.5 * 0.1 * 1.0001 + 1e-9) << describe(r.transitions);
    EXPECT_LE(r.max_vel_step, 0.2) << describe(r.transitions);
    if (c.final_state == S::kAbort && r.outputs.back().reference_valid) {
      EXPECT_NEAR(r.final_eta_d[2], 0.0, 1e-9);  // aborted missions end at the surface
    }
  }
  for (const auto& t : documented_transitions()) {
    EXPECT_TRUE(seen.count(t)) << "no case exercises " << to_string(t.first) << "->" << to_string(t.second);
  }
}

TEST(Mission, HoldStationKeepsAtTheBrakedReference) {
  Case c;
  c.name = "hold";
  c.script = lose_pose_in(S::kFollowNet, 2.0, 4.0);
  const RunResult r = run_case(c);
  // Find the Hold interval and check the reference after the 1 s brake ramp is at rest.
  std::optional<Vector4d> held;
  int at_rest = 0;
  double hold_start = -1;
  for (std::size_t i = 0; i < r.outputs.size(); ++i) {
    const MissionOutput& o = r.outputs[i];
    if (o.transition && o.transition->to == S::kHold) hold_start = to_seconds(o.reference.stamp);
    if (o.state != S::kHold || hold_start < 0 || to_seconds(o.reference.stamp) < hold_start + 1.0) continue;
    EXPECT_LT(o.reference.eta_dot_d.norm(), 1e-12);
    EXPECT_LT(o.reference.eta_ddot_d.norm(), 1e-12);
    if (!held) held = o.reference.eta_d;
    EXPECT_LT((o.reference.eta_d - *held).norm(), 1e-12);
    ++at_rest;
  }
  EXPECT_GT(at_rest, 20);
  EXPECT_EQ(r.final_state, S::kDone);
}

// Blind hold: in Hold, once the position covariance grows past blind_hold_position_cov_trace_m2,
// the output tells the stack to command no horizontal force; it never does so outside Hold/Abort,
// and a threshold of 0 turns it off.
TEST(Mission, BlindHoldOnlyInHoldAndOnlyAboveTheCovarianceThreshold) {
  auto run_blind = [](double blind_threshold) {
    Case c;
    c.name = "blind";
    c.tweak_params = [=](MissionParams& p) { p.localization.blind_hold_position_cov_trace_m2 = blind_threshold; };
    auto lose = lose_pose_in(S::kFollowNet, 2.0, 4.0);
    c.script = [=](const Ctx& ctx, MissionInput& in) {
      lose(ctx, in);
      // Dead reckoning without a pose: the covariance grows with the time since the pose was lost.
      const double age = to_seconds(in.now - in.last_pose_stamp);
      in.position_cov_trace_m2 = age > 0.6 ? 0.001 * age * age : 3e-4;
      // In FollowNet the covariance is high but below the Hold threshold: no blind hold there.
      if (ctx.state == S::kFollowNet && ctx.in_state_s > 0.5 && ctx.in_state_s < 1.5) in.position_cov_trace_m2 = 0.01;
    };
    return run_case(c);
  };
  const RunResult r = run_blind(0.003);
  int blind_steps = 0, blind_outside_hold = 0, seeing_above_threshold_in_hold = 0;
  for (const MissionOutput& o : r.outputs) {
    if (!o.horizontal_control) {
      ++blind_steps;
      if (o.state != S::kHold && o.state != S::kAbort) ++blind_outside_hold;
      EXPECT_GE(o.position_cov_trace_m2, 0.5 * 0.003);  // left below half the threshold (hysteresis)
    } else if (o.state == S::kHold && o.position_cov_trace_m2 > 0.003) {
      ++seeing_above_threshold_in_hold;
    }
  }
  EXPECT_GT(blind_steps, 20) << describe(r.transitions);
  EXPECT_EQ(blind_outside_hold, 0);
  EXPECT_EQ(seeing_above_threshold_in_hold, 0);
  EXPECT_EQ(r.final_state, S::kDone) << describe(r.transitions);
  const RunResult off = run_blind(0.0);
  for (const MissionOutput& o : off.outputs) EXPECT_TRUE(o.horizontal_control);
}

TEST(Mission, TankWallGeofence) {
  MissionParams p = fast_params();
  const TankSpec tank{6.2, 6.2, 5.0};
  Mission m(square_net(), p, tank);
  EXPECT_NEAR(m.geofence().wall_distance_m({0.5, 3.0}), 0.5, 1e-12);
  EXPECT_NEAR(m.geofence().wall_distance_m({3.0, 6.0}), 0.2, 1e-12);
  const GeofenceStatus s = m.geofence().check({3.0, 6.05, 1.0});  // outside the net too
  EXPECT_FALSE(s.ok);
  EXPECT_NEAR(s.net_distance_m, -0.05, 1e-12);
  // A net bigger than the tank: the net distance is fine, the wall is not.
  Mission big(NetBoundary::from_polygon({{-1, -1}, {8, -1}, {8, 8}, {-1, 8}}, 0.0, 4.0), p, tank);
  const GeofenceStatus w = big.geofence().check({0.1, 3.0, 1.0});
  EXPECT_FALSE(w.ok);
  EXPECT_NE(w.violation.find("tank wall"), std::string::npos);
  EXPECT_TRUE(big.geofence().geofence_ok({3.0, 3.0, 1.0}));
}

TEST(Mission, ConstructorRejectsUnusableParams) {
  MissionParams p = fast_params();
  p.standoff_m = 0.2;  // below the geofence's 0.3 m
  EXPECT_THROW(Mission(square_net(), p), PlanningError);
  p = fast_params();
  p.depths_m = {5.0};  // below the net
  EXPECT_THROW(Mission(square_net(), p), PlanningError);
  p = fast_params();
  p.standoff_m = 3.5;  // beyond the inradius (3 m)
  EXPECT_THROW(Mission(square_net(), p), PlanningError);
}

}  // namespace
}  // namespace netpen::planning
