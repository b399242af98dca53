#include "netpen/sim/net_damage.hpp"

#include <cmath>
#include <stdexcept>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>

#include "netpen/io/yaml_node.hpp"

namespace netpen::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

NetFrame frame_of(const io::YamlNode& node, const NetSpec& net) {
  try {
    return NetFrame(net.polygon_W_m, net.top_depth_m, net.bottom_depth_m);
  } catch (const std::invalid_argument& e) {
    node.fail(std::string("net damage needs a closed net of at least 3 vertices (") + e.what() + ")");
  }
}

// [lo, hi] from a two-number list, lo <= hi.
std::pair<double, double> range_of(const io::YamlNode& node, const std::string& key, std::pair<double, double> fallback,
                                   const io::Range& r) {
  if (!node.has(key)) return fallback;
  const std::vector<double> v = node.get_doubles(key, 2, r);
  if (v[0] > v[1]) node.fail(key, "the first value must not exceed the second");
  return {v[0], v[1]};
}

}  // namespace

std::vector<NetDamage> parse_net_damage(const io::YamlNode& list, const NetSpec& net, double mesh_size_m, int first_id) {
  std::vector<NetDamage> out;
  if (!list.is_sequence()) list.fail("expected a list of {kind, arc_m, depth_m, size_m, angle_deg, density}");
  const NetFrame frame = frame_of(list, net);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const io::YamlNode e = list[i];
    NetDamage d;
    d.id = first_id + static_cast<int>(i);
    const std::string kind = e.get_enum("kind", {"hole", "torn_twine", "fouling"});
    d.kind = *parse_net_damage_kind(kind);
    d.arc_m = e.get_double("arc_m", io::Range::any());
    if (d.arc_m < 0.0 || d.arc_m >= frame.perimeter_m())
      e.fail("arc_m", "is off the net: the net's arc length runs over [0, " + num(frame.perimeter_m()) + ") m");
    d.depth_m = e.get_double("depth_m", io::Range::any());
    if (d.depth_m < net.top_depth_m || d.depth_m > net.bottom_depth_m)
      e.fail("depth_m", "is outside the net's depths [" + num(net.top_depth_m) + ", " +
                            num(net.bottom_depth_m) + "] m");
    d.size_m = e.get_double("size_m", d.kind == NetDamageKind::kTornTwine ? mesh_size_m : 0.0,
                            io::Range{0.0, 20.0, true, false});
    if (d.kind == NetDamageKind::kHole &&
        (d.depth_m - 0.5 * d.size_m < net.top_depth_m || d.depth_m + 0.5 * d.size_m > net.bottom_depth_m))
      e.fail("size_m", "the hole reaches beyond the net's depths (centre depth_m +- size_m / 2 must lie in them)");
    d.angle_rad = e.get_double("angle_deg", 0.0, io::Range::closed(-360.0, 360.0)) * kPi / 180.0;
    if (d.kind == NetDamageKind::kFouling) {
      d.density = e.get_double("density", io::Range{0.0, 1.0, true, false});
    } else if (e.has("density")) {
      e.fail("density", "is only for fouling (holes and torn twines have none)");
    }
    e.expect_done();
    out.push_back(d);
  }
  return out;
}

