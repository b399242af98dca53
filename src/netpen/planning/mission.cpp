#include "netpen/planning/mission.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "netpen/core/angles.hpp"

namespace netpen::planning {
namespace {

std::string fmt(double v, int precision = 3) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(precision);
  os << v;
  return os.str();
}

bool nav_finite(const NavState& nav) {
  return nav.p_WB_m.allFinite() && nav.q_WB.coeffs().allFinite() && nav.v_B_m_s.allFinite() &&
         nav.w_B_rad_s.allFinite() && nav.q_WB.norm() > 0.5;
}

}  // namespace

const char* to_string(MissionState s) {
  switch (s) {
    case MissionState::kIdle: return "Idle";
    case MissionState::kWaitForLocalization: return "WaitForLocalization";
    case MissionState::kDescend: return "Descend";
    case MissionState::kApproach: return "Approach";
    case MissionState::kFollowNet: return "FollowNet";
    case MissionState::kTurnCorner: return "TurnCorner";
    case MissionState::kChangeLayer: return "ChangeLayer";
    case MissionState::kHold: return "Hold";
    case MissionState::kReturn: return "Return";
    case MissionState::kSurface: return "Surface";
    case MissionState::kDone: return "Done";
    case MissionState::kAbort: return "Abort";
  }
  return "?";
}

Mission::Mission(NetBoundary net, MissionParams params, std::optional<TankSpec> tank)
    : net_(std::move(net)), params_(std::move(params)), fence_(net_, params_.geofence, tank) {
  validate_mission_params(params_, net_);
  OffsetOptions o;
  o.reflex_join = params_.reflex_join;
  path_ = offset_inward(net_, params_.standoff_m, o);
}

bool Mission::finished() const {
  if (state_ == MissionState::kDone) return true;
  if (state_ != MissionState::kAbort) return false;
  if (!traj_) return true;
  return abort_traj_ && abort_tau_s_ >= abort_traj_->duration_s();
}

MissionState Mission::state_for(const SegmentInfo& info) const {
  switch (info.kind) {
    case SegmentKind::kDescend: return MissionState::kDescend;
    case SegmentKind::kApproach: return MissionState::kApproach;
    case SegmentKind::kStraight:
    case SegmentKind::kArc: return MissionState::kFollowNet;
    case SegmentKind::kTurn: return MissionState::kTurnCorner;
    case SegmentKind::kChangeLayer: return MissionState::kChangeLayer;
    case SegmentKind::kReturn: return MissionState::kReturn;
    case SegmentKind::kSurface: return MissionState::kSurface;
    case SegmentKind::kHold: return MissionState::kHold;
  }
  return MissionState::kHold;
}

void Mission::transition(MissionState to, const std::string& reason, Time now, std::optional<Transition>& out) {
  Transition t{state_, to, reason, now};
  log_.push_back(t);
  out = t;
  state_ = to;
  state_since_ = now;
}

double Mission::rate_at(Time now, double* rate_dot) const {
  const double T = params_.hold_ramp_s;
  const double u = to_seconds(now - rho_ramp_start_) / T;
  if (rate_dot) *rate_dot = (rho_to_ - rho_from_) * smoothstep_deriv(u) / T;
  return rho_from_ + (rho_to_ - rho_from_) * smoothstep(u);
}

void Mission::set_rate_target(double target, Time now) {
  if (target == rho_to_) return;
  rho_from_ = rate_at(now, nullptr);
  rho_to_ = target;
  rho_ramp_start_ = now;
}

