#include "netpen/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "netpen/core/angles.hpp"

namespace netpen::planning {
namespace {

// Yaw differences below this (0.006 deg) are Clipper's micrometre rounding between a line's normal
// and the next arc's tangent point, not corners: they are absorbed into the next segment's yaw
// instead of becoming millisecond-long turns.
constexpr double kYawEps = 1e-4;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
Eigen::Vector2d left_of(const Eigen::Vector2d& d) { return {-d.y(), d.x()}; }
double heading(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }

// A horizontal piece of the net-following path, in travel order.
struct Piece {
  bool is_arc = false;
  bool is_fillet = false;  // a blended corner (reported as a turn)
  Eigen::Vector2d start = Eigen::Vector2d::Zero(), end = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // lines: toward the net
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0, angle0 = 0.0, sign = 1.0, length = 0.0;
  double facing = -1.0;  // arcs: +1 net away from centre, -1 net toward centre
  int net_edge = -1;     // scenario numbering

  Eigen::Vector2d dir() const { return (end - start).normalized(); }
  double start_yaw() const { return is_arc ? angle0 + (facing > 0 ? 0.0 : kPi) : heading(normal); }
  double end_yaw() const {
    return is_arc ? angle0 + sign * length / radius + (facing > 0 ? 0.0 : kPi) : heading(normal);
  }
  double line_length() const { return (end - start).norm(); }
};

Piece piece_from(const PathPrimitive& p, const NetBoundary& net, bool reverse) {
  Piece q;
  if (p.kind == PathPrimitive::Kind::kLine) {
    q.start = reverse ? p.end_m : p.start_m;
    q.end = reverse ? p.start_m : p.end_m;
    q.normal = p.net_normal_at(0.0);
    q.net_edge = p.net_edge >= 0 ? net.source_edge(static_cast<std::size_t>(p.net_edge)) : -1;
    q.length = q.line_length();
  } else {
    q.is_arc = true;
    q.centre = p.centre_m;
    q.radius = p.radius_m;
    q.length = p.length_m();
    q.angle0 = reverse ? p.start_angle_rad + p.sweep_rad : p.start_angle_rad;
    q.sign = (reverse ? -1.0 : 1.0) * (p.sweep_rad >= 0 ? 1.0 : -1.0);
    q.facing = -1.0;
    q.start = q.centre + q.radius * Eigen::Vector2d(std::cos(q.angle0), std::sin(q.angle0));
    const double a1 = q.angle0 + q.sign * q.length / q.radius;
    q.end = q.centre + q.radius * Eigen::Vector2d(std::cos(a1), std::sin(a1));
  }
  return q;
}

// Replaces each sharp line-line corner of the closed loop by a tangent fillet arc.
std::vector<Piece> add_fillets(const std::vector<Piece>& loop, double radius, double standoff) {
  const std::size_t n = loop.size();
  std::vector<Piece> lines = loop;
  std::vector<double> budget_start(n), budget_end(n);
  for (std::size_t i = 0; i < n; ++i) budget_start[i] = budget_end[i] = 0.5 * loop[i].length;
  std::vector<std::optional<Piece>> fillet_after(n);
  for (std::size_t i = 0; i < n; ++i) {
    Piece& a = lines[i];
    Piece& b = lines[(i + 1) % n];
    if (a.is_arc || b.is_arc) continue;
    const Eigen::Vector2d da = a.dir(), db = b.dir();
    const double phi = std::atan2(cross2(da, db), da.dot(db));
    if (std::abs(phi) < 1e-6) continue;
    const double turn_sign = phi > 0 ? 1.0 : -1.0;
    // Turning toward the net (a concave corner seen from the path): a fillet larger than the
    // stand-off would cut closer to the net corner than the stand-off.
    const bool toward_net = (cross2(da, a.normal) > 0) == (phi > 0);
    double r = toward_net ? std::min(radius, standoff) : radius;
    const double t = std::tan(0.5 * std::abs(phi));
    double tl = std::min({r * t, budget_end[i], budget_start[(i + 1) % n]});
    r = tl / t;
    if (tl <= 1e-9) continue;
    a.end = a.end - da * tl;
    b.start = b.start + db * tl;
    a.length = a.line_length();
    b.length = b.line_length();
    Piece f;
    f.is_arc = true;
    f.is_fillet = true;
    f.radius = r;
    f.centre = a.end + r * turn_sign * left_of(da);
    f.angle0 = heading(a.end - f.centre);
    f.sign = turn_sign;
    f.length = r * std::abs(phi);
    f.facing = toward_net ? -1.0 : 1.0;
    f.start = a.end;
    f.end = b.start;
    f.net_edge = -1;
    fillet_after[i] = f;
  }
  std::vector<Piece> out;
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(lines[i]);
    if (fillet_after[i]) out.push_back(*fillet_after[i]);
  }
  return out;
}

// Appends net-following pieces at depth z, inserting an in-place turn wherever the facing yaw
// changes between pieces.
class PieceEmitter {
 public:
  PieceEmitter(Trajectory& traj, const MotionLimits& lim) : traj_(traj), lim_(lim) {}
  double along_track_m = 0.0;

