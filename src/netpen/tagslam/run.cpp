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

#include "netpen/bag/approximate_sync.hpp"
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

// One nav_msgs/Odometry message: its pose O of child_frame_id, header stamp and log (arrival) time.
struct OdomMessage {
  Time log_time = 0;
  Time stamp = 0;
  Pose3 O = Pose3::Identity();
};

// Every message of an odometry topic, in log-time order. Throws naming `where` (the topic missing from
// the bag, of another type, a message that cannot be decoded or names another child frame).
std::vector<OdomMessage> read_odometry_topic(bag::BagSource& b, const std::filesystem::path& bag_path, const OdomSpec& os,
                                             const std::string& where) {
  const bag::TopicInfo* topic = nullptr;
  for (const auto& t : b.topics()) {
    if (t.topic == os.topic) topic = &t;
  }
  if (!topic) throw std::runtime_error(where + ": the bag " + bag_path.string() + " has no topic " + os.topic);
  if (bag::kind_of(*topic) != bag::MessageKind::kOdometry) {
    throw std::runtime_error(where + ": topic " + os.topic + " is " + topic->type + ", not nav_msgs/Odometry");
  }
  std::vector<OdomMessage> odo;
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
    odo.push_back({m.log_time_ns, o.stamp, make_pose(o.q_frame_child.toRotationMatrix(), o.p_frame_child_m)});
  });
  if (!bad.empty() || !b.problems().empty()) {
    std::string msg = bag_path.string() + ": " + std::to_string(bad.size() + b.problems().size()) +
                      " problem(s) reading the odometry (" + where + "):";
    for (const auto& p : b.problems()) msg += "\n  " + p;
    for (const auto& x : bad) msg += "\n  " + x;
    throw std::runtime_error(msg);
  }
  return odo;
}

std::string odom_where(const Project& pr, const BodySpec& bd) {
  return pr.tagslam_yaml.string() + ":" + std::to_string(bd.odom->line) + ": bodies." + bd.name + ".odom_topic";
}

// TagSLAM's use_approximate_sync: its bag player feeds every tag topic (the cameras, in order) and every
// moving body's odom_topic, in log-time order, to one approximate-time synchroniser
// (bag/approximate_sync.hpp) and processes only the sets it returns, each at the stamp of its first tag
// message (camera 0's). So: the frames of a set are restamped to that stamp, the rig odometry message of
// the set gives the rig pose there, and the frames and messages of no set are dropped. Returns the rig's
// (stamp, O) in order (empty without rig odometry).
std::vector<std::pair<Time, Pose3>> approximate_sync(const Project& pr, bag::BagSource& b,
                                                     const std::filesystem::path& bag_path, mapping::SurveyRecording& rec,
                                                     const BodySpec* rig, const std::vector<OdomMessage>& rig_odo,
                                                     RunResult* out) {
  struct Event {
    Time log_time;
    int stream;
    std::size_t index;  // into rec.frames, or into the stream's odometry messages
    Time stamp;
  };
  const int cameras = static_cast<int>(pr.cameras.size());
  std::vector<Event> ev;
  for (std::size_t i = 0; i < rec.frames.size(); ++i) {
    ev.push_back({rec.frames[i].delivery_stamp, rec.frames[i].camera_index, i, rec.frames[i].capture_stamp});
  }
  int streams = cameras, rig_stream = -1;
  for (const BodySpec& bd : pr.bodies) {
    if (bd.is_static || !bd.odom) continue;
    std::vector<OdomMessage> other;  // another moving body's messages: read only to take part in the sync
    if (&bd != rig) other = read_odometry_topic(b, bag_path, *bd.odom, odom_where(pr, bd));
    const std::vector<OdomMessage>& msgs = &bd == rig ? rig_odo : other;
    if (&bd == rig) rig_stream = streams;
    for (std::size_t i = 0; i < msgs.size(); ++i) ev.push_back({msgs[i].log_time, streams, i, msgs[i].stamp});
    ++streams;
  }
  if (streams < 2) return {};  // one stream: every message is its own set
  // Ties in log time in the synchroniser's topic order (tags, then odometry), then in file order.
  std::stable_sort(ev.begin(), ev.end(), [](const Event& a, const Event& c) {
    return a.log_time != c.log_time ? a.log_time < c.log_time : a.stream < c.stream;
  });
  bag::ApproximateSyncParams sp;
  sp.queue_size = static_cast<std::size_t>(pr.sync_queue_size);
  bag::ApproximateSync sync(streams, sp);
  std::vector<bag::ApproximateSync::Set> sets;
  for (std::size_t e = 0; e < ev.size(); ++e) {
    // Ids are event indices: each names its stream's message.
    for (auto& s : sync.add(ev[e].stream, ev[e].stamp, e)) sets.push_back(std::move(s));
  }
  std::vector<DetectionFrame> kept;
  std::vector<std::pair<Time, Pose3>> seq;
  for (const auto& s : sets) {
    const Time t = s.stamps[0];
    for (int k = 0; k < cameras; ++k) {
      DetectionFrame f = rec.frames[ev[s.ids[static_cast<std::size_t>(k)]].index];
      f.capture_stamp = t;
      kept.push_back(std::move(f));
    }
    if (rig_stream >= 0) seq.emplace_back(t, rig_odo[ev[s.ids[static_cast<std::size_t>(rig_stream)]].index].O);
  }
  out->notes.push_back("approximate sync (TagSLAM's use_approximate_sync: ROS ApproximateTime over " +
                       std::to_string(cameras) + " tag topic(s) and " + std::to_string(streams - cameras) +
                       " odometry topic(s), queue " + std::to_string(sp.queue_size) + "): " + std::to_string(sets.size()) +
                       " set(s); " + std::to_string(rec.frames.size() - kept.size()) + " of " +
                       std::to_string(rec.frames.size()) + " detection message(s) in no set, dropped" +
                       (sync.dropped_by_queue() ? "; " + std::to_string(sync.dropped_by_queue()) + " over the queue" : ""));
  out->frames_unsynced = static_cast<int>(rec.frames.size() - kept.size());
  rec.frames = std::move(kept);
  return seq;
}