NetDamageDrawSpec parse_net_damage_draw(const io::YamlNode& node, const NetSpec& net) {
  NetDamageDrawSpec s;
  const NetFrame frame = frame_of(node, net);
  const io::Range size_range{0.0, 20.0, true, false};
  if (const auto h = node.find("holes")) {
    s.holes = h->get_int("count", io::Range::closed(0, 10000));
    std::tie(s.hole_size_min_m, s.hole_size_max_m) = range_of(*h, "size_m", {s.hole_size_min_m, s.hole_size_max_m}, size_range);
    h->expect_done();
  }
  if (const auto t = node.find("torn_twines")) {
    s.torn_twines = t->get_int("count", io::Range::closed(0, 10000));
    std::tie(s.torn_size_min_m, s.torn_size_max_m) = range_of(*t, "size_m", {0.0, 0.0}, size_range);
    t->expect_done();
  }
  if (const auto f = node.find("fouling")) {
    s.fouling = f->get_int("count", io::Range::closed(0, 10000));
    std::tie(s.fouling_size_min_m, s.fouling_size_max_m) =
        range_of(*f, "size_m", {s.fouling_size_min_m, s.fouling_size_max_m}, size_range);
    std::tie(s.fouling_density_min, s.fouling_density_max) =
        range_of(*f, "density", {s.fouling_density_min, s.fouling_density_max}, io::Range{0.0, 1.0, true, false});
    f->expect_done();
  }
  std::tie(s.depth_min_m, s.depth_max_m) = range_of(node, "depth_m", {net.top_depth_m, net.bottom_depth_m}, io::Range::any());
  if (s.depth_min_m < net.top_depth_m || s.depth_max_m > net.bottom_depth_m)
    node.fail("depth_m", "the band lies outside the net's depths [" + num(net.top_depth_m) + ", " +
                             num(net.bottom_depth_m) + "] m");
  if (s.holes > 0 && s.hole_size_max_m > net.bottom_depth_m - net.top_depth_m)
    node.fail("holes", "the largest hole (size_m) does not fit in the net's depths");
  std::tie(s.arc_min_m, s.arc_max_m) = range_of(node, "arc_m", {0.0, frame.perimeter_m()}, io::Range::any());
  if (s.arc_min_m < 0.0 || s.arc_max_m > frame.perimeter_m())
    node.fail("arc_m", "is off the net: the net's arc length runs over [0, " + num(frame.perimeter_m()) + "] m");
  node.expect_done();
  return s;
}

std::vector<NetDamage> draw_net_damage(const NetDamageDrawSpec& s, const NetSpec& net, double mesh_size_m,
                                       std::mt19937_64& rng, int first_id) {
  const NetFrame frame(net.polygon_W_m, net.top_depth_m, net.bottom_depth_m);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  const auto log_uniform = [&](double lo, double hi) {
    return lo > 0.0 && hi > lo ? std::exp(uniform(std::log(lo), std::log(hi))) : uniform(lo, hi);
  };
  std::vector<NetDamage> out;
  int id = first_id;
  const auto place = [&](NetDamage& d, double half_extent_m) {
    d.arc_m = frame.wrap_arc_m(uniform(s.arc_min_m, s.arc_max_m));
    const double lo = std::max(s.depth_min_m, net.top_depth_m + half_extent_m);
    const double hi = std::min(s.depth_max_m, net.bottom_depth_m - half_extent_m);
    d.depth_m = lo <= hi ? uniform(lo, hi) : 0.5 * (net.top_depth_m + net.bottom_depth_m);
    d.angle_rad = uniform(0.0, kPi);
  };
  for (int i = 0; i < s.holes; ++i) {
    NetDamage d;
    d.id = id++;
    d.kind = NetDamageKind::kHole;
    d.size_m = log_uniform(s.hole_size_min_m, s.hole_size_max_m);
    place(d, 0.5 * d.size_m);
    out.push_back(d);
  }
  for (int i = 0; i < s.torn_twines; ++i) {
    NetDamage d;
    d.id = id++;
    d.kind = NetDamageKind::kTornTwine;
    d.size_m = s.torn_size_max_m > 0.0 ? uniform(s.torn_size_min_m, s.torn_size_max_m) : mesh_size_m;
    place(d, 0.5 * d.size_m);
    out.push_back(d);
  }
  for (int i = 0; i < s.fouling; ++i) {
    NetDamage d;
    d.id = id++;
    d.kind = NetDamageKind::kFouling;
    d.size_m = log_uniform(s.fouling_size_min_m, s.fouling_size_max_m);
    d.density = uniform(s.fouling_density_min, s.fouling_density_max);
    place(d, 0.0);
    out.push_back(d);
  }
  return out;
}

}  // namespace netpen::sim