  void turn_to(double yaw, SegmentKind kind, int layer, int lap) {
    const Vector4d e = traj_.end_eta();
    const double d = angle_diff(yaw, e[3]);
    if (std::abs(d) <= kYawEps) return;
    Segment s;
    s.kind = kind;
    s.shape = Segment::Shape::kRotate;
    s.eta0 = e;
    s.sign = d >= 0 ? 1.0 : -1.0;
    s.profile = SmoothProfile(std::abs(d), lim_.yaw_rate_rad_s, lim_.yaw_accel_rad_s2);
    s.layer = layer;
    s.lap = lap;
    s.along_track0_m = along_track_m;
    traj_.append(s);
  }

  void emit(const Piece& p, int layer, int lap) {
    if (p.length <= 1e-9) return;
    turn_to(p.start_yaw(), SegmentKind::kTurn, layer, lap);
    const Vector4d e = traj_.end_eta();
    Segment s;
    // Start from the current yaw: equal to the piece's facing yaw up to kYawEps.
    s.eta0 = Vector4d(p.start.x(), p.start.y(), e[2], e[3]);
    s.yaw_offset = angle_diff(e[3], p.start_yaw());
    s.layer = layer;
    s.lap = lap;
    s.net_edge = p.net_edge;
    s.along_track0_m = along_track_m;
    if (p.is_arc) {
      s.kind = p.is_fillet ? SegmentKind::kTurn : SegmentKind::kArc;
      s.shape = Segment::Shape::kArc;
      s.centre = p.centre;
      s.radius = p.radius;
      s.angle0 = p.angle0;
      s.sign = p.sign;
      s.facing = p.facing;
      s.profile = SmoothProfile(p.length, std::min(lim_.speed_m_s, lim_.yaw_rate_rad_s * p.radius),
                                std::min(lim_.accel_m_s2, lim_.yaw_accel_rad_s2 * p.radius));
    } else {
      s.kind = SegmentKind::kStraight;
      s.shape = Segment::Shape::kLine;
      s.dir = p.dir();
      s.profile = SmoothProfile(p.length, lim_.speed_m_s, lim_.accel_m_s2);
    }
    traj_.append(s);
    along_track_m += p.length;
  }

 private:
  Trajectory& traj_;
  const MotionLimits& lim_;
};

Piece cut_line(const Piece& p, double f0, double f1) {
  Piece q = p;
  const Eigen::Vector2d a = p.start, d = p.end - p.start;
  q.start = a + f0 * d;
  q.end = a + f1 * d;
  q.length = q.line_length();
  return q;
}

Piece reversed(const Piece& p) {
  Piece q = p;
  std::swap(q.start, q.end);
  return q;  // lines only
}

}  // namespace

const char* to_string(SegmentKind kind) {
  switch (kind) {
    case SegmentKind::kDescend: return "descend";
    case SegmentKind::kApproach: return "approach";
    case SegmentKind::kStraight: return "straight";
    case SegmentKind::kArc: return "arc";
    case SegmentKind::kTurn: return "turn";
    case SegmentKind::kChangeLayer: return "change_layer";
    case SegmentKind::kReturn: return "return";
    case SegmentKind::kSurface: return "surface";
    case SegmentKind::kHold: return "hold";
  }
  return "?";
}

Reference Segment::sample(double t_s) const {
  const ProfileSample ps = profile.at(std::clamp(t_s - t0_s, 0.0, profile.duration_s()));
  Reference r;
  switch (shape) {
    case Shape::kMove:
      r.eta_d = eta0 + delta * ps.s;
      r.eta_dot_d = delta * ps.s_dot;
      r.eta_ddot_d = delta * ps.s_ddot;
      break;
    case Shape::kLine:
      r.eta_d << eta0.head<2>() + dir * ps.s, eta0[2], eta0[3];
      r.eta_dot_d << dir * ps.s_dot, 0.0, 0.0;
      r.eta_ddot_d << dir * ps.s_ddot, 0.0, 0.0;
      break;
    case Shape::kArc: {
      const double th = angle0 + sign * ps.s / radius;
      const double th_dot = sign * ps.s_dot / radius;
      const double th_ddot = sign * ps.s_ddot / radius;
      const Eigen::Vector2d e(std::cos(th), std::sin(th)), t(-std::sin(th), std::cos(th));
      r.eta_d << centre + radius * e, eta0[2], th + (facing > 0 ? 0.0 : kPi) + yaw_offset;
      r.eta_dot_d << radius * th_dot * t, 0.0, th_dot;
      r.eta_ddot_d << radius * th_ddot * t - radius * th_dot * th_dot * e, 0.0, th_ddot;
      break;
    }
    case Shape::kRotate:
      r.eta_d = eta0;
      r.eta_d[3] += sign * ps.s;
      r.eta_dot_d << 0, 0, 0, sign * ps.s_dot;
      r.eta_ddot_d << 0, 0, 0, sign * ps.s_ddot;
      break;
  }
  r.eta_d[3] = wrap_pi(r.eta_d[3]);
  return r;
}