Mission::Health Mission::assess(const MissionInput& in) {
  Health h;
  const auto& L = params_.localization;
  h.nav_usable = in.nav.valid && nav_finite(in.nav);
  if (in.nav.valid && !h.nav_usable) ++rejected_inputs_;
  double cov = in.position_cov_trace_m2;
  if (std::isnan(cov)) cov = position_covariance_trace(in.nav);
  if (!std::isfinite(cov)) {
    ++rejected_inputs_;
    cov = std::numeric_limits<double>::infinity();
  }
  cov_ = cov;
  sensors_ok_ = in.sensors_ok;
  const double age = in.last_pose_stamp < 0 ? std::numeric_limits<double>::infinity()
                                            : to_seconds(in.now - in.last_pose_stamp);
  h.loc_bad = !h.nav_usable || !in.sensors_ok || age > L.max_pose_age_s || cov > L.max_position_cov_trace_m2;
  h.loc_good = h.nav_usable && in.sensors_ok && age <= L.max_pose_age_s && cov <= L.resume_position_cov_trace_m2;
  if (h.loc_bad) {
    if (!loc_lost_since_) loc_lost_since_ = in.now;
  } else {
    loc_lost_since_.reset();
  }
  if (h.loc_good) {
    if (!loc_good_since_) loc_good_since_ = in.now;
  } else {
    loc_good_since_.reset();
  }
  std::ostringstream why;
  if (!h.nav_usable) {
    why << "navigation estimate invalid";
  } else if (!in.sensors_ok) {
    why << (in.sensors_problem.empty() ? std::string("navigation sensors silent") : in.sensors_problem);
  } else if (age > L.max_pose_age_s) {
    why << "no localizer pose for " << (std::isfinite(age) ? fmt(age) + " s" : std::string("ever")) << " (> max_pose_age_s "
        << L.max_pose_age_s << ")";
  } else if (cov > L.max_position_cov_trace_m2) {
    why << "position covariance trace " << fmt(cov, 4) << " m^2 > max_position_cov_trace_m2 "
        << L.max_position_cov_trace_m2;
  }
  loss_reason_ = why.str();
  return h;
}

void Mission::begin_abort(const std::string& reason, Time now, std::optional<Transition>& out) {
  transition(MissionState::kAbort, reason, now, out);
  set_rate_target(0.0, now);  // brake along the plan, then ascend in place
  waiting_since_.reset();
}

MissionOutput Mission::output(Time now, const std::optional<Transition>& tr) {
  MissionOutput o;
  o.state = state_;
  o.transition = tr;
  o.reference.stamp = now;
  if (abort_traj_) {
    o.reference = abort_traj_->sample_at(abort_tau_s_);
    o.segment = abort_traj_->info_at(abort_tau_s_);
    o.reference_valid = true;
  } else if (traj_) {
    const Reference r = traj_->sample_at(tau_s_);
    double rho_dot = 0.0;
    const double rho = rate_at(now, &rho_dot);
    o.reference.eta_d = r.eta_d;
    o.reference.eta_dot_d = r.eta_dot_d * rho;
    o.reference.eta_ddot_d = r.eta_ddot_d * rho * rho + r.eta_dot_d * rho_dot;
    o.segment = traj_->info_at(tau_s_);
    o.reference_valid = true;
  } else {
    o.reference.eta_d = last_eta_d_;
    o.reference_valid = false;
  }
  o.reference.stamp = now;
  o.position_cov_trace_m2 = cov_;
  // Blind hold, with hysteresis: entered above the threshold or while the navigation sensors are
  // silent (no IMU: no rate, no acceleration, the velocity is a guess), left below half of it with
  // the sensors back (or outside Hold / Abort), so that a covariance hovering at the level does not
  // toggle the horizontal axes.
  const double blind = params_.localization.blind_hold_position_cov_trace_m2;
  const bool holding = state_ == MissionState::kHold || state_ == MissionState::kAbort;
  if (!(blind > 0.0) || !holding) {
    blind_ = false;
  } else if (cov_ > blind || !sensors_ok_) {
    blind_ = true;
  } else if (cov_ < 0.5 * blind) {
    blind_ = false;
  }
  o.horizontal_control = !blind_;
  return o;
}

