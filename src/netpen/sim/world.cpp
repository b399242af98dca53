#include "netpen/sim/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "netpen/core/angles.hpp"
#include "netpen/io/world_io.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/sim/perturbation.hpp"

namespace netpen::sim {

namespace {

bool point_in_polygon(const Polygon2& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double distance_to_boundary(const Polygon2& poly, const Eigen::Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) d = std::min(d, distance_to_segment(p, poly[i], poly[(i + 1) % poly.size()]));
  return d;
}

TagMount parse_mount(const io::YamlNode& t) {
  const std::string m = t.get_enum("mount", {"net", "wall", "floor", "free"}, "free");
  if (m == "net") return TagMount::kNet;
  if (m == "wall") return TagMount::kWall;
  if (m == "floor") return TagMount::kFloor;
  return TagMount::kFree;
}

// Tags along every edge of `poly`, centred on the edge with exact spacing, faces along the inward
// (or outward) normal, `offset_m` in front of the surface.
void add_edge_tags(const Polygon2& poly, const io::YamlNode& grid, TagMount mount, std::vector<TagPlacement>* tags) {
  int id = grid.get_int("first_id", io::Range::closed(0, 1e6));
  const double size = grid.get_double("size_m", io::Range{0.0, 5.0, true, false});
  const double spacing = grid.get_double("spacing_m", io::Range{0.0, 1e4, true, false});
  const auto depths = grid.get_doubles("depths_m", 0, io::Range::closed(0.0, 1e4));
  if (depths.empty()) grid.fail("depths_m", "needs at least one depth");
  if (spacing < size) grid.fail("spacing_m", "must be >= size_m so tags do not overlap");
  const bool inward = grid.get_enum("facing", {"inward", "outward"}, "inward") == "inward";
  const double offset = grid.get_double("offset_m", 0.0, io::Range::closed(0.0, 1.0));
  grid.expect_done();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double len = (b - a).norm();
    if (len < size) continue;
    const Eigen::Vector2d t = (b - a) / len;
    Eigen::Vector2d n(-t.y(), t.x());
    const Eigen::Vector2d mid = 0.5 * (a + b);
    if (!point_in_polygon(poly, mid + 1e-6 * std::max(1.0, len) * n)) n = -n;  // n now points inward
    if (!inward) n = -n;
    // Keep each tag's printed square (black edge plus the family's white border, 10/8 for 36h11) and
    // its stand-off clear of the neighbouring panel: at a polygon corner two end tags would otherwise
    // intersect and hide a strip of each other (docs/mapping.md, session 3).
    const double clearance = 0.625 * size + offset;
    if (len < 2.0 * clearance) continue;
    const int count = static_cast<int>(std::floor((len - 2.0 * clearance) / spacing + 1e-9)) + 1;
    for (const double z : depths) {
      for (int k = 0; k < count; ++k) {
        const double s = 0.5 * len + (k - 0.5 * (count - 1)) * spacing;
        const Eigen::Vector2d xy = a + s * t + offset * n;
        TagPlacement tag;
        tag.id = id++;
        tag.size_m = size;
        tag.mount = mount;
        tag.X_WT = make_pose(vertical_tag_rotation(n), Eigen::Vector3d(xy.x(), xy.y(), z));
        tags->push_back(tag);
      }
    }
  }
}

}  // namespace

Eigen::Matrix3d vertical_tag_rotation(const Eigen::Vector2d& normal_W) {
  const Eigen::Vector3d z(normal_W.x(), normal_W.y(), 0.0);
  const Eigen::Vector3d zn = z.normalized();
  const Eigen::Vector3d y(0.0, 0.0, -1.0);  // printed "up" is world up
  Eigen::Matrix3d R;
  R.col(0) = y.cross(zn);
  R.col(1) = y;
  R.col(2) = zn;
  return R;
}