SegmentInfo Segment::info(double t_s, int index) const {
  const double u = std::clamp(t_s - t0_s, 0.0, profile.duration_s());
  const ProfileSample ps = profile.at(u);
  SegmentInfo i;
  i.kind = kind;
  i.index = index;
  i.layer = layer;
  i.lap = lap;
  i.net_edge = net_edge;
  i.along_segment_m = ps.s;
  const bool path_shape = shape == Shape::kLine || shape == Shape::kArc;
  i.along_track_m = along_track0_m + (path_shape ? ps.s : 0.0);
  const bool facing_net = kind == SegmentKind::kStraight || kind == SegmentKind::kArc || kind == SegmentKind::kTurn ||
                          kind == SegmentKind::kChangeLayer;
  if (facing_net) {
    const double psi = sample(t_s).eta_d[3];
    i.net_normal_W = Eigen::Vector2d(std::cos(psi), std::sin(psi));
  }
  i.cruising = profile.cruising(u);
  return i;
}

Vector4d Segment::end_eta() const { return sample(t1_s()).eta_d; }

MotionLimits MotionLimits::from(const MissionParams& p) {
  MotionLimits m;
  m.speed_m_s = p.speed_m_s;
  m.accel_m_s2 = p.max_accel_m_s2;
  m.yaw_rate_rad_s = p.max_yaw_rate_rad_s;
  m.yaw_accel_rad_s2 = p.max_yaw_accel_rad_s2;
  m.transit_speed_m_s = p.transit_speed_m_s;
  m.vertical_speed_m_s = p.vertical_speed_m_s;
  return m;
}

Segment make_move(SegmentKind kind, const Vector4d& eta0, const Vector4d& eta1, const MotionLimits& lim) {
  if (!eta0.allFinite() || !eta1.allFinite()) throw PlanningError("move endpoints must be finite");
  Segment s;
  s.kind = kind;
  s.shape = Segment::Shape::kMove;
  s.eta0 = eta0;
  s.delta = eta1 - eta0;
  s.delta[3] = angle_diff(eta1[3], eta0[3]);
  const double lxy = s.delta.head<2>().norm(), lz = std::abs(s.delta[2]), lpsi = std::abs(s.delta[3]);
  double v = std::numeric_limits<double>::infinity(), a = std::numeric_limits<double>::infinity();
  auto limit = [&](double len, double vmax, double amax) {
    if (len > 1e-12) {
      v = std::min(v, vmax / len);
      a = std::min(a, amax / len);
    }
  };
  limit(lxy, lim.transit_speed_m_s, lim.accel_m_s2);
  limit(lz, lim.vertical_speed_m_s, lim.accel_m_s2);
  limit(lpsi, lim.yaw_rate_rad_s, lim.yaw_accel_rad_s2);
  if (std::isfinite(v)) s.profile = SmoothProfile(1.0, v, a);
  return s;
}

Reference Trajectory::sample(Time t) const {
  Reference r = sample_at(to_seconds(t - start_time_));
  r.stamp = t;
  return r;
}

SegmentInfo Trajectory::info(Time t) const { return info_at(to_seconds(t - start_time_)); }

int Trajectory::segment_index_at(double t_s) const {
  if (segments_.empty()) return -1;
  // First segment whose end is at or after t.
  auto it = std::lower_bound(segments_.begin(), segments_.end(), t_s,
                             [](const Segment& s, double t) { return s.t1_s() < t; });
  if (it == segments_.end()) return static_cast<int>(segments_.size()) - 1;
  return static_cast<int>(it - segments_.begin());
}

Reference Trajectory::sample_at(double t_s) const {
  if (segments_.empty()) return {};
  return segments_[static_cast<std::size_t>(segment_index_at(t_s))].sample(t_s);
}

SegmentInfo Trajectory::info_at(double t_s) const {
  if (segments_.empty()) return {};
  const int i = segment_index_at(t_s);
  return segments_[static_cast<std::size_t>(i)].info(t_s, i);
}

