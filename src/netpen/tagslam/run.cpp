#include "netpen/tagslam/run.hpp"

#include <bzlib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include "netpen/bag/bag_source.hpp"
#include "netpen/bag/typed_decode.hpp"
#include "netpen/core/frames.hpp"

namespace netpen::tagslam {

namespace {

// TagSLAM's board noise 0 means "as printed": taken as this (a residual needs a sigma).
constexpr double kRigidPositionSigma_m = 1e-4;
constexpr double kRigidRotationSigma_rad = 1e-4;

mapping::MapBuilderParams::PosePrior to_prior(const NoisyPose& np, const Pose3& X) {
  mapping::MapBuilderParams::PosePrior p;
  p.X = X;
  p.position_sigma_m = np.position_sigma_m.cwiseMax(kRigidPositionSigma_m * 1e-3);
  p.rotation_sigma_rad = np.rotation_sigma_rad.cwiseMax(kRigidRotationSigma_rad * 1e-3);
  return p;
}

// A bzip2 file decompressed to a temporary file, deleted with this object.
class TempBag {
 public:
  TempBag(const std::filesystem::path& bz2) {
    char name[] = "/tmp/netpen-tagslam-XXXXXX.bag";
    const int fd = mkstemps(name, 4);
    if (fd < 0) throw std::runtime_error(bz2.string() + ": cannot create a temporary file to decompress into");
    close(fd);
    path_ = name;
    std::FILE* in = std::fopen(bz2.c_str(), "rb");
    if (!in) throw std::runtime_error(bz2.string() + ": cannot open");
    std::FILE* out = std::fopen(path_.c_str(), "wb");
    int err = BZ_OK;
    BZFILE* bz = BZ2_bzReadOpen(&err, in, 0, 0, nullptr, 0);
    std::vector<char> buf(1 << 20);
    std::string what;
    while (err == BZ_OK) {
      const int n = BZ2_bzRead(&err, bz, buf.data(), static_cast<int>(buf.size()));
      if ((err == BZ_OK || err == BZ_STREAM_END) && n > 0) std::fwrite(buf.data(), 1, static_cast<std::size_t>(n), out);
    }
    if (err != BZ_STREAM_END) what = "bzip2 error " + std::to_string(err) + " (corrupt or truncated .bz2)";
    BZ2_bzReadClose(&err, bz);
    std::fclose(in);
    if (std::fclose(out) != 0 && what.empty()) what = "cannot write the temporary file";
    if (!what.empty()) {
      std::filesystem::remove(path_);
      throw std::runtime_error(bz2.string() + ": " + what);
    }
  }
  ~TempBag() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

bool is_bzip2(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  char m[3] = {};
  f.read(m, 3);
  return f && m[0] == 'B' && m[1] == 'Z' && m[2] == 'h';
}

// The rig's odometry: its moving body's odom_topic, as rig poses X_OG = O T_body_odom^-1 (so that
// X_OG(a)^-1 X_OG(b) = T O_a^-1 O_b T^-1, TagSLAM's body increment), paired with the frames
// (approximate sync: one message per frame within the window, in order, is taken as paired
// upstream; otherwise each frame takes the nearest unused message; either way restamped to the
// frame. Without it the messages keep their own stamps and the builder interpolates at each
// frame), each increment with TagSLAM's noise (OdomSpec).
void read_rig_odometry(const Project& pr, bag::BagSource& b, const std::filesystem::path& bag_path,
                       mapping::SurveyRecording& rec, RunResult* out, double max_pair_s) {
  const BodySpec* rig = pr.cameras.empty() ? nullptr : pr.body(pr.cameras.front().rig_body);
  for (const BodySpec& bd : pr.bodies) {
    if (bd.odom && &bd != rig) {
      out->notes.push_back(pr.tagslam_yaml.string() + ":" + std::to_string(bd.odom->line) + ": bodies." + bd.name +
                           ".odom_topic: not read (netpen uses the odometry of the camera rig only)");
    }
  }
  for (const BodySpec& bd : pr.bodies) {
    if (bd.fake_odom() && !bd.is_static && &bd != rig) {
      out->notes.push_back(pr.tagslam_yaml.string() + ":" + std::to_string(bd.fake_odom_line) + ": bodies." + bd.name +
                           ": fake odometry not used (netpen uses the camera rig's only)");
    }
  }
  if (rig && !rig->odom && rig->fake_odom()) {
    // TagSLAM's fake odometry: the rig held still between consecutive frames, within the noises.
    std::vector<Time> stamps;
    for (const auto& f : rec.frames) stamps.push_back(f.capture_stamp);
    std::sort(stamps.begin(), stamps.end());
    stamps.erase(std::unique(stamps.begin(), stamps.end()), stamps.end());
    for (std::size_t k = 0; k < stamps.size(); ++k) {
      mapping::RigOdometrySample s;
      s.stamp = stamps[k];
      if (k > 0) {
        s.rotation_sigma_rad = rig->fake_odom_rotation_noise_rad;
        s.position_sigma_m = rig->fake_odom_translation_noise_m;
      }
      rec.rig_odometry.push_back(s);
    }
    out->notes.push_back(pr.tagslam_yaml.string() + ":" + std::to_string(rig->fake_odom_line) + ": bodies." + rig->name +
                         ": fake odometry, a zero-motion link between consecutive frames (" +
                         std::to_string(stamps.size()) + " frames)");
    return;
  }
  if (rig && rig->odom && rig->fake_odom()) {
    out->notes.push_back(pr.tagslam_yaml.string() + ":" + std::to_string(rig->fake_odom_line) + ": bodies." + rig->name +
                         ": fake odometry not used: the body has odom_topic (TagSLAM fakes only frames without a "
                         "message; netpen interpolates the messages instead)");
  }
  if (!rig || !rig->odom) return;
  const OdomSpec& os = *rig->odom;
  const std::string where = pr.tagslam_yaml.string() + ":" + std::to_string(os.line) + ": bodies." + rig->name +
                            ".odom_topic";
  const bag::TopicInfo* topic = nullptr;
  for (const auto& t : b.topics()) {
    if (t.topic == os.topic) topic = &t;
  }
  if (!topic) throw std::runtime_error(where + ": the bag " + bag_path.string() + " has no topic " + os.topic);
  if (bag::kind_of(*topic) != bag::MessageKind::kOdometry) {
    throw std::runtime_error(where + ": topic " + os.topic + " is " + topic->type + ", not nav_msgs/Odometry");
  }
  std::vector<std::pair<Time, Pose3>> odo;
  std::vector<std::string> bad;
  b.read({os.topic}, [&](const bag::BagMessage& m) {
    bag::BagOdometry o;
    std::string error;
    if (!bag::decode_odometry(m, o, error)) {
      bad.push_back(os.topic + " @ " + std::to_string(m.log_time_ns) + ": " + error);
      return;
    }
    if (!os.frame_id.empty() && o.child_frame_id != os.frame_id) {
      bad.push_back(os.topic + " @ " + std::to_string(m.log_time_ns) + ": child_frame_id '" + o.child_frame_id +
                    "', not the body's odom_frame_id '" + os.frame_id + "'");
      return;
    }
    odo.emplace_back(o.stamp, make_pose(o.q_frame_child.toRotationMatrix(), o.p_frame_child_m));
  });
  if (!bad.empty() || !b.problems().empty()) {
    std::string msg = bag_path.string() + ": " + std::to_string(bad.size() + b.problems().size()) +
                      " problem(s) reading the odometry (" + where + "):";
    for (const auto& p : b.problems()) msg += "\n  " + p;
    for (const auto& x : bad) msg += "\n  " + x;
    throw std::runtime_error(msg);
  }
  std::stable_sort(odo.begin(), odo.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
  out->odometry_messages = static_cast<int>(odo.size());
  std::vector<std::pair<Time, Pose3>> seq;  // (stamp, O) in the order the increments are taken
  std::string pairing;
  if (pr.use_approximate_sync) {
    std::vector<Time> stamps;
    for (const auto& f : rec.frames) stamps.push_back(f.capture_stamp);
    std::sort(stamps.begin(), stamps.end());
    stamps.erase(std::unique(stamps.begin(), stamps.end()), stamps.end());
    const Time max_pair = from_seconds(max_pair_s);
    auto gap = [](Time a, Time c) { return a > c ? a - c : c - a; };
    // One message per frame, each within the window of its frame in order: the two streams were
    // paired upstream (TagSLAM's test_22: "approx-synced to 4 Hz with detector", the odometry 0.2-0.4 s
    // behind its frame), and TagSLAM's graph holds exactly those pairs (its rig increments equal the
    // odometry's, paired in order, to 1e-4 rad in most steps); take them as they are.
    bool one_to_one = odo.size() == stamps.size();
    for (std::size_t k = 0; one_to_one && k < stamps.size(); ++k) one_to_one = gap(odo[k].first, stamps[k]) <= max_pair;
    if (one_to_one) {
      for (std::size_t k = 0; k < stamps.size(); ++k) seq.emplace_back(stamps[k], odo[k].second);
      pairing = "one message per frame, paired in order";
    } else {
      // Otherwise each frame the nearest unused message after the last one paired, within the window.
      std::size_t j = 0;
      for (Time t : stamps) {
        while (j + 1 < odo.size() && gap(odo[j + 1].first, t) <= gap(odo[j].first, t)) ++j;
        if (j >= odo.size()) break;
        if (gap(odo[j].first, t) <= max_pair) {
          seq.emplace_back(t, odo[j].second);
          ++j;
        } else if (odo[j].first < t) {
          ++j;  // too old for this frame, and for every later one
        }
      }
      pairing = "each frame the nearest unused message";
    }
    out->odometry_paired = static_cast<int>(seq.size());
  } else {
    seq = odo;
  }
  const Pose3 T_inv = os.T_body_odom.inverse();
  const bool fixed = os.translation_noise_m > 0 && os.rotation_noise_rad > 0;
  Eigen::Vector3d v_prev = Eigen::Vector3d::Zero(), w_prev = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < seq.size(); ++k) {
    mapping::RigOdometrySample s;
    s.stamp = seq[k].first;
    s.X_OG = seq[k].second * T_inv;
    if (k > 0) {
      if (fixed) {
        s.rotation_sigma_rad = os.rotation_noise_rad;
        s.position_sigma_m = os.translation_noise_m;
      } else {
        // TagSLAM's adaptive noise: how far the increment departs from the last one's constant
        // velocity, within [min, max] * dt^2 of the acceleration bounds.
        const Pose3 d = rec.rig_odometry.back().X_OG.inverse() * s.X_OG;
        const double dt = std::max(to_seconds(s.stamp - rec.rig_odometry.back().stamp), 1e-3);
        const Eigen::AngleAxisd aa(d.linear());
        const Eigen::Vector3d dx = d.translation(), da = aa.angle() * aa.axis();
        const double dpos = (dx - v_prev * dt).norm(), dang = (da - w_prev * dt).norm();
        v_prev = dx / dt;
        w_prev = da / dt;
        s.position_sigma_m = std::clamp(dpos, os.acceleration_noise_min * dt * dt, os.acceleration_noise_max * dt * dt);
        s.rotation_sigma_rad =
            std::clamp(dang, os.angular_acceleration_noise_min * dt * dt, os.angular_acceleration_noise_max * dt * dt);
      }
    }
    rec.rig_odometry.push_back(s);
  }
  out->notes.push_back(where + ": " + std::to_string(odo.size()) + " odometry message(s) read" +
                       (pr.use_approximate_sync ? ", " + std::to_string(seq.size()) + " paired with a frame (approximate sync: " +
                                                      pairing + ")"
                                                : " (at their own stamps, interpolated at each frame)") +
                       (fixed ? "" : "; adaptive noise from the acceleration bounds"));
}

}  // namespace

mapping::MapBuilderParams project_params(const Project& pr, mapping::MapBuilderParams P, std::vector<std::string>* notes) {
  P.reference_tag_id = -1;
  // The Hamming limits are TagSLAM's, applied per body by project_recording; the corner noise is the project's.
  P.max_hamming = pr.max_hamming_distance;
  P.corner_sigma_px = pr.pixel_noise_px;
  P.use_gravity_prior = false;  // no IMU in a TagSLAM project
  P.use_depth_prior = false;
  P.tag_sizes_m.clear();
  std::set<int> listed;
  for (const auto& b : pr.bodies) {
    for (const auto& t : b.tags) {
      P.tag_sizes_m.emplace_back(t.id, pr.tag_size(t.id));
      listed.insert(t.id);
    }
  }
  if (const BodySpec* d = pr.body(pr.default_body)) P.default_tag_size_m = d->default_tag_size_m;
  P.bodies.clear();
  bool any_prior = false;
  for (const auto& b : pr.bodies) {
    if (!b.is_static) continue;
    mapping::MapBuilderParams::StaticBody sb;
    sb.name = b.name;
    if (b.pose) sb.prior = to_prior(*b.pose, object_pose_enu_to_ned(b.pose->X));
    for (const auto& t : b.tags) {
      if (!t.pose) continue;
      NoisyPose np = *t.pose;
      if (b.board) {
        // A printed board: its tags do not move relative to each other.
        for (int i = 0; i < 3; ++i) {
          if (!(np.position_sigma_m[i] > 0)) np.position_sigma_m[i] = kRigidPositionSigma_m;
          if (!(np.rotation_sigma_rad[i] > 0)) np.rotation_sigma_rad[i] = kRigidRotationSigma_rad;
        }
      }
      sb.tags.push_back({t.id, to_prior(np, np.X)});
    }
    // A body pose ties nothing without a tag pose in it; one tag pose in a free body neither.
    if (sb.tags.empty() || (!sb.prior && sb.tags.size() < 2)) {
      if (b.pose && sb.tags.empty() && notes) {
        notes->push_back(pr.tagslam_yaml.string() + ":" + std::to_string(b.line) + ": bodies." + b.name +
                         ": a pose prior but no tag with a pose in the body: the prior ties nothing");
      }
      continue;
    }
    any_prior = any_prior || sb.prior.has_value();
    P.bodies.push_back(std::move(sb));
  }
  if (!any_prior && notes) {
    notes->push_back(pr.tagslam_yaml.string() +
                     ": no static body with a pose prior: the map's frame is the first keyframe's rig pose");
  }
  // Surveyed measurements: points in the tags' frames (the same as TagSLAM's), directions from the
  // project's world frame E (ENU) into netpen's map frame (NED), as the priors.
  P.distance_measurements.clear();
  P.coordinate_measurements.clear();
  for (const DistanceSpec& d : pr.distances) {
    mapping::MapBuilderParams::DistanceMeasurement m;
    m.name = d.name;
    m.tag_a = d.a.tag;
    m.tag_b = d.b.tag;
    m.p_Ta = tag_point_in_tag(d.a, pr.tag_size(d.a.tag));
    m.p_Tb = tag_point_in_tag(d.b, pr.tag_size(d.b.tag));
    m.distance_m = d.distance_m;
    m.sigma_m = d.noise_m;
    P.distance_measurements.push_back(m);
  }
  for (const CoordinateSpec& c : pr.coordinates) {
    mapping::MapBuilderParams::CoordinateMeasurement m;
    m.name = c.name;
    m.tag = c.point.tag;
    m.p_T = tag_point_in_tag(c.point, pr.tag_size(c.point.tag));
    m.direction_W = enu_to_ned(c.direction_E);
    m.value_m = c.length_m;
    m.sigma_m = c.noise_m;
    P.coordinate_measurements.push_back(m);
  }
  const std::size_t n = pr.cameras.size();
  P.extrinsics_priors.assign(n, std::nullopt);
  P.uncalibrated_cameras.clear();
  for (std::size_t c = 1; c < n; ++c) {
    const CameraSpec& cs = pr.cameras[c];
    if (!cs.X_rig_cam) {
      P.uncalibrated_cameras.push_back(static_cast<int>(c));
      continue;
    }
    mapping::MapBuilderParams::ExtrinsicsPrior ep;
    ep.X_GC = *cs.X_rig_cam;
    // The file's R acts on [position, rotation]; netpen's residual is [rotation, position].
    ep.sqrt_information.leftCols<3>() = cs.sqrt_information.rightCols<3>();
    ep.sqrt_information.rightCols<3>() = cs.sqrt_information.leftCols<3>();
    P.extrinsics_priors[c] = ep;
  }
  P.optimize_extrinsics = n > 1;
  return P;
}

mapping::SurveyRecording project_recording(const Project& pr, const std::filesystem::path& bag_path, RunResult* out,
                                          double odometry_max_pair_s) {
  std::optional<TempBag> tmp;
  std::filesystem::path path = bag_path;
  if (is_bzip2(bag_path)) {
    tmp.emplace(bag_path);
    path = tmp->path();
    out->notes.push_back(bag_path.string() + ": a bzip2-compressed bag, decompressed to a temporary file for reading");
  }
  std::unique_ptr<bag::BagSource> b;
  try {
    b = bag::open_bag(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(bag_path.string() + ": " + e.what());
  }
  std::vector<std::string> topics;
  for (const auto& c : pr.cameras) topics.push_back(c.tagtopic);
  std::vector<std::string> skipped;
  mapping::SurveyRecording rec;
  try {
    rec.frames = bag::read_detection_frames(*b, topics, skipped);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + " (the tagtopic of " + pr.cameras_yaml.string() + ")");
  }
  const auto problems = b->problems();
  if (!problems.empty() || !skipped.empty()) {
    std::string msg = bag_path.string() + ": " + std::to_string(problems.size() + skipped.size()) +
                      " problem(s) reading the bag:";
    for (const auto& p : problems) msg += "\n  " + p;
    for (const auto& s : skipped) msg += "\n  " + s;
    throw std::runtime_error(msg);
  }
  for (const auto& c : pr.cameras) rec.cameras.push_back(c.model);
  // Moving bodies other than the rig hold tags netpen cannot map; so does no body at all.
  std::map<int, const BodySpec*> body_of;
  std::set<Time> squash_t;
  for (const auto& s : pr.squash) squash_t.insert(s.stamp);
  for (auto& f : rec.frames) {
    const CameraSpec& cam = pr.cameras[static_cast<std::size_t>(f.camera_index)];
    const BodySpec* rig = pr.body(cam.rig_body);
    std::vector<TagObservation> kept;
    for (auto& t : f.tags) {
      ++out->detections;
      for (const auto& r : pr.remaps) {
        if (r.id == t.id && f.capture_stamp >= r.start && f.capture_stamp <= r.end &&
            (r.camera.empty() || r.camera == cam.name)) {
          t.id = r.remap_id;
          ++out->detections_remapped;
          break;
        }
      }
      bool drop = false;
      if (squash_t.count(f.capture_stamp)) {
        for (const auto& s : pr.squash) {
          if (s.stamp != f.capture_stamp) continue;
          for (int id : s.tags) drop = drop || id == t.id;
        }
      }
      for (const auto& bd : pr.bodies) {
        if (!bd.is_static && &bd != rig) continue;
        for (int id : bd.ignore_tags) drop = drop || id == t.id;
      }
      const BodySpec* owner = pr.body_of_tag(t.id);
      if (!owner || !owner->is_static) drop = true;
      if (drop) {
        ++out->detections_ignored;
        continue;
      }
      // TagSLAM's Hamming limits: the project's, and the owning body's for its tags.
      if (t.hamming > pr.max_hamming_distance || t.hamming > owner->max_hamming_distance) {
        ++out->detections_over_hamming;
        continue;
      }
      for (int k = 0; k < 4; ++k) {
        t.corners_undistorted_px[static_cast<std::size_t>(k)] = cam.model.undistort_px(t.corners_px[static_cast<std::size_t>(k)]);
      }
      kept.push_back(t);
    }
    f.tags = std::move(kept);
  }
  out->frames = static_cast<int>(rec.frames.size());
  read_rig_odometry(pr, *b, bag_path, rec, out, odometry_max_pair_s);
  if (out->detections_over_hamming > 0) {
    out->notes.push_back(std::to_string(out->detections_over_hamming) +
                         " detection(s) dropped over the Hamming limit (max_hamming_distance: the project's, its body's)");
  }
  if (out->detections_ignored > 0) {
    out->notes.push_back(std::to_string(out->detections_ignored) +
                         " detection(s) ignored (ignore_tags, squash, a tag on no body or on a moving body)");
  }
  return rec;
}

RunResult run_project(const Project& pr, const std::filesystem::path& bag, const mapping::MapBuilderParams& base) {
  RunResult r;
  r.notes = pr.notes;
  const auto t0 = std::chrono::steady_clock::now();
  mapping::SurveyRecording rec = project_recording(pr, bag, &r, base.odometry.pose_max_gap_s);
  const mapping::MapBuilderParams P = project_params(pr, base, &r.notes);
  const auto t1 = std::chrono::steady_clock::now();
  r.map = mapping::MapBuilder(P).build(rec, &r.report);
  r.X_rig_cam = r.report.camera_extrinsics;
  // The rig trajectory: the graph's rig poses (with the TagSLAM configuration every epoch is a
  // keyframe, as every frame is a pose in TagSLAM's graph); the world frame changes, the rig frame stays TagSLAM's.
  for (const auto& [t, X] : r.report.keyframe_poses) {
    r.X_E_rig.emplace_back(t, make_pose(R_EW() * X.linear(), R_EW() * X.translation()));
  }
  for (const auto& [name, X] : r.report.body_poses) r.X_E_body.emplace_back(name, object_pose_ned_to_enu(X));
  const auto t2 = std::chrono::steady_clock::now();
  r.recording = std::move(rec);
  r.read_s = std::chrono::duration<double>(t1 - t0).count();
  r.build_s = std::chrono::duration<double>(t2 - t1).count();
  return r;
}

}  // namespace netpen::tagslam