std::vector<NetDamage> draw_net_damage(const WorldSpec& world, std::uint64_t seed) {
  std::vector<NetDamage> out = world.net_damage;
  if (!world.net_damage_draw) return out;
  int next_id = 1;
  for (const auto& d : out) next_id = std::max(next_id, d.id + 1);
  std::mt19937_64 rng = PerturbationRng(seed).stream(kNetDamageStream);
  const std::vector<NetDamage> drawn =
      draw_net_damage(*world.net_damage_draw, world.net, world.net_appearance.mesh_size_m, rng, next_id);
  out.insert(out.end(), drawn.begin(), drawn.end());
  return out;
}

WorldSpec parse_world_spec(const io::YamlNode& node) {
  WorldSpec w;
  if (const auto t = node.find("tank")) w.tank = io::parse_tank_spec(*t);
  w.net = io::parse_net_spec(node.at("net"));
  if (const auto a = node.find("net_appearance")) {
    w.net_appearance.mesh_size_m = a->get_double("mesh_size_m", w.net_appearance.mesh_size_m, io::Range{0.0, 1.0, true, false});
    w.net_appearance.twine_diameter_m =
        a->get_double("twine_diameter_m", w.net_appearance.twine_diameter_m, io::Range{0.0, 0.1, true, false});
    w.net_appearance.reflectance = a->get_double("reflectance", w.net_appearance.reflectance, io::Range::closed(0.0, 1.0));
    w.net_appearance.fouling_reflectance =
        a->get_double("fouling_reflectance", w.net_appearance.fouling_reflectance, io::Range::closed(0.0, 1.0));
    if (w.net_appearance.twine_diameter_m >= w.net_appearance.mesh_size_m) {
      a->fail("twine_diameter_m", "must be smaller than mesh_size_m");
    }
    a->expect_done();
  }
  w.seabed_depth_m = node.get_double("seabed_depth_m", w.tank ? w.tank->depth_m : 0.0, io::Range::closed(0.0, 1e4));
  if (w.tank && node.has("seabed_depth_m") && std::abs(w.seabed_depth_m - w.tank->depth_m) > 1e-9) {
    node.fail("seabed_depth_m", "must equal tank.depth_m when a tank is given (or be omitted)");
  }
  if (w.tank) {
    for (const auto& v : w.net.polygon_W_m) {
      if (v.x() < 0.0 || v.x() > w.tank->length_m || v.y() < 0.0 || v.y() > w.tank->width_m) {
        node.fail("net", "a net polygon vertex lies outside the tank");
      }
    }
    if (w.net.bottom_depth_m > w.tank->depth_m + 1e-9) node.fail("net", "bottom_depth_m is below the tank floor");
  }
  if (const auto tags = node.find("tags")) {
    for (std::size_t i = 0; i < tags->size(); ++i) {
      const io::YamlNode t = (*tags)[i];
      TagPlacement tag;
      tag.id = t.get_int("id", io::Range::closed(0, 1e6));
      tag.size_m = t.get_double("size_m", io::Range{0.0, 5.0, true, false});
      const Eigen::Vector3d p = t.get_vector3("position_m");
      const Eigen::Vector3d rpy = t.get_vector3("rpy_deg", io::Range::closed(-360.0, 360.0));
      tag.mount = parse_mount(t);
      t.expect_done();
      tag.X_WT = make_pose(rotation_from_rpy(deg_to_rad(rpy.x()), deg_to_rad(rpy.y()), deg_to_rad(rpy.z())), p);
      w.tags.push_back(tag);
    }
  }
  if (const auto grids = node.find("tag_grids")) {
    for (std::size_t i = 0; i < grids->size(); ++i) {
      const io::YamlNode g = (*grids)[i];
      const std::string on = g.get_enum("on", {"net", "tank_walls"});
      if (on == "net") {
        add_edge_tags(w.net.polygon_W_m, g, TagMount::kNet, &w.tags);
      } else {
        if (!w.tank) g.fail("on", "tank_walls needs a tank");
        const Polygon2 box = {{0.0, 0.0}, {w.tank->length_m, 0.0}, {w.tank->length_m, w.tank->width_m}, {0.0, w.tank->width_m}};
        add_edge_tags(box, g, TagMount::kWall, &w.tags);
      }
    }
  }
  if (const auto d = node.find("net_damage")) {
    w.net_damage = parse_net_damage(*d, w.net, w.net_appearance.mesh_size_m);
  }
  if (const auto d = node.find("net_damage_draw")) w.net_damage_draw = parse_net_damage_draw(*d, w.net);
  std::set<int> ids;
  for (const auto& t : w.tags) {
    if (!ids.insert(t.id).second) node.fail("tags", "tag id " + std::to_string(t.id) + " is used twice");
  }
  node.expect_done();
  return w;
}

