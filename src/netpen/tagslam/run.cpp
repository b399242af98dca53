#include "netpen/tagslam/run.hpp"

#include <bzlib.h>
#include <unistd.h>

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

}  // namespace

mapping::MapBuilderParams project_params(const Project& pr, mapping::MapBuilderParams P, std::vector<std::string>* notes) {
  P.reference_tag_id = -1;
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
      for (int k = 0; k < 4; ++k) {
        t.corners_undistorted_px[static_cast<std::size_t>(k)] = cam.model.undistort_px(t.corners_px[static_cast<std::size_t>(k)]);
      }
      kept.push_back(t);
    }
    f.tags = std::move(kept);
  }
  out->frames = static_cast<int>(rec.frames.size());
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
  const mapping::SurveyRecording rec = project_recording(pr, bag, &r);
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
  r.read_s = std::chrono::duration<double>(t1 - t0).count();
  r.build_s = std::chrono::duration<double>(t2 - t1).count();
  return r;
}

}  // namespace netpen::tagslam