// The rig's odometry: its moving body's odom_topic, as rig poses X_OG = O T_body_odom^-1 (so that
// X_OG(a)^-1 X_OG(b) = T O_a^-1 O_b T^-1, TagSLAM's body increment), each increment with TagSLAM's noise
// (OdomSpec). With approximate sync the messages are those of the synchroniser's sets, at the sets'
// stamps (approximate_sync); without it they keep their own stamps and the builder interpolates at each
// frame. Also TagSLAM's fake odometry.
void read_rig_odometry(const Project& pr, bag::BagSource& b, const std::filesystem::path& bag_path,
                       mapping::SurveyRecording& rec, RunResult* out) {
  const BodySpec* rig = pr.cameras.empty() ? nullptr : pr.body(pr.cameras.front().rig_body);
  for (const BodySpec& bd : pr.bodies) {
    if (bd.odom && &bd != rig) {
      out->notes.push_back(pr.tagslam_yaml.string() + ":" + std::to_string(bd.odom->line) + ": bodies." + bd.name +
                           ".odom_topic: not used (netpen uses the odometry of the camera rig only)" +
                           (pr.use_approximate_sync ? "; its messages take part in the approximate sync" : ""));
    }
  }
  for (const BodySpec& bd : pr.bodies) {
    if (bd.fake_odom() && !bd.is_static && &bd != rig) {
      out->notes.push_back(pr.tagslam_yaml.string() + ":" + std::to_string(bd.fake_odom_line) + ": bodies." + bd.name +
                           ": fake odometry not used (netpen uses the camera rig's only)");
    }
  }
  std::vector<OdomMessage> odo;
  if (rig && rig->odom) {
    odo = read_odometry_topic(b, bag_path, *rig->odom, odom_where(pr, *rig));
    out->odometry_messages = static_cast<int>(odo.size());
  }
  std::vector<std::pair<Time, Pose3>> seq;  // (stamp, O) in the order the increments are taken
  if (pr.use_approximate_sync) {
    seq = approximate_sync(pr, b, bag_path, rec, rig, odo, out);
    out->odometry_paired = static_cast<int>(seq.size());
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
  if (!pr.use_approximate_sync) {
    std::stable_sort(odo.begin(), odo.end(), [](const auto& a, const auto& c) { return a.stamp < c.stamp; });
    for (const auto& m : odo) seq.emplace_back(m.stamp, m.O);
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
  out->notes.push_back(odom_where(pr, *rig) + ": " + std::to_string(odo.size()) + " odometry message(s) read" +
                       (pr.use_approximate_sync ? ", " + std::to_string(seq.size()) + " in the approximate sync's sets"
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

mapping::SurveyRecording project_recording(const Project& pr, const std::filesystem::path& bag_path, RunResult* out) {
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
  read_rig_odometry(pr, *b, bag_path, rec, out);
  out->frames = static_cast<int>(rec.frames.size());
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
  mapping::SurveyRecording rec = project_recording(pr, bag, &r);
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
