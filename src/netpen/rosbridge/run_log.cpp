#include "netpen/rosbridge/run_log.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

#include "netpen/ros2msg/rosgraph_msgs.hpp"
#include "netpen/ros2msg/schema.hpp"

namespace netpen::rosbridge {

namespace gm = rm::geometry_msgs;

void validate(const McapLogOptions& o) {
  if (!std::isfinite(o.image_hz) || o.image_hz < 0) throw std::invalid_argument("mcap image_hz must be >= 0 (0 = no images)");
  if (!std::isfinite(o.diagnostics_hz) || o.diagnostics_hz < 0) {
    throw std::invalid_argument("mcap diagnostics_hz must be >= 0 (0 = none)");
  }
  if (o.zstd_level < 0 || o.zstd_level > 19) throw std::invalid_argument("mcap zstd_level must be 0..19 (0 = stored)");
}

void validate(const RunTopicOptions& o) {
  if (!std::isfinite(o.image_hz) || o.image_hz < 0) throw std::invalid_argument("image_hz must be >= 0 (0 = no images)");
  if (!std::isfinite(o.diagnostics_hz) || o.diagnostics_hz < 0) throw std::invalid_argument("diagnostics_hz must be >= 0 (0 = none)");
  if (!std::isfinite(o.water_density_kg_m3) || o.water_density_kg_m3 <= 0) throw std::invalid_argument("water_density_kg_m3 must be > 0");
  if (!std::isfinite(o.surface_pressure_pa) || o.surface_pressure_pa < 0) throw std::invalid_argument("surface_pressure_pa must be >= 0");
}

void McapTopicSink::write(const Topic& topic, std::span<const std::uint8_t> cdr, Time t) {
  auto ch = channels_.find(topic.name);
  if (ch == channels_.end()) {
    auto sc = schemas_.find(topic.type);
    if (sc == schemas_.end()) {
      sc = schemas_.emplace(std::string(topic.type), writer_.add_schema(topic.type, "ros2msg", topic.schema())).first;
    }
    ch = channels_.emplace(std::string(topic.name), writer_.add_channel(sc->second, topic.name, "cdr")).first;
  }
  const auto stamp = static_cast<std::uint64_t>(std::max<Time>(t, 0));
  writer_.write(ch->second, stamp, stamp, cdr);
}

std::vector<std::pair<std::string, Pose3>> installation_frames(const io::Installation& inst) {
  std::vector<std::pair<std::string, Pose3>> out;
  for (const std::string& name : inst.frames()) {
    if (name == "body") continue;  // the root: base_link itself
    out.emplace_back(name, inst.X_B(name));
  }
  return out;
}

// The reused messages of the per-step topics.
struct RosRunLog::Messages {
  rm::tf2_msgs::TFMessage tf_msg;
  rm::nav_msgs::Odometry odom_msg;
  gm::PoseWithCovarianceStamped pose_msg;
  gm::WrenchStamped wrench_msg;
  rm::std_msgs::Float64MultiArray thrusters_msg;
  rm::std_msgs::String state_msg;
  rm::sensor_msgs::Image image_msg;
  rm::sensor_msgs::CameraInfo info_msg;
  rm::sensor_msgs::Imu imu_msg;
  rm::sensor_msgs::FluidPressure pressure_msg;
};

namespace {

RunTopicOptions topic_options(const McapLogOptions& o) {
  RunTopicOptions t;
  t.image_hz = o.image_hz;
  t.diagnostics_hz = o.diagnostics_hz;
  return t;
}

mcap::WriterOptions writer_options(const McapLogOptions& o) {
  validate(o);
  mcap::WriterOptions w;
  w.compression = o.compression == mcap::Compression::kZstd && o.zstd_level == 0 ? mcap::Compression::kNone : o.compression;
  w.zstd_level = o.zstd_level > 0 ? o.zstd_level : 1;
  w.in_place = true;  // a run killed mid-way leaves run.mcap readable up to its last complete chunk
  return w;
}

rm::std_msgs::Header header(Time t, const char* frame) {
  rm::std_msgs::Header h;
  h.stamp = ros_time(t);
  h.frame_id = frame;
  return h;
}

gm::TransformStamped transform(Time t, const char* parent, const std::string& child, const Pose3& X) {
  gm::TransformStamped ts;
  ts.header = header(t, parent);
  ts.child_frame_id = child;
  ts.transform = to_ros_transform(X);
  return ts;
}

rm::std_msgs::ColorRGBA rgba(float r, float g, float b, float a) { return {r, g, b, a}; }

gm::Point ros_point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// The camera calibration as ROS's CameraInfo (REP-104: K, D, R = I, P = [K | 0]).
void fill_camera_info(const vision::CameraModel& cam, rm::sensor_msgs::CameraInfo& info) {
  const vision::CameraIntrinsics& in = cam.intrinsics();
  info.width = static_cast<std::uint32_t>(in.width_px);
  info.height = static_cast<std::uint32_t>(in.height_px);
  switch (in.model) {
    case vision::DistortionModel::kNone:
      info.distortion_model = "plumb_bob";
      info.d.assign(5, 0.0);
      break;
    case vision::DistortionModel::kPlumbBob:
      info.distortion_model = in.distortion.size() == 8 ? "rational_polynomial" : "plumb_bob";
      info.d = in.distortion;
      if (info.d.size() == 4) info.d.push_back(0.0);  // k3 = 0
      break;
    case vision::DistortionModel::kEquidistant:
      info.distortion_model = "equidistant";
      info.d = in.distortion;
      break;
  }
  info.k = {in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1};
  info.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.p = {in.fx, 0, in.cx, 0, 0, in.fy, in.cy, 0, 0, 0, 1, 0};
}

Time period_ns(double hz) { return hz > 0 ? std::max<Time>(1, static_cast<Time>(std::llround(1e9 / hz))) : 0; }

}  // namespace

namespace detail {
McapSinkHolder::McapSinkHolder(const std::filesystem::path& path, const McapLogOptions& options)
    : sink(path, writer_options(options)) {}
}  // namespace detail

McapRunLog::McapRunLog(const std::filesystem::path& path, McapScene scene, const McapLogOptions& options)
    : detail::McapSinkHolder(path, options), RosRunLog(std::move(scene), topic_options(options), sink) {}

RosRunLog::RosRunLog(McapScene scene, const RunTopicOptions& options, TopicSink& sink)
    : scene_(std::move(scene)), options_(options), sink_(sink), ch_(std::make_unique<Messages>()) {
  validate(options_);
  buf_.reserve(4096);
  Messages& c = *ch_;
  c.tf_msg.transforms.resize(2);
  c.tf_msg.transforms[0].header.frame_id = "map";
  c.tf_msg.transforms[0].child_frame_id = "odom";
  c.tf_msg.transforms[1].header.frame_id = "odom";
  c.tf_msg.transforms[1].child_frame_id = "base_link";
  c.pose_msg.header.frame_id = "map";
  c.wrench_msg.header.frame_id = "base_link";
  c.thrusters_msg.layout.dim.resize(1);
  c.thrusters_msg.layout.dim[0] = {"thruster M1..M6 (ArduSub vectored), normalised -1..1", 6, 6};
  c.thrusters_msg.data.resize(kThrusterCount);
  c.image_msg.header.frame_id = "camera0";
  c.image_msg.encoding = "mono8";
  if (!scene_.cameras.empty()) {
    fill_camera_info(scene_.cameras.front(), c.info_msg);
    c.info_msg.header.frame_id = "camera0";
  }
  c.imu_msg.header.frame_id = "imu";
  c.imu_msg.orientation_covariance[0] = -1.0;  // no orientation (sensor_msgs/Imu)
  c.pressure_msg.header.frame_id = "depth";
}

RosRunLog::~RosRunLog() = default;

template <class Msg>
void RosRunLog::put(const char* topic, const Msg& msg, Time t, bool latched) {
  rm::encode(msg, buf_);
  sink_.write(Topic{topic, Msg::kTypeName, &rm::schema_text<Msg>, latched}, buf_, t);
}

void RosRunLog::write_static(Time t) {
  rm::tf2_msgs::TFMessage tf;
  for (const auto& [name, X_BF] : scene_.frames_X_BF) {
    tf.transforms.push_back(transform(t, "base_link", name, sensor_in_base_link(X_BF)));
  }
  put("/tf_static", tf, t, /*latched=*/true);

  rm::visualization_msgs::MarkerArray ma;
  // Each marker is built as a value and appended when complete: a reference into ma.markers would
  // dangle as soon as the next marker is appended.
  auto marker = [&](const char* ns, int id, std::int32_t type) {
    rm::visualization_msgs::Marker m;
    m.header = header(t, "map");
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = rm::visualization_msgs::Marker::kAdd;
    m.scale = {1, 1, 1};
    return m;
  };
  if (scene_.net && !scene_.net->polygon_W_m.empty()) {
    // The net's outline: the top and bottom loops and a post at each vertex (LINE_LIST), and its
    // panels as translucent triangles.
    const auto& poly = scene_.net->polygon_W_m;
    const double top = scene_.net->top_depth_m, bottom = scene_.net->bottom_depth_m;
    auto P = [&](std::size_t i, double z) {
      const auto& v = poly[i % poly.size()];
      return ros_point(ned_to_enu(Eigen::Vector3d(v.x(), v.y(), z)));
    };
    rm::visualization_msgs::Marker lines = marker("net", 0, rm::visualization_msgs::Marker::kLineList);
    lines.scale = {0.02, 0, 0};
    lines.color = rgba(0.1f, 0.8f, 0.3f, 1.0f);
    rm::visualization_msgs::Marker panels = marker("net", 1, rm::visualization_msgs::Marker::kTriangleList);
    panels.color = rgba(0.1f, 0.8f, 0.3f, 0.25f);
    for (std::size_t i = 0; i < poly.size(); ++i) {
      for (const double z : {top, bottom}) {
        lines.points.push_back(P(i, z));
        lines.points.push_back(P(i + 1, z));
      }
      lines.points.push_back(P(i, top));
      lines.points.push_back(P(i, bottom));
      for (const auto& p : {P(i, top), P(i + 1, top), P(i + 1, bottom), P(i, top), P(i + 1, bottom), P(i, bottom)}) {
        panels.points.push_back(p);
      }
    }
    ma.markers.push_back(std::move(lines));
    ma.markers.push_back(std::move(panels));
  }
  if (scene_.map) {
    for (const mapping::MapTag& tag : scene_.map->all_tags()) {
      // The tag as a thin plate in its own frame (z = the tag's normal) and its id above it.
      const Pose3 X_ET = object_pose_ned_to_enu(tag.X_WT);
      rm::visualization_msgs::Marker plate = marker("tags", tag.id, rm::visualization_msgs::Marker::kCube);
      plate.pose = to_ros_pose(X_ET);
      plate.scale = {tag.size_m, tag.size_m, 0.005};
      plate.color = rgba(0.95f, 0.95f, 0.95f, 1.0f);
      rm::visualization_msgs::Marker text = marker("tag_ids", tag.id, rm::visualization_msgs::Marker::kTextViewFacing);
      text.pose = to_ros_pose(make_pose(Eigen::Matrix3d::Identity(), X_ET.translation() + Eigen::Vector3d(0, 0, tag.size_m)));
      text.scale = {0, 0, 0.08};
      text.color = rgba(1.0f, 0.9f, 0.2f, 1.0f);
      text.text = std::to_string(tag.id);
      ma.markers.push_back(std::move(plate));
      ma.markers.push_back(std::move(text));
    }
  }
  if (!ma.markers.empty()) put("/netpen/markers", ma, t, /*latched=*/true);
}

void RosRunLog::write_estimate(const NavState& nav) {
  if (!nav.valid) return;
  Messages& c = *ch_;
  fill_odometry(nav, c.odom_msg);
  put("/netpen/estimate", c.odom_msg, nav.stamp);
  const Pose3 X_MB = map_base_link(nav);
  const auto& tw = c.odom_msg.twist.twist;
  odom_.update(nav.stamp, X_MB, {tw.linear.x, tw.linear.y, tw.linear.z}, {tw.angular.x, tw.angular.y, tw.angular.z});
  c.tf_msg.transforms.resize(2);
  c.tf_msg.transforms[0].header.frame_id = "map";
  c.tf_msg.transforms[0].child_frame_id = "odom";
  c.tf_msg.transforms[1].header.frame_id = "odom";
  c.tf_msg.transforms[1].child_frame_id = "base_link";
  for (auto& ts : c.tf_msg.transforms) ts.header.stamp = ros_time(nav.stamp);
  c.tf_msg.transforms[0].transform = to_ros_transform(odom_.X_MO());
  c.tf_msg.transforms[1].transform = to_ros_transform(odom_.X_OB());
  put("/tf", c.tf_msg, nav.stamp);
}

void RosRunLog::write_tf_map_base(Time t, const Pose3& X_WB) {
  Messages& c = *ch_;
  c.tf_msg.transforms.resize(1);
  c.tf_msg.transforms[0].header.frame_id = "map";
  c.tf_msg.transforms[0].child_frame_id = "base_link";
  c.tf_msg.transforms[0].header.stamp = ros_time(t);
  c.tf_msg.transforms[0].transform = to_ros_transform(body_pose_ned_to_enu(X_WB));
  put("/tf", c.tf_msg, t);
}

void RosRunLog::write_truth(const NavState& truth) {
  fill_odometry(truth, ch_->odom_msg);
  put("/netpen/truth", ch_->odom_msg, truth.stamp);
}

void RosRunLog::write_localizer_pose(const RigPoseMeasurement& pose) {
  gm::PoseWithCovarianceStamped& m = ch_->pose_msg;
  m.header.stamp = ros_time(pose.capture_stamp);
  m.pose.pose = to_ros_pose(body_pose_ned_to_enu(pose.X_WG));
  m.pose.covariance = ros_pose_covariance(pose.covariance, pose.X_WG);
  put("/netpen/localizer/pose", m, pose.capture_stamp);
}

void RosRunLog::write_control(Time t, const Wrench4& tau_B, const ThrusterCommands& commands) {
  Messages& c = *ch_;
  c.wrench_msg.header.stamp = ros_time(t);
  c.wrench_msg.wrench = to_ros_wrench(tau_B);
  put("/netpen/wrench", c.wrench_msg, t);
  for (int i = 0; i < kThrusterCount; ++i) c.thrusters_msg.data[static_cast<std::size_t>(i)] = commands[static_cast<std::size_t>(i)];
  put("/netpen/thrusters", c.thrusters_msg, t);
}

void RosRunLog::write_mission_state(Time t, const char* state) {
  if (last_state_ == state) return;
  last_state_ = state;
  ch_->state_msg.data = state;
  put("/netpen/mission/state", ch_->state_msg, t);
}

void RosRunLog::write_event(Time t, const std::string& text) {
  rm::std_msgs::String msg;
  msg.data = text;
  put("/netpen/events", msg, t);
}

void RosRunLog::write_path(Time t, const planning::OffsetPath& path, double z_down_m) {
  rm::nav_msgs::Path p;
  p.header = header(t, "map");
  const std::vector<Eigen::Vector2d> pts = path.sample(0.25);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d& a = pts[i];
    const Eigen::Vector2d d = pts[(i + 1) % pts.size()] - a;
    const double yaw_ned = d.squaredNorm() > 0 ? std::atan2(d.y(), d.x()) : 0.0;  // direction of travel
    gm::PoseStamped& ps = p.poses.emplace_back();
    ps.header = p.header;
    const Eigen::Matrix3d R_WB = Eigen::AngleAxisd(yaw_ned, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    ps.pose = to_ros_pose(body_pose_ned_to_enu(make_pose(R_WB, Eigen::Vector3d(a.x(), a.y(), z_down_m))));
  }
  put("/netpen/path", p, t, /*latched=*/true);
}

void RosRunLog::count_detections(const DetectionFrame& frame) {
  ++frames_;
  if (!frame.tags.empty()) ++frames_with_tags_;
  tags_ += static_cast<long>(frame.tags.size());
}

void RosRunLog::write_image(const ImageFrame& image) {
  if (image.camera_index != 0 || !image_due(image.capture_stamp)) return;
  next_image_ = image.capture_stamp + period_ns(options_.image_hz);
  Messages& c = *ch_;
  const ImageU8& im = image.image;
  c.image_msg.header.stamp = ros_time(image.capture_stamp);
  c.image_msg.width = static_cast<std::uint32_t>(im.width);
  c.image_msg.height = static_cast<std::uint32_t>(im.height);
  c.image_msg.step = static_cast<std::uint32_t>(im.width);
  c.image_msg.data.assign(im.pixels.begin(), im.pixels.end());
  put("/camera/image_raw", c.image_msg, image.capture_stamp);
  if (!scene_.cameras.empty()) {
    c.info_msg.header.stamp = c.image_msg.header.stamp;
    put("/camera/camera_info", c.info_msg, image.capture_stamp);
  }
}

void RosRunLog::write_diagnostics(Time t, const onboard::NavigationStack* stack) {
  if (options_.diagnostics_hz <= 0 || t < next_diag_) return;
  next_diag_ = t + period_ns(options_.diagnostics_hz);
  namespace dm = rm::diagnostic_msgs;
  dm::DiagnosticArray a;
  a.header = header(t, "");
  auto status = [&](const char* name, std::uint8_t level, std::string message) -> dm::DiagnosticStatus& {
    dm::DiagnosticStatus& s = a.status.emplace_back();
    s.name = name;
    s.hardware_id = "netpen";
    s.level = level;
    s.message = std::move(message);
    return s;
  };
  auto kv = [](dm::DiagnosticStatus& s, const char* key, long long v) { s.values.push_back({key, std::to_string(v)}); };
  auto& det = status("netpen/detector", frames_ > 0 && frames_with_tags_ == 0 ? dm::DiagnosticStatus::kWarn : dm::DiagnosticStatus::kOk,
                     frames_with_tags_ > 0 || frames_ == 0 ? "ok" : "no tags detected yet");
  kv(det, "frames", frames_);
  kv(det, "frames_with_detections", frames_with_tags_);
  kv(det, "tags_detected", tags_);
  if (stack) {
    const auto& ls = stack->front_end().localizer().stats();
    auto& loc = status("netpen/localizer", dm::DiagnosticStatus::kOk, "ok");
    kv(loc, "frames", ls.frames);
    kv(loc, "frames_localized", ls.frames_localized);
    kv(loc, "frames_without_known_tags", ls.frames_without_known_tags);
    kv(loc, "frames_failed", ls.frames_failed);
    kv(loc, "tags_unknown", ls.tags_unknown);
    kv(loc, "tags_rejected", ls.tags_rejected);
    kv(loc, "tags_used", ls.tags_used);
    const onboard::Navigator& nav = stack->navigator();
    const auto& es = nav.ekf().stats();
    const bool init = nav.ekf().initialized();
    auto& ekf = status("netpen/ekf", init ? dm::DiagnosticStatus::kOk : dm::DiagnosticStatus::kWarn,
                       init ? "initialized" : "not initialized");
    for (int i = 0; i < estimation::kSensorCount; ++i) {
      const auto sensor = static_cast<estimation::Sensor>(i);
      const auto& ss = es.of(sensor);
      const std::string n = estimation::sensor_name(sensor);
      ekf.values.push_back({n + ".received", std::to_string(ss.received)});
      ekf.values.push_back({n + ".accepted", std::to_string(ss.accepted)});
      ekf.values.push_back({n + ".rejected_outlier", std::to_string(ss.rejected_outlier)});
      ekf.values.push_back({n + ".rejected_non_finite", std::to_string(ss.rejected_non_finite)});
    }
    kv(ekf, "resets", es.resets);
    kv(ekf, "initializations", es.initializations);
    kv(ekf, "rollbacks", es.rollbacks);
    const auto& ns = nav.stats();
    auto& st = status("netpen/stack", dm::DiagnosticStatus::kOk, planning::to_string(nav.mission().state()));
    kv(st, "poses_delivered", ns.poses_delivered);
    kv(st, "poses_dropped_queue_full", ns.poses_dropped_queue_full);
    kv(st, "control_steps", ns.control_steps);
    kv(st, "controller_resets", ns.controller_resets);
  }
  put("/diagnostics", a, t);
}

void RosRunLog::write_step(const onboard::ControlStep& s, const onboard::NavigationStack& stack) {
  write_estimate(s.nav);
  write_control(s.stamp, s.tau_B, s.commands);
  write_mission_state(s.stamp, planning::to_string(s.mission.state));
  if (s.mission.reference_valid && (!path_written_ || s.mission.state != path_state_)) {
    write_path(s.stamp, stack.navigator().mission().offset_path(), s.mission.reference.eta_d(2));
    path_written_ = true;
  }
  path_state_ = s.mission.state;
  write_diagnostics(s.stamp, &stack);
}

void RosRunLog::write_imu(const ImuSample& imu) {
  rm::sensor_msgs::Imu& m = ch_->imu_msg;
  m.header.stamp = ros_time(imu.stamp);
  m.angular_velocity = to_ros_vector(imu.gyro_rad_s);
  m.linear_acceleration = to_ros_vector(imu.accel_m_s2);
  put("/imu/data", m, imu.stamp);
}

void RosRunLog::write_clock(Time t) {
  rm::rosgraph_msgs::Clock c;
  c.clock = ros_time(t);
  put("/clock", c, t);
}

void RosRunLog::write_depth(const DepthSample& depth) {
  constexpr double kGravity_m_s2 = 9.80665;
  rm::sensor_msgs::FluidPressure& m = ch_->pressure_msg;
  m.header.stamp = ros_time(depth.stamp);
  m.fluid_pressure = options_.surface_pressure_pa + options_.water_density_kg_m3 * kGravity_m_s2 * depth.depth_m;
  put("/pressure", m, depth.stamp);
}

}  // namespace netpen::rosbridge