Vector4d Trajectory::end_eta() const {
  if (segments_.empty()) throw PlanningError("trajectory is empty");
  return segments_.back().end_eta();
}

void Trajectory::append(Segment s) {
  if (s.profile.duration_s() <= 0.0) return;
  s.t0_s = duration_s();
  segments_.push_back(std::move(s));
}

Trajectory plan_inspection(const NetBoundary& net, const OffsetPath& path, const MissionParams& params,
                           const Vector4d& eta_launch, Time start_time) {
  if (!eta_launch.allFinite()) throw PlanningError("launch pose is not finite");
  if (params.depths_m.empty()) throw PlanningError("mission needs at least one depth layer");
  if (path.primitives.empty()) throw PlanningError("offset path is empty");
  const MotionLimits lim = MotionLimits::from(params);
  const bool reverse = params.sway == SwayDirection::kLeft;

  // Net-following pieces of one loop, in travel order.
  std::vector<Piece> loop;
  for (const auto& p : path.primitives) loop.push_back(piece_from(p, net, reverse));
  if (reverse) std::reverse(loop.begin(), loop.end());
  if (params.corner_mode == CornerMode::kBlend && params.mode == MissionMode::kLoop) {
    loop = add_fillets(loop, params.blend_radius_m, path.standoff_m);
  }
  int start = -1;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    if (!loop[i].is_arc && loop[i].net_edge == params.start_edge) {
      start = static_cast<int>(i);
      break;
    }
  }
  if (start < 0) {
    std::ostringstream os;
    os << "net edge " << params.start_edge << " has no straight segment in the offset path";
    throw PlanningError(os.str());
  }
  const Piece& start_piece = loop[static_cast<std::size_t>(start)];

  Trajectory traj(start_time);
  auto move = [&](SegmentKind kind, const Vector4d& to, bool arrival, int layer) {
    Segment s = make_move(kind, traj.empty() ? eta_launch : traj.end_eta(), to, lim);
    s.requires_arrival = arrival;
    s.layer = layer;
    traj.append(s);
  };
  move(SegmentKind::kDescend, Vector4d(eta_launch[0], eta_launch[1], params.depths_m[0], eta_launch[3]), true, 0);

  std::vector<std::vector<Piece>> layer_pieces;  // what to fly at each layer
  if (params.mode == MissionMode::kLoop) {
    std::vector<Piece> lap;
    const Piece head = cut_line(start_piece, params.start_fraction, 1.0);
    const Piece tail = cut_line(start_piece, 0.0, params.start_fraction);
    lap.push_back(head);
    for (std::size_t k = 1; k < loop.size(); ++k) lap.push_back(loop[(static_cast<std::size_t>(start) + k) % loop.size()]);
    lap.push_back(tail);
    for (std::size_t l = 0; l < params.depths_m.size(); ++l) layer_pieces.push_back(lap);
  } else {
    const Piece pass = cut_line(start_piece, params.start_fraction, params.end_fraction);
    for (std::size_t l = 0; l < params.depths_m.size(); ++l) {
      layer_pieces.push_back({l % 2 == 0 ? pass : reversed(pass)});
    }
  }
  const Piece& first = layer_pieces.front().front();
  move(SegmentKind::kApproach, Vector4d(first.start.x(), first.start.y(), params.depths_m[0], first.start_yaw()), true,
       0);

  PieceEmitter emitter(traj, lim);
  for (std::size_t l = 0; l < params.depths_m.size(); ++l) {
    const int layer = static_cast<int>(l);
    if (l > 0) {
      const Vector4d e = traj.end_eta();
      // Face the next layer's first piece before leaving this depth.
      emitter.turn_to(layer_pieces[l].front().start_yaw(), SegmentKind::kTurn, layer - 1, -1);
      const Vector4d f = traj.end_eta();
      move(SegmentKind::kChangeLayer, Vector4d(e[0], e[1], params.depths_m[l], f[3]), true, layer);
    }
    const int laps = params.mode == MissionMode::kLoop ? params.laps_per_layer : 1;
    for (int lap = 0; lap < laps; ++lap) {
      for (const auto& p : layer_pieces[l]) emitter.emit(p, layer, params.mode == MissionMode::kLoop ? lap : -1);
    }
  }
  const Vector4d e = traj.end_eta();
  if (params.return_to_launch) move(SegmentKind::kReturn, Vector4d(eta_launch[0], eta_launch[1], e[2], e[3]), true, -1);
  const Vector4d r = traj.end_eta();
  move(SegmentKind::kSurface, Vector4d(r[0], r[1], params.surface_depth_m, r[3]), false, -1);
  return traj;
}

}  // namespace netpen::planning
