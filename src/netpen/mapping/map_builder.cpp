#include "netpen/mapping/map_builder.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/internal/body_priors.hpp"
#include "netpen/mapping/internal/graph_init.hpp"
#include "netpen/mapping/internal/keyframes.hpp"
#include "netpen/mapping/internal/map_graph.hpp"
#include "netpen/mapping/internal/map_problem.hpp"
#include "netpen/mapping/internal/marginal_covariance.hpp"
#include "netpen/mapping/internal/odometry_chain.hpp"
#include "netpen/mapping/internal/sensor_priors.hpp"
#include "netpen/mapping/internal/rig_observation.hpp"

namespace netpen::mapping {

namespace {
// Solver iterations of the map built from the calibrated cameras to place an uncalibrated one: its
// rig poses only seed a consensus over views (a few cm, a few degrees), the final build refines all.
constexpr int kCalibrationRoundIterations = 10;
}  // namespace

// ---- parameters ----------------------------------------------------------------------------------

MapBuilderParams parse_map_builder_params(const io::YamlNode& node) {
  MapBuilderParams p;
  const io::YamlNode tags = node.at("tags");
  p.default_tag_size_m = tags.get_double("default_size_m", io::Range::positive());
  if (auto sizes = tags.find("sizes_m")) p.tag_sizes_m = parse_tag_sizes(*sizes);  // YAML keys are the ids
  tags.expect_done();

  const io::YamlNode ref = node.at("reference_tag");
  p.reference_tag_id = ref.get_int("id", io::Range::closed(-1, 1e9));
  const Eigen::Vector3d pos = ref.get_vector3("position_m");
  const Eigen::Vector3d rpy = ref.get_vector3("rpy_deg", io::Range::closed(-360, 360));
  p.T_map_reference_tag =
      make_pose(rotation_from_rpy(deg_to_rad(rpy.x()), deg_to_rad(rpy.y()), deg_to_rad(rpy.z())), pos);
  ref.expect_done();

  const io::YamlNode obs = node.at("observations");
  p.corner_sigma_px = obs.get_double("corner_sigma_px", io::Range::positive());
  const std::string loss = obs.get_enum("robust_loss", {"none", "huber", "cauchy"});
  p.loss = loss == "huber" ? RobustLoss::kHuber : loss == "cauchy" ? RobustLoss::kCauchy : RobustLoss::kNone;
  p.loss_scale = obs.get_double("loss_scale", io::Range::positive());
  p.max_hamming = obs.get_int("max_hamming", io::Range::closed(0, 10));
  p.min_decision_margin = obs.get_double("min_decision_margin", io::Range::non_negative());
  p.min_tag_size_px = obs.get_double("min_tag_size_px", io::Range::non_negative());
  p.init_reject_px = obs.get_double("init_reject_px", io::Range::positive());
  p.reject_px = obs.get_double("reject_px", io::Range::positive());
  p.max_tilt_deg = obs.get_double("max_tilt_deg", io::Range::closed(0, 180));
  p.flip_neighbour_max_s = obs.get_double("flip_neighbour_max_s", p.flip_neighbour_max_s, io::Range::non_negative());
  p.consensus_candidate_views = obs.get_int("consensus_candidate_views", p.consensus_candidate_views, io::Range::closed(0, 1e6));
  obs.expect_done();

  const io::YamlNode kf = node.at("keyframes");
  p.min_translation_m = kf.get_double("min_translation_m", io::Range::non_negative());
  p.min_rotation_deg = kf.get_double("min_rotation_deg", io::Range::non_negative());
  p.max_interval_s = kf.get_double("max_interval_s", io::Range::positive());
  kf.expect_done();

  const io::YamlNode depth = node.at("depth_prior");
  p.use_depth_prior = depth.get_bool("enabled");
  p.depth_sigma_m = depth.get_double("sigma_m", io::Range::positive());
  p.depth_sensor_in_rig_m = depth.get_vector3("sensor_in_rig_m");
  p.depth_max_gap_s = depth.get_double("max_gap_s", io::Range::positive());
  depth.expect_done();

  const io::YamlNode grav = node.at("gravity_prior");
  p.use_gravity_prior = grav.get_bool("enabled");
  p.gravity_sigma_deg = grav.get_double("sigma_deg", io::Range::positive());
  p.gravity_window_s = grav.get_double("window_s", io::Range::positive());
  p.gravity_max_deviation_m_s2 = grav.get_double("max_deviation_m_s2", io::Range::positive());
  p.gravity_m_s2 = grav.get_double("gravity_m_s2", io::Range::closed(9.7, 9.9));
  grav.expect_done();

  // Optional section; absent keys keep the documented defaults of MapBuilderParams::Odometry.
  if (const auto odo = node.find("odometry")) {
    MapBuilderParams::Odometry& o = p.odometry;
    o.enabled = odo->get_bool("enabled", o.enabled);
    o.gyro_noise_density = odo->get_double("gyro_noise_density", o.gyro_noise_density, io::Range::positive());
    o.gyro_bias_random_walk = odo->get_double("gyro_bias_random_walk", o.gyro_bias_random_walk, io::Range::non_negative());
    o.gyro_bias_sigma_rad_s = odo->get_double("gyro_bias_sigma_rad_s", o.gyro_bias_sigma_rad_s, io::Range::positive());
    o.stationary_min_s = odo->get_double("stationary_min_s", o.stationary_min_s, io::Range::positive());
    o.stationary_max_speed_m_s =
        odo->get_double("stationary_max_speed_m_s", o.stationary_max_speed_m_s, io::Range::positive());
    o.stationary_trim_s = odo->get_double("stationary_trim_s", o.stationary_trim_s, io::Range::non_negative());
    o.dvl_noise_density = odo->get_double("dvl_noise_density", o.dvl_noise_density, io::Range::positive());
    o.dvl_bias_m_s = odo->get_double("dvl_bias_m_s", o.dvl_bias_m_s, io::Range::non_negative());
    o.dvl_max_gap_s = odo->get_double("dvl_max_gap_s", o.dvl_max_gap_s, io::Range::positive());
    o.pose_max_gap_s = odo->get_double("pose_max_gap_s", o.pose_max_gap_s, io::Range::positive());
    o.max_link_s = odo->get_double("max_link_s", o.max_link_s, io::Range::positive());
    o.relinearize_bias_rad_s =
        odo->get_double("relinearize_bias_rad_s", o.relinearize_bias_rad_s, io::Range::positive());
    o.max_relinearizations = odo->get_int("max_relinearizations", o.max_relinearizations, io::Range::closed(0, 20));
    o.bias_segment_s = odo->get_double("bias_segment_s", o.bias_segment_s, io::Range::non_negative());
    o.init_solve_every = odo->get_int("init_solve_every", o.init_solve_every, io::Range::closed(1, 1e9));
    o.init_solve_iterations = odo->get_int("init_solve_iterations", o.init_solve_iterations, io::Range::closed(1, 1000));
    o.max_residual_rms = odo->get_double("max_residual_rms", o.max_residual_rms, io::Range::positive());
    o.loop_closure_min_s = odo->get_double("loop_closure_min_s", o.loop_closure_min_s, io::Range::positive());
    o.max_rejected_fraction =
        odo->get_double("max_rejected_fraction", o.max_rejected_fraction, io::Range::closed(0, 1));
    odo->expect_done();
  }

  // Optional section; absent keys keep the documented defaults of MapBuilderParams::NetPrior.
  if (const auto net = node.find("net_prior")) {
    MapBuilderParams::NetPrior& n = p.net_prior;
    n.enabled = net->get_bool("enabled", n.enabled);
    n.position_sigma_m = net->get_double("position_sigma_m", n.position_sigma_m, io::Range::positive());
    n.normal_sigma_deg = net->get_double("normal_sigma_deg", n.normal_sigma_deg, io::Range{0.0, 90.0, true, false});
    n.max_distance_m = net->get_double("max_distance_m", n.max_distance_m, io::Range::positive());
    n.depth_margin_m = net->get_double("depth_margin_m", n.depth_margin_m, io::Range::non_negative());
    net->expect_done();
  }

  // Optional sections (TagSLAM projects, docs/tagslam.md); absent keys keep the defaults.
  if (const auto pr = node.find("priors")) {
    p.prior_align_gate_m = pr->get_double("align_gate_m", p.prior_align_gate_m, io::Range::positive());
    p.prior_tag_warn_ratio = pr->get_double("tag_warn_ratio", p.prior_tag_warn_ratio, io::Range::positive());
    p.prior_tag_min_px = pr->get_double("tag_min_px", p.prior_tag_min_px, io::Range::non_negative());
    pr->expect_done();
  }
  if (const auto ei = node.find("extrinsics_init")) {
    p.extrinsics_init_support_m = ei->get_double("support_m", p.extrinsics_init_support_m, io::Range::positive());
    p.extrinsics_init_support_deg = ei->get_double("support_deg", p.extrinsics_init_support_deg, io::Range::positive());
    p.extrinsics_init_min_support = ei->get_int("min_support", p.extrinsics_init_min_support, io::Range::closed(1, 1e6));
    ei->expect_done();
  }
  const io::YamlNode solver = node.at("solver");
  p.optimize_extrinsics = solver.get_bool("optimize_extrinsics");
  p.compute_covariance = solver.get_bool("compute_covariance");
  p.max_iterations = solver.get_int("max_iterations", io::Range::closed(1, 10000));
  p.num_threads = solver.get_int("num_threads", io::Range::closed(1, 64));
  solver.expect_done();
  node.expect_done();
  return p;
}

MapBuilderParams load_map_builder_params(const std::string& path) {
  const io::YamlNode root = io::YamlNode::load_file(path);
  const MapBuilderParams p = parse_map_builder_params(root.at("map_builder"));
  root.expect_done();
  return p;
}

MapBuilder::MapBuilder(MapBuilderParams params) : params_(std::move(params)) {
  if (!(params_.default_tag_size_m > 0) || !(params_.corner_sigma_px > 0) || !(params_.loss_scale > 0) ||
      !(params_.reject_px > 0) || !(params_.init_reject_px > 0) || params_.max_iterations < 1 ||
      params_.num_threads < 1 || !params_.T_map_reference_tag.matrix().allFinite()) {
    throw std::invalid_argument("MapBuilder: invalid parameters");
  }
  for (const auto& [id, s] : params_.tag_sizes_m) {
    if (!(s > 0)) throw std::invalid_argument("MapBuilder: tag " + std::to_string(id) + ": size must be > 0");
  }
  std::set<int> in_body;
  auto sigmas_ok = [](const MapBuilderParams::PosePrior& pp) {
    return pp.X.matrix().allFinite() && (pp.rotation_sigma_rad.array() > 0).all() &&
           (pp.position_sigma_m.array() > 0).all() && pp.rotation_sigma_rad.allFinite() &&
           pp.position_sigma_m.allFinite();
  };
  for (const auto& b : params_.bodies) {
    if (b.prior && !sigmas_ok(*b.prior)) {
      throw std::invalid_argument("MapBuilder: body " + b.name + ": pose prior with a non-positive or non-finite sigma");
    }
    if (b.prior && params_.reference_tag_id >= 0) {
      throw std::invalid_argument("MapBuilder: body " + b.name + " has a pose prior and a reference tag is set: the "
                                  "priors set the gauge, give one or the other");
    }
    for (const auto& t : b.tags) {
      if (!sigmas_ok(t.X_BT)) {
        throw std::invalid_argument("MapBuilder: body " + b.name + ": tag " + std::to_string(t.id) +
                                    ": pose with a non-positive or non-finite sigma");
      }
      if (!in_body.insert(t.id).second) {
        throw std::invalid_argument("MapBuilder: tag " + std::to_string(t.id) + " is on two bodies");
      }
    }
  }
  for (int c : params_.uncalibrated_cameras) {
    if (c <= 0) throw std::invalid_argument("MapBuilder: camera 0 defines the rig and cannot be uncalibrated");
  }
  for (const auto& m : params_.distance_measurements) {
    if (!(m.distance_m > 0) || !std::isfinite(m.distance_m) || !(m.sigma_m > 0) || !std::isfinite(m.sigma_m) ||
        !m.p_Ta.allFinite() || !m.p_Tb.allFinite() || m.tag_a < 0 || m.tag_b < 0) {
      throw std::invalid_argument("MapBuilder: distance measurement " + m.name +
                                  ": tags, points, a distance > 0 and a sigma > 0 are required");
    }
  }
  for (const auto& m : params_.coordinate_measurements) {
    if (!std::isfinite(m.value_m) || !(m.sigma_m > 0) || !std::isfinite(m.sigma_m) || !m.p_T.allFinite() ||
        m.tag < 0 || !(std::abs(m.direction_W.norm() - 1.0) < 1e-6)) {
      throw std::invalid_argument("MapBuilder: coordinate measurement " + m.name +
                                  ": a tag, a point, a unit direction and a sigma > 0 are required");
    }
  }
}

// ---- building --------------------------------------------------------------------------------------

SurveyRecording MapBuilder::place_uncalibrated_cameras(const SurveyRecording& rec, std::vector<int>* placed,
                                                       std::vector<int>* unplaced,
                                                       internal::PreparedObsCache* cache) const {
  std::set<int> unknown;
  for (int c : params_.uncalibrated_cameras) {
    if (static_cast<std::size_t>(c) < rec.cameras.size()) unknown.insert(c);
  }
  SurveyRecording out = rec;
  if (unknown.empty()) return out;
  std::map<int, double> sizes(rec.tag_sizes_m.begin(), rec.tag_sizes_m.end());
  for (const auto& [id, sz] : params_.tag_sizes_m) sizes[id] = sz;
  // Rounds: a map from the calibrated cameras, the rig pose at each of their frames (localizer),
  // then each uncalibrated camera from its views of mapped tags at those stamps; a camera placed
  // in one round serves the next.
  while (!unknown.empty()) {
    SurveyRecording sub = out;
    sub.frames.clear();
    for (const auto& f : out.frames) {
      if (!unknown.count(f.camera_index)) sub.frames.push_back(f);
    }
    MapBuilderParams sp = params_;
    sp.uncalibrated_cameras.clear();
    sp.compute_covariance = false;
    sp.max_iterations = std::min(sp.max_iterations, kCalibrationRoundIterations);  // rig poses for a consensus, not the map
    MapBuildReport sr;
    const TagMap map = MapBuilder(sp).build_once(sub, &sr, true, cache);
    // Rig poses at the sub-map's keyframes; each view of a mapped tag by an uncalibrated camera at
    // one of those stamps proposes X_GC = X_WG^-1 X_WT X_CT^-1 for both IPPE solutions.
    const std::map<Time, Pose3> rig(sr.keyframe_poses.begin(), sr.keyframe_poses.end());
    bool progress = false;
    for (auto it = unknown.begin(); it != unknown.end();) {
      const int c = *it;
      const vision::CameraModel& cam = out.cameras[static_cast<std::size_t>(c)];
      std::vector<Pose3> cands;
      for (const auto& f : out.frames) {
        if (f.camera_index != c) continue;
        const auto r = rig.find(f.capture_stamp);
        if (r == rig.end()) continue;
        for (std::size_t k = 0; k < f.tags.size(); ++k) {
          const TagObservation& t = f.tags[k];
          const MapTag* mt = map.find(t.id);
          if (!mt) continue;
          const auto key = std::make_tuple(f.capture_stamp, c, t.id, k);
          auto ce = cache->entries.find(key);
          if (ce == cache->entries.end()) {
            internal::RigObs ro;
            ro.camera = c;
            const auto sz = sizes.find(t.id);
            ro.size_m = sz == sizes.end() ? params_.default_tag_size_m : sz->second;
            const bool ok = internal::prepare_rig_obs(cam, t, params_.corner_sigma_px, &ro);
            ce = cache->entries.emplace(key, ok ? std::optional<internal::RigObs>(ro) : std::nullopt).first;
          }
          if (!ce->second) continue;
          for (int s2 = 0; s2 < ce->second->cand.count; ++s2) {
            cands.push_back(r->second.inverse() * mt->X_WT * ce->second->cand.X_CT[s2].inverse());
          }
        }
      }
      int best_support = 0;
      Pose3 best = Pose3::Identity();
      const double max_rot = deg_to_rad(params_.extrinsics_init_support_deg);
      for (const Pose3& a : cands) {
        int support = 0;
        for (const Pose3& b : cands) {
          if ((a.translation() - b.translation()).norm() < params_.extrinsics_init_support_m &&
              Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() < max_rot) {
            ++support;
          }
        }
        if (support > best_support) best_support = support, best = a;
      }
      if (best_support >= params_.extrinsics_init_min_support) {
        out.cameras[static_cast<std::size_t>(c)] = vision::CameraModel(cam.intrinsics(), best);
        placed->push_back(c);
        progress = true;
        it = unknown.erase(it);
      } else {
        ++it;
      }
    }
    if (!progress) break;
  }
  // Cameras that could not be placed contribute nothing (their views would pull on a guess).
  if (!unknown.empty()) {
    std::vector<DetectionFrame> kept;
    for (auto& f : out.frames) {
      if (!unknown.count(f.camera_index)) kept.push_back(std::move(f));
    }
    out.frames = std::move(kept);
    unplaced->assign(unknown.begin(), unknown.end());
  }
  return out;
}

TagMap MapBuilder::build(const SurveyRecording& rec_in, MapBuildReport* report_out) const {
  std::vector<int> cams_placed, cams_unplaced;
  internal::PreparedObsCache cache;
  const SurveyRecording rec_placed = params_.uncalibrated_cameras.empty()
                                         ? SurveyRecording{}
                                         : place_uncalibrated_cameras(rec_in, &cams_placed, &cams_unplaced, &cache);
  const SurveyRecording& rec = params_.uncalibrated_cameras.empty() ? rec_in : rec_placed;
  MapBuildReport report;
  TagMap map;
  // Robust fallback: an odometry solution that disagrees with the tags (a folded chain) is worse
  // than none. Keep only what vision alone connects to the anchor, and say so.
  // Three signs: residuals beyond their noise; a chain so far off that the consistency gate had to
  // drop a large share of the observations (the contradicting views never reach the residuals); or
  // so far off that no consistent observation was left at all (the build with it failed).
  const bool odometry_present =
      params_.odometry.enabled && (!rec.rig_odometry.empty() || (!rec.dvl.empty() && !rec.imu.empty()));
  bool failed_with_odometry = false;
  try {
    map = build_once(rec, &report, true, &cache);
  } catch (const std::runtime_error&) {
    if (!odometry_present) throw;
    failed_with_odometry = true;  // rebuilt without it below; if that fails too, its error is the one reported
  }
  const int usable = report.observations - report.observations_invalid;
  if (failed_with_odometry ||
      (report.odometry_links > 0 &&
       (report.odometry_residual_rms > params_.odometry.max_residual_rms ||
        report.observations_rejected_init > params_.odometry.max_rejected_fraction * usable))) {
    MapBuildReport fallback;
    map = build_once(rec, &fallback, false);
    fallback.odometry_rejected = true;
    fallback.odometry_residual_rms = report.odometry_residual_rms;
    fallback.gyro_bias_rad_s = report.gyro_bias_rad_s;
    fallback.gyro_bias_segments = report.gyro_bias_segments;
    fallback.stationary_spans = report.stationary_spans;
    fallback.gyro_bias_from_stationary_start = report.gyro_bias_from_stationary_start;
    report = std::move(fallback);
  }
  report.cameras_initialized_from_data = cams_placed;
  report.cameras_unplaced = cams_unplaced;
  if (report_out) *report_out = std::move(report);
  return map;
}

TagMap MapBuilder::build_once(const SurveyRecording& rec, MapBuildReport* report_out, bool use_odometry,
                              internal::PreparedObsCache* cache) const {
  // The recording's setup facts fill in what the parameters leave open: sizes of tags the config
  // does not list, and the gauge when the config names no reference tag.
  MapBuilderParams P = params_;
  bool has_priors = false;
  for (const auto& b : P.bodies) has_priors = has_priors || b.prior.has_value();
  if (P.reference_tag_id < 0 && rec.reference_tag && !has_priors) {
    P.reference_tag_id = rec.reference_tag->id;
    P.T_map_reference_tag = rec.reference_tag->X_WT;
  }
  MapBuildReport report;
  report.reference_tag_id = P.reference_tag_id;
  if (rec.cameras.empty()) throw std::runtime_error("map builder: the recording has no cameras");
  const std::size_t ncam = rec.cameras.size();
  std::map<int, double> sizes(rec.tag_sizes_m.begin(), rec.tag_sizes_m.end());
  for (const auto& [id, sz] : P.tag_sizes_m) sizes[id] = sz;
  auto size_of = [&](int id) {
    const auto it = sizes.find(id);
    return it == sizes.end() ? P.default_tag_size_m : it->second;
  };

  // Odometry: with a DVL stream (and the IMU), the gyro bias piecewise constant over segments tied
  // by its random walk, stationary spans giving priors on their segments; else the recording's pose
  // odometry, if any (internal/odometry_chain.hpp). With pose odometry, epochs it covers are kept
  // even where no tag is seen: the chain places them.
  const MapBuilderParams::Odometry& OP = P.odometry;
  internal::MapGraph g;
  g.odo = internal::make_odometry_chain(rec, OP, use_odometry, &report);

  // 1-2. Epochs and gated observations (internal/map_graph.hpp).
  internal::collect_observations(rec, P, size_of, &g, &report, cache);
  if (g.obs.empty()) throw std::runtime_error("map builder: the recording has no usable tag observations");
  if (P.reference_tag_id >= 0 && !g.tags.count(P.reference_tag_id)) {
    throw std::runtime_error("map builder: reference tag " + std::to_string(P.reference_tag_id) +
                             " is never observed in the recording");
  }

  // 3. Keyframes (internal/keyframes.hpp), with their gravity and depth readings.
  internal::select_keyframes({P.min_translation_m, P.min_rotation_deg, P.max_interval_s}, g.obs, &g.epochs);
  for (std::size_t e = 0; e < g.epochs.size(); ++e) {
    if (!g.epochs[e].keyframe) continue;
    g.kfs.push_back(static_cast<int>(e));
    internal::Epoch& ep = g.epochs[e];
    if (const auto gf = internal::gravity_direction(rec.imu, ep.stamp, P)) {
      ep.up_rig = gf->up;
      ep.up_sigma_rad = gf->sigma_rad;
    }
    if (P.use_depth_prior) ep.depth_m = internal::interpolate_depth(rec.depth, ep.stamp, P.depth_max_gap_s);
    for (int oi : ep.obs) {
      const internal::Obs& o = g.obs[static_cast<std::size_t>(oi)];
      auto& tv = g.tags[o.ro.id];
      tv.size_m = o.ro.size_m;
      tv.obs.push_back(oi);
    }
  }
  report.keyframes = static_cast<int>(g.kfs.size());

  g.set_cameras(rec.cameras);

  // 4-5. Initial values and the consistency gate before the graph (internal/graph_init.hpp).
  internal::initialise_graph(g, rec, P, &report);
  // Priors: move the unanchored initialisation onto them; then the static bodies' poses.
  bool any_prior = false;
  for (const auto& b : P.bodies) any_prior = any_prior || b.prior.has_value();
  std::vector<int> disagreeing_priors;
  if (any_prior) {
    const internal::PriorAlignment al = internal::align_graph_to_priors(g, P);
    report.prior_alignment_support = al.support;
    disagreeing_priors = al.disagreeing;
  }
  report.gauge_from_priors = g.gauge_from_priors;
  internal::place_bodies(g, P);
  internal::gate_initial_observations(g, P, &report);

  // 6-7. Batch solve, gate, solve again (relinearising the odometry at the solved bias).
  std::unique_ptr<ceres::Problem> problem;
  std::vector<ceres::ResidualBlockId> odometry_blocks;
  // The initialisation chained on links corrected to first order: integrate them again at its bias.
  if (g.odo.dr) g.odo.relinearize();
  // At most 3 solves for the post-solve gate (as without odometry), plus the relinearisations.
  for (int gate_solves = 0;;) {
    ++gate_solves;
    const internal::MapProblemSolve gs = internal::solve_map_problem(
        g, rec, P, [](const internal::Obs& o) { return o.keep; }, P.max_iterations, &problem, &odometry_blocks);
    report.solver_iterations += static_cast<int>(gs.summary.iterations.size());
    report.final_cost = gs.summary.final_cost;
    report.summary = gs.summary.BriefReport();
    report.observations_used = gs.used;
    report.depth_priors = gs.depth_priors;
    report.gravity_priors = gs.gravity_priors;
    report.net_priors = gs.net_priors;
    report.odometry_links = gs.odometry_links;
    report.body_priors = gs.body_priors;
    report.tags_in_bodies = gs.tags_in_bodies;

    int dropped = 0;
    for (int e : g.kfs) {
      for (int oi : g.epochs[static_cast<std::size_t>(e)].obs) {
        internal::Obs& o = g.obs[static_cast<std::size_t>(oi)];
        if (o.keep && !(g.residual_rms_px(o, P.corner_sigma_px) < P.reject_px)) {
          o.keep = false;
          ++dropped;
        }
      }
    }
    report.observations_rejected_solve += dropped;
    // The links are first order in the bias about b_lin: integrate them again while it moves.
    bool relinearize = false;
    if (gs.odometry_links > 0 && report.relinearizations < OP.max_relinearizations) {
      double moved = 0;
      for (int k = 0; k < g.odo.nseg; ++k) {
        moved = std::max(moved, (g.odo.bias_of(k) - g.odo.b_lin[static_cast<std::size_t>(k)]).norm());
      }
      if (moved > OP.relinearize_bias_rad_s) {
        g.odo.relinearize();
        ++report.relinearizations;
        relinearize = true;
      }
    }
    if (!(dropped > 0 && gate_solves < 3) && !relinearize) break;
  }
  // Consistency of the odometry with the tags: whitened residual RMS per component.
  if (!odometry_blocks.empty()) {
    ceres::Problem::EvaluateOptions eo;
    eo.residual_blocks = odometry_blocks;
    eo.apply_loss_function = false;
    std::vector<double> res;
    double cost = 0;
    problem->Evaluate(eo, &cost, &res, nullptr, nullptr);
    double sq = 0;
    for (double r : res) sq += r * r;
    report.odometry_residual_rms = res.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(res.size()));
  }