MissionOutput Mission::step(const MissionInput& in) {
  std::optional<Transition> tr;
  const Time now = in.now;
  if (!started_) {
    started_ = true;
    last_step_ = now;
    state_since_ = now;
    rho_ramp_start_ = now;
  }
  const Time prev = last_step_;
  const double dt = std::max(0.0, to_seconds(now - prev));
  last_step_ = std::max(prev, now);
  const Health h = assess(in);
  if (h.nav_usable && !traj_) last_eta_d_ = in.nav.eta();

  // Saturation bookkeeping runs in every state so that its timer is honest.
  double sat = in.thruster_saturation_fraction;
  if (!std::isfinite(sat)) {
    ++rejected_inputs_;
    sat = 0.0;
  }
  if (sat > params_.saturation.threshold_fraction) {
    if (!saturated_since_) saturated_since_ = now;
  } else {
    saturated_since_.reset();
  }

  switch (state_) {
    case MissionState::kIdle:
      if (params_.auto_start || in.start_requested) {
        transition(MissionState::kWaitForLocalization, params_.auto_start ? "auto_start" : "start requested", now, tr);
      }
      return output(now, tr);

    case MissionState::kWaitForLocalization: {
      const auto& L = params_.localization;
      if (h.loc_good && loc_good_since_ && to_seconds(now - *loc_good_since_) >= L.resume_after_s) {
        try {
          traj_ = plan_inspection(net_, path_, params_, in.nav.eta(), now);
        } catch (const PlanningError& e) {
          begin_abort(std::string("planning failed: ") + e.what(), now, tr);
          return output(now, tr);
        }
        tau_s_ = 0.0;
        rho_from_ = rho_to_ = 1.0;
        rho_ramp_start_ = now;
        if (auto breach = find_geofence_breach(*traj_, fence_)) {
          rho_from_ = rho_to_ = 0.0;  // at rest at the launch pose
          traj_.reset();
          begin_abort(*breach, now, tr);
          return output(now, tr);
        }
        const Vector4d e = in.nav.eta();
        transition(state_for(traj_->info_at(0.0)),
                   "localization good for " + fmt(to_seconds(now - *loc_good_since_)) + " s; planned " +
                       std::to_string(traj_->segments().size()) + " segments, " + fmt(traj_->duration_s(), 1) +
                       " s, from the estimate (" + fmt(e[0]) + ", " + fmt(e[1]) + ", " + fmt(e[2]) + ", yaw " +
                       fmt(e[3]) + ")",
                   now, tr);
      } else if (to_seconds(now - state_since_) > L.wait_timeout_s) {
        begin_abort("localization not available within wait_timeout_s " + fmt(L.wait_timeout_s, 1) + " s (" +
                        loss_reason_ + ")",
                    now, tr);
      }
      return output(now, tr);
    }

    case MissionState::kDone:
      return output(now, tr);

    case MissionState::kAbort: {
      if (!traj_) return output(now, tr);
      if (!abort_traj_) {
        double rho_prev = rate_at(prev, nullptr), rho_now = rate_at(now, nullptr);
        tau_s_ = std::min(traj_->duration_s(), tau_s_ + 0.5 * (rho_prev + rho_now) * dt);
        if (to_seconds(now - rho_ramp_start_) >= params_.hold_ramp_s) {
          const Vector4d e = traj_->sample_at(tau_s_).eta_d;
          Trajectory up(now);
          up.append(make_move(SegmentKind::kSurface, e, Vector4d(e[0], e[1], params_.surface_depth_m, e[3]),
                              MotionLimits::from(params_)));
          if (up.empty()) {  // already at the surface: a zero-length hold keeps the output defined
            Segment s = make_move(SegmentKind::kSurface, e, e, MotionLimits::from(params_));
            s.profile = SmoothProfile(1e-3, 1.0, 1.0);
            s.shape = Segment::Shape::kMove;
            up.append(s);
          }
          abort_traj_ = up;
          abort_tau_s_ = 0.0;
        }
      } else {
        abort_tau_s_ = std::min(abort_traj_->duration_s(), abort_tau_s_ + dt);
      }
      return output(now, tr);
    }

    default:
      break;
  }

  // ---- active states (Descend ... Surface, Hold) ----
  const auto& L = params_.localization;
  if (h.nav_usable) {
    const GeofenceStatus g = fence_.check(in.nav.p_WB_m);
    if (!g.ok) {
      begin_abort("geofence breach by the estimate: " + g.violation, now, tr);
      return output(now, tr);
    }
  }
  if (saturated_since_ && to_seconds(now - *saturated_since_) > params_.saturation.abort_after_s) {
    begin_abort("thrusters saturated (fraction " + fmt(sat) + " > " + fmt(params_.saturation.threshold_fraction) +
                    ") for " + fmt(to_seconds(now - *saturated_since_), 1) + " s > abort_after_s " +
                    fmt(params_.saturation.abort_after_s, 1),
                now, tr);
    return output(now, tr);
  }
  if (loc_lost_since_ && to_seconds(now - *loc_lost_since_) > L.abort_after_lost_s) {
    begin_abort("localization lost for " + fmt(to_seconds(now - *loc_lost_since_), 1) + " s > abort_after_lost_s " +
                    fmt(L.abort_after_lost_s, 1) + " (" + loss_reason_ + ")",
                now, tr);
    return output(now, tr);
  }
  if (waiting_since_ && to_seconds(now - *waiting_since_) > params_.arrival_timeout_s) {
    begin_abort("not arrived at the end of segment " + std::to_string(traj_->segment_index_at(tau_s_)) + " (" +
                    to_string(traj_->info_at(tau_s_).kind) + ") within arrival_timeout_s " +
                    fmt(params_.arrival_timeout_s, 1),
                now, tr);
    return output(now, tr);
  }

  // Advance the mission clock at the (ramped) rate, waiting at waypoints for arrival.
  const double rho_prev = rate_at(prev, nullptr), rho_now = rate_at(now, nullptr);
  double tau_new = tau_s_ + 0.5 * (rho_prev + rho_now) * dt;
  const int seg_index = traj_->segment_index_at(tau_s_);
  const Segment& seg = traj_->segments()[static_cast<std::size_t>(seg_index)];
  std::string arrival_note;
  if (seg.requires_arrival && tau_new > seg.t1_s()) {
    const Vector4d goal = seg.end_eta();
    bool arrived = false;
    if (h.nav_usable) {
      const Vector4d e = in.nav.eta();
      const double dp = (e.head<3>() - goal.head<3>()).norm();
      const double dpsi = std::abs(angle_diff(e[3], goal[3]));
      arrived = dp <= params_.arrival_position_tolerance_m && dpsi <= params_.arrival_yaw_tolerance_rad;
      arrival_note = "; arrived within " + fmt(dp) + " m, " + fmt(dpsi) + " rad";
    }
    if (!arrived) {
      tau_new = seg.t1_s();
      if (!waiting_since_ && state_ != MissionState::kHold) waiting_since_ = now;
    } else {
      waiting_since_.reset();
    }
  }
  tau_s_ = std::min(traj_->duration_s(), tau_new);

  if (state_ == MissionState::kHold) {
    if (h.loc_good && loc_good_since_ && to_seconds(now - *loc_good_since_) >= L.resume_after_s) {
      set_rate_target(1.0, now);
      transition(state_for(traj_->info_at(tau_s_)),
                 "localization back for " + fmt(to_seconds(now - *loc_good_since_)) + " s; resuming", now, tr);
    }
    return output(now, tr);
  }
  if (h.loc_bad) {
    set_rate_target(0.0, now);
    waiting_since_.reset();
    transition(MissionState::kHold, "localization lost: " + loss_reason_, now, tr);
    return output(now, tr);
  }
  if (tau_s_ >= traj_->duration_s()) {
    transition(MissionState::kDone, "trajectory complete at the surface", now, tr);
    return output(now, tr);
  }
  const int new_index = traj_->segment_index_at(tau_s_);
  const MissionState next = state_for(traj_->info_at(tau_s_));
  if (next != state_) {
    const SegmentInfo info = traj_->info_at(tau_s_);
    std::string why = "segment " + std::to_string(seg_index) + " (" + to_string(seg.kind) + ") complete" + arrival_note +
                      "; segment " + std::to_string(new_index) + " (" + to_string(info.kind) + ")";
    if (info.layer >= 0) why += " layer " + std::to_string(info.layer);
    if (info.lap >= 0) why += " lap " + std::to_string(info.lap);
    if (info.net_edge >= 0) why += " net edge " + std::to_string(info.net_edge);
    transition(next, why, now, tr);
  }
  return output(now, tr);
}

}  // namespace netpen::planning