bool inside_net_polygon(const WorldSpec& world, const Eigen::Vector2d& p_W) {
  return world.net.polygon_W_m.size() >= 3 && point_in_polygon(world.net.polygon_W_m, p_W);
}

double distance_to_net_m(const WorldSpec& world, const Eigen::Vector3d& p_W) {
  if (world.net.polygon_W_m.size() < 2) return std::numeric_limits<double>::infinity();
  const double dh = distance_to_boundary(world.net.polygon_W_m, p_W.head<2>());
  const double z = p_W.z();
  const double dz = z < world.net.top_depth_m ? world.net.top_depth_m - z
                    : z > world.net.bottom_depth_m ? z - world.net.bottom_depth_m
                                                   : 0.0;
  return std::hypot(dh, dz);
}

const char* to_string(ContactSurface s) {
  switch (s) {
    case ContactSurface::kTankWall: return "tank_wall";
    case ContactSurface::kTankFloor: return "tank_floor";
    case ContactSurface::kSeabed: return "seabed";
    case ContactSurface::kNet: return "net";
    case ContactSurface::kWaterSurface: return "water_surface";
  }
  return "unknown";
}

std::vector<Contact> detect_contacts(const WorldSpec& world, const Pose3& X_WB, const VehicleBox& box,
                                     double net_clearance_m) {
  std::array<Eigen::Vector3d, 8> c;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
    c[static_cast<std::size_t>(i)] = X_WB * (box.centre_B_m + s.cwiseProduct(box.size_m));
  }
  std::vector<Contact> out;
  auto record = [&out](ContactSurface s, double pen, const Eigen::Vector3d& p) {
    for (auto& e : out) {
      if (e.surface == s) {
        if (pen > e.penetration_m) e = {s, pen, p};
        return;
      }
    }
    out.push_back({s, pen, p});
  };
  for (const auto& p : c) {
    if (p.z() < 0.0) record(ContactSurface::kWaterSurface, -p.z(), p);
    if (world.tank) {
      const auto& t = *world.tank;
      const double wall = std::max({-p.x(), p.x() - t.length_m, -p.y(), p.y() - t.width_m});
      if (wall >= 0.0) record(ContactSurface::kTankWall, wall, p);
      if (p.z() >= t.depth_m) record(ContactSurface::kTankFloor, p.z() - t.depth_m, p);
    } else if (world.seabed_depth_m > 0.0 && p.z() >= world.seabed_depth_m) {
      record(ContactSurface::kSeabed, p.z() - world.seabed_depth_m, p);
    }
  }
  const auto& poly = world.net.polygon_W_m;
  if (poly.size() >= 3) {
    double zmin = c[0].z(), zmax = c[0].z();
    for (const auto& p : c) {
      zmin = std::min(zmin, p.z());
      zmax = std::max(zmax, p.z());
    }
    if (zmax >= world.net.top_depth_m && zmin <= world.net.bottom_depth_m) {
      const bool centre_inside = point_in_polygon(poly, (X_WB * box.centre_B_m).head<2>());
      double pen = -1.0;
      Eigen::Vector3d at = Eigen::Vector3d::Zero();
      for (const auto& p : c) {
        const double d = distance_to_boundary(poly, p.head<2>());
        const bool crossed = point_in_polygon(poly, p.head<2>()) != centre_inside;
        const double this_pen = crossed ? d : (d < net_clearance_m ? 0.0 : -1.0);
        if (this_pen > pen) {
          pen = this_pen;
          at = p;
        }
      }
      if (pen >= 0.0) record(ContactSurface::kNet, pen, at);
    }
  }
  return out;
}

}  // namespace netpen::sim