  // Surveyed measurements: each one's final estimate, or why it was not used.
  {
    const bool frame = internal::measurement_frame_defined(g, P);
    auto mapped = [&](int id) {
      const auto it = g.tags.find(id);
      return it != g.tags.end() && problem->HasParameterBlock(it->second.q.data());
    };
    auto point_W = [&](int id, const Eigen::Vector3d& p_T) -> Eigen::Vector3d {
      const internal::TagVar& tv = g.tags.at(id);
      return internal::pose_of(tv.q, tv.p) * p_T;
    };
    for (const auto& m : P.distance_measurements) {
      MapBuildReport::MeasurementReport mr;
      mr.name = m.name;
      mr.measured_m = m.distance_m;
      mr.sigma_m = m.sigma_m;
      mr.used = mapped(m.tag_a) && mapped(m.tag_b);
      if (mr.used) {
        mr.estimated_m = (point_W(m.tag_b, m.p_Tb) - point_W(m.tag_a, m.p_Ta)).norm();
      } else {
        mr.why_unused = "tag " + std::to_string(mapped(m.tag_a) ? m.tag_b : m.tag_a) + " is not mapped";
      }
      report.measurements.push_back(mr);
    }
    for (const auto& m : P.coordinate_measurements) {
      MapBuildReport::MeasurementReport mr;
      mr.name = m.name;
      mr.distance = false;
      mr.measured_m = m.value_m;
      mr.sigma_m = m.sigma_m;
      mr.used = frame && mapped(m.tag);
      if (mr.used) {
        mr.estimated_m = m.direction_W.dot(point_W(m.tag, m.p_T));
      } else {
        mr.why_unused = !frame ? "the map frame is the first keyframe's (no pose prior or reference tag)"
                               : "tag " + std::to_string(m.tag) + " is not mapped";
      }
      report.measurements.push_back(mr);
    }
  }

