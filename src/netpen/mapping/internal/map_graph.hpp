#pragma once
// The map builder's working state: epochs (one rig pose per capture stamp), the gated tag
// observations, the tag variables, the camera extrinsics as Ceres parameter blocks and the odometry
// chain. The builder's steps (keyframes.hpp, graph_init.hpp, map_problem.hpp) read and write it in
// place; the parameter blocks are the arrays below (Ceres holds pointers to them).
//
// Contract: obs[i].epoch indexes epochs, epochs[e].obs indexes obs, tags holds every id observed,
// kfs lists the keyframe epochs in time order. Quaternions are stored (x, y, z, w) (manifolds.hpp).
#include <array>
#include <functional>
#include <map>
#include <optional>
#include <tuple>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"
#include "netpen/mapping/internal/odometry_chain.hpp"
#include "netpen/mapping/internal/rig_observation.hpp"
#include "netpen/mapping/internal/tag_residual.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/vision/camera_model.hpp"

namespace netpen::mapping::internal {

struct Obs {
  int epoch = -1;
  RigObs ro;  // ro.X_WT unused here
  double quality = 0.0;
  bool keep = true;
};

struct Epoch {
  Time stamp = 0;
  std::vector<int> obs;
  bool keyframe = false;
  bool known = false;
  std::array<double, 7> x{0, 0, 0, 1, 0, 0, 0};  // X_WG: q (x,y,z,w), p
  std::optional<Eigen::Vector3d> up_rig;  // unit specific force
  double up_sigma_rad = 0;
  std::optional<double> depth_m;
};

struct TagVar {
  bool known = false;
  double size_m = 0.0;
  std::array<double, 4> q{0, 0, 0, 1};
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  std::vector<int> obs;  // keyframe observations
  int seen = 0;
};

Pose3 pose_of(const std::array<double, 4>& q, const Eigen::Vector3d& p);
Pose3 pose_of(const std::array<double, 7>& x);

// The shortest edge of a corner quad.
double min_edge_px(const std::array<Eigen::Vector2d, 4>& c);

struct MapGraph {
  std::vector<Epoch> epochs;
  std::vector<Obs> obs;
  std::map<int, TagVar> tags;
  std::vector<int> kfs;
  int anchor_epoch = -1;  // the keyframe held fixed when no reference tag sets the gauge

  const std::vector<vision::CameraModel>* cameras = nullptr;
  std::vector<Pose3> X_GC, X_CG;
  std::vector<std::array<double, 4>> cam_q;  // extrinsics blocks (X_GC)
  std::vector<Eigen::Vector3d> cam_p;

  OdometryChain odo;

  // Static bodies (MapBuilderParams::bodies, same index): pose blocks X_WB, placed or not. With
  // gauge_from_priors no block is held: the body priors set the gauge.
  std::vector<std::array<double, 7>> body_x;
  std::vector<bool> body_known;
  bool gauge_from_priors = false;

  // Sets cameras and the extrinsics (X_GC, X_CG, cam_q, cam_p) from them.
  void set_cameras(const std::vector<vision::CameraModel>& cams);
  // odo.link between two epochs.
  const std::optional<OdometryLink>& link_between(int ea, int eb);
  // Ideal-pixel corner RMS of o's tag at X_WT seen from the rig at X_WG (fixed extrinsics).
  double obs_rms(const Obs& o, const Pose3& X_WG, const Pose3& X_WT) const;
  // The map problem's residual functor for one observation.
  TagCornersResidual make_residual(const Obs& o) const;
  // Distorted-pixel corner RMS of o at the current parameter blocks (extrinsics included); +inf
  // behind the camera.
  double residual_rms_px(const Obs& o, double sigma_px) const;
};

// Prepared observations (corner whitening and IPPE candidates, which depend on the intrinsics only)
// by (capture stamp, camera, id, position in the frame), shared by the builds of one
// MapBuilder::build call (the calibration rounds of uncalibrated cameras, the final build).
struct PreparedObsCache {
  std::map<std::tuple<Time, int, int, std::size_t>, std::optional<RigObs>> entries;
};

// Steps 1-2 of the builder: one epoch per capture stamp (frames in stamp order, stable), the
// observations that pass the gates (camera index, id, Hamming, decision margin, lens, min_tag_size_px)
// prepared with both IPPE candidates, quality = min edge * min(ambiguity ratio, 10); epochs without
// a usable observation dropped unless g->odo.pose covers their stamp (set g->odo first). Counts frames, observations, observations_invalid, epochs in report.
// size_of gives each tag's edge.
// cache (optional): prepared observations are looked up there first and stored there.
void collect_observations(const SurveyRecording& rec, const MapBuilderParams& P,
                          const std::function<double(int)>& size_of, MapGraph* g, MapBuildReport* report,
                          PreparedObsCache* cache = nullptr);

}  // namespace netpen::mapping::internal