  // 8. Map, covariance, report.
  TagMap map;
  map.bodies.push_back(MapBody{"map", true, {}});
  std::map<int, std::pair<double, int>> rms;  // id -> (sum sq, corners)
  for (int e : g.kfs) {
    for (int oi : g.epochs[static_cast<std::size_t>(e)].obs) {
      const internal::Obs& o = g.obs[static_cast<std::size_t>(oi)];
      if (!o.keep) continue;
      const double r = g.residual_rms_px(o, P.corner_sigma_px);
      rms[o.ro.id].first += r * r * 4;
      rms[o.ro.id].second += 4;
    }
  }
  // The tags' and the estimated extrinsics' covariance, the rig poses (and the rest) marginalised
  // (internal/marginal_covariance.hpp: what ceres::Covariance gives, at a fraction of its cost).
  internal::MarginalCovariance cov;
  std::set<int> cov_ok;
  std::vector<std::size_t> cams_cov;
  if (P.compute_covariance) {
    std::vector<const double*> blocks;
    for (const auto& [id, r] : rms) {
      if (id == P.reference_tag_id) continue;
      blocks.push_back(g.tags[id].q.data());
      blocks.push_back(g.tags[id].p.data());
    }
    // The extrinsics the solve estimated: their joint 6x6 block.
    for (std::size_t c = 1; c < g.cam_q.size(); ++c) {
      if (!problem->HasParameterBlock(g.cam_q[c].data()) || problem->IsParameterBlockConstant(g.cam_q[c].data()) ||
          problem->IsParameterBlockConstant(g.cam_p[c].data())) {
        continue;
      }
      cams_cov.push_back(c);
      blocks.push_back(g.cam_q[c].data());
      blocks.push_back(g.cam_p[c].data());
    }
    internal::MarginalCovarianceOptions copt;
    if (!blocks.empty()) cov = internal::marginal_covariance(*problem, blocks, copt);
    if (cov.ok()) {
      for (const auto& [id, r] : rms) cov_ok.insert(id);
      report.camera_extrinsics_covariance.assign(g.cam_q.size(), std::nullopt);
      for (std::size_t c : cams_cov) {
        Eigen::Matrix<double, 6, 6> C;
        C << cov.block(g.cam_q[c].data(), g.cam_q[c].data()), cov.block(g.cam_q[c].data(), g.cam_p[c].data()),
            cov.block(g.cam_p[c].data(), g.cam_q[c].data()), cov.block(g.cam_p[c].data(), g.cam_p[c].data());
        if (C.allFinite()) report.camera_extrinsics_covariance[c] = C;
      }
    }
  }
  double total_sq = 0;
  int total_n = 0;
  for (const auto& [id, tv] : g.tags) {
    TagReport tr;
    tr.id = id;
    tr.observations_seen = tv.seen;
    const auto it = rms.find(id);
    if (it != rms.end()) {
      tr.observations_used = it->second.second / 4;
      tr.reprojection_rms_px = std::sqrt(it->second.first / it->second.second);
      total_sq += it->second.first;
      total_n += it->second.second;
      MapTag mt;
      mt.id = id;
      mt.size_m = tv.size_m;
      mt.X_WT = internal::pose_of(tv.q, tv.p);
      mt.observations = tr.observations_used;
      mt.reprojection_rms_px = tr.reprojection_rms_px;
      if (id == P.reference_tag_id) {
        mt.rotation_sigma_rad.setZero();  // the gauge: exact by definition
        mt.position_sigma_m.setZero();
        mt.has_sigma = true;
      } else if (cov_ok.count(id)) {
        mt.rotation_sigma_rad = cov.block(tv.q.data(), tv.q.data()).diagonal().cwiseMax(0.0).cwiseSqrt();
        mt.position_sigma_m = cov.block(tv.p.data(), tv.p.data()).diagonal().cwiseMax(0.0).cwiseSqrt();
        mt.has_sigma = true;
      } else {
        ++report.tags_without_covariance;  // no estimate: the file gets no noise keys for it
      }
      map.bodies.front().tags.push_back(mt);
    }
    report.tags.push_back(tr);
  }
  report.reprojection_rms_px = total_n ? std::sqrt(total_sq / total_n) : 0.0;
  // A tag held by a prior that reprojects far worse than the map's tags contradicts its prior (a
  // wrong surveyed pose, or a map folded onto the prior): say so, never report it as a fit.
  {
    std::vector<double> all;
    for (const auto& tr : report.tags) {
      if (tr.observations_used > 0) all.push_back(tr.reprojection_rms_px);
    }
    if (!all.empty()) {
      std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2), all.end());
      const double median = all[all.size() / 2];
      for (const auto& b : P.bodies) {
        if (!b.prior) continue;
        for (const auto& bt : b.tags) {
          const auto tv = g.tags.find(bt.id);
          if (tv == g.tags.end() || tv->second.obs.empty()) continue;
          // Its views dropped by the gates (more than half of them), or kept but far worse than the rest.
          int kept = 0;
          for (int oi : tv->second.obs) kept += g.obs[static_cast<std::size_t>(oi)].keep ? 1 : 0;
          bool suspect = 2 * kept < static_cast<int>(tv->second.obs.size()) ||
                         std::count(disagreeing_priors.begin(), disagreeing_priors.end(), bt.id) > 0;
          for (const auto& tr : report.tags) {
            if (tr.id == bt.id && tr.observations_used > 0 && tr.reprojection_rms_px > P.prior_tag_min_px &&
                tr.reprojection_rms_px > P.prior_tag_warn_ratio * median) {
              suspect = true;
            }
          }
          if (suspect) report.suspect_prior_tags.push_back(bt.id);
        }
      }
    }
  }
  for (std::size_t b = 0; b < P.bodies.size() && b < g.body_x.size(); ++b) {
    if (g.body_known[b]) report.body_poses.emplace_back(P.bodies[b].name, internal::pose_of(g.body_x[b]));
  }
  for (std::size_t c = 0; c < ncam; ++c) report.camera_extrinsics.push_back(internal::pose_of(g.cam_q[c], g.cam_p[c]));
  if (report.odometry_links > 0) {
    // Time-weighted mean over the segments (all of equal length).
    report.gyro_bias_rad_s.setZero();
    for (int k = 0; k < g.odo.nseg; ++k) {
      report.gyro_bias_rad_s += g.odo.bias_of(k) / g.odo.nseg;
      report.gyro_bias_segments.emplace_back(g.odo.seg_t0 + from_seconds(k * g.odo.seg_len_s), g.odo.bias_of(k));
    }
  }
  for (int e : g.kfs) {
    const internal::Epoch& ep = g.epochs[static_cast<std::size_t>(e)];
    // Only keyframes in the final problem (by a kept view, or by odometry links alone): a placed
    // keyframe whose views were all gated out, and that no link holds, was not solved.
    if (ep.known && problem->HasParameterBlock(ep.x.data())) {
      report.keyframe_poses.emplace_back(ep.stamp, internal::pose_of(ep.x));
    }
  }
  if (report_out) *report_out = std::move(report);
  return map;
}

}  // namespace netpen::mapping
