// netpen detect: the AprilTag front end on real images, folders of images, video or the image topic of a
// ROS 1 / ROS 2 MCAP bag, frame by frame.
// Prints the detections (and, with a calibration and a tag size, each tag's pose with its
// ambiguity) as text or as JSON Lines (one object per frame, then one summary object).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "bag_listing.hpp"
#include "commands.hpp"
#include "netpen/bag/image_convert.hpp"
#include "netpen/bag/typed_decode.hpp"
#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/vision/camera_model.hpp"
#include "netpen/vision/tag_detector.hpp"
#include "netpen/vision/tag_pose.hpp"

namespace netpen::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct DetectOpts {
  std::string input;
  std::string camera;
  std::string kalibr_camera = "cam0";
  std::string config;
  std::optional<double> tag_size_m;
  std::optional<std::string> family;
  std::optional<double> decimate;
  bool json = false;
  std::string topic;              // bag input: the image topic
  std::string camera_info_topic;  // bag input: calibration from this topic's first message
  bool list = false;              // bag input: list the bag's topics and stop
};

bool is_image_path(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".pnm", ".bmp", ".tif", ".tiff", ".webp"}) {
    if (ext == e) return true;
  }
  return false;
}

json corners_json(const std::array<Eigen::Vector2d, 4>& c) {
  json a = json::array();
  for (const auto& p : c) a.push_back({p.x(), p.y()});
  return a;
}

json pose_json(const vision::TagPoseSolution& s) {
  const Eigen::Quaterniond q(s.X_CT.linear());
  const Eigen::Vector3d t = s.X_CT.translation();
  return {{"translation_m", {t.x(), t.y(), t.z()}},
          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}},
          {"reprojection_rms_px", s.reprojection_rms_px}};
}

class Runner {
 public:
  Runner(const DetectOpts& o, vision::TagDetector detector, std::optional<vision::CameraModel> camera,
         vision::TagPoseParams pose_params)
      : o_(o), detector_(std::move(detector)), camera_(std::move(camera)), pose_params_(pose_params) {}

  // Detects (and, when asked, estimates poses) in one frame and prints the result. Video frames go
  // through TagDetector::track (region-of-interest tracking when the config enables it); single
  // images and folders, whose images need not be consecutive, through detect().
  void frame(const cv::Mat& image, const std::string& source, std::optional<double> video_ms) {
    if (camera_ && !image.empty()) {
      try {
        camera_->check_image_size(image.cols, image.rows);
      } catch (const std::invalid_argument& e) {
        throw CommandError(source + ": " + e.what() + " (--camera " + o_.camera + ")");
      }
    }
    if (!image.empty() && (image.cols < detector_.min_image_side_px() || image.rows < detector_.min_image_side_px())) {
      ++too_small_;
      std::fprintf(stderr,
                   "netpen detect: warning: %s: image is %dx%d, smaller than the detector's minimum %dx%d at decimate "
                   "%g; skipped\n",
                   source.c_str(), image.cols, image.rows, detector_.min_image_side_px(), detector_.min_image_side_px(),
                   detector_.params().decimate);
      return;
    }
    vision::DetectionStats st;
    const auto tags = video_ms ? detector_.track(image, camera_ ? &*camera_ : nullptr, &st)
                               : detector_.detect(image, camera_ ? &*camera_ : nullptr, &st);
    ++frames_;
    detections_ += static_cast<long>(tags.size());
    if (!tags.empty()) ++frames_with_detections_;
    std::vector<std::optional<vision::TagPoseResult>> poses(tags.size());
    if (camera_ && o_.tag_size_m) {
      for (std::size_t i = 0; i < tags.size(); ++i) {
        poses[i] = vision::estimate_tag_pose(tags[i], *o_.tag_size_m, *camera_, pose_params_);
        poses_accepted_ += poses[i]->accepted;
      }
    }
    if (o_.json) {
      json j{{"frame", frames_ - 1}, {"source", source}, {"width", image.cols}, {"height", image.rows}};
      if (video_ms) j["video_time_ms"] = *video_ms;
      j["filter"] = {{"decoded", st.decoded},
                     {"rejected_area", st.rejected_area},
                     {"rejected_hamming", st.rejected_hamming},
                     {"rejected_margin", st.rejected_margin},
                     {"full_frame", st.full_frame}};
      json arr = json::array();
      for (std::size_t i = 0; i < tags.size(); ++i) {
        const auto& t = tags[i];
        json tj{{"id", t.id},
                {"decision_margin", t.decision_margin},
                {"hamming", t.hamming},
                {"corners_px", corners_json(t.corners_px)},
                {"corners_undistorted_px", corners_json(t.corners_undistorted_px)}};
        if (poses[i]) {
          const auto& p = *poses[i];
          json pj{{"accepted", p.accepted},
                  {"status", vision::to_string(p.status)},
                  {"reason", p.reason},
                  {"num_solutions", p.num_solutions},
                  {"ambiguity_ratio", p.ambiguity_ratio},
                  {"flip_angle_deg", rad_to_deg(p.flip_angle_rad)},
                  {"view_angle_deg", rad_to_deg(p.view_angle_rad)},
                  {"min_side_px", p.min_side_px},
                  {"distance_m", p.distance_m}};
          if (p.num_solutions >= 1) pj["X_CT"] = pose_json(p.solutions[0]);
          if (p.num_solutions >= 2) pj["X_CT_alternative"] = pose_json(p.solutions[1]);
          tj["pose"] = pj;
        }
        arr.push_back(tj);
      }
      j["tags"] = arr;
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("frame %ld %s: %zu tag%s (%d decoded; rejected: %d area, %d hamming, %d margin)\n", frames_ - 1,
                  source.c_str(), tags.size(), tags.size() == 1 ? "" : "s", st.decoded, st.rejected_area,
                  st.rejected_hamming, st.rejected_margin);
      for (std::size_t i = 0; i < tags.size(); ++i) {
        const auto& t = tags[i];
        std::printf("  id %d  margin %.1f  hamming %d  corners", t.id, t.decision_margin, t.hamming);
        for (const auto& c : t.corners_px) std::printf(" (%.2f, %.2f)", c.x(), c.y());
        std::printf("\n");
        if (poses[i]) {
          const auto& p = *poses[i];
          if (p.num_solutions >= 1) {
            const Eigen::Vector3d tr = p.X_CT().translation();
            std::printf("    pose t_camera_tag = [%.4f, %.4f, %.4f] m  rms %.3f px  view %.1f deg  ambiguity %.2f  %s%s\n",
                        tr.x(), tr.y(), tr.z(), p.solutions[0].reprojection_rms_px, rad_to_deg(p.view_angle_rad),
                        p.ambiguity_ratio, p.accepted ? "accepted" : "REJECTED: ", p.reason.c_str());
          } else {
            std::printf("    pose REJECTED: %s\n", p.reason.c_str());
          }
        }
      }
    }
    std::fflush(stdout);
  }

  void unreadable(const std::string& source) {
    ++unreadable_;
    std::fprintf(stderr, "netpen detect: warning: %s: cannot read image (missing, not an image, or corrupt); skipped\n",
                 source.c_str());
  }

  void summary(const std::string& end) const {
    if (o_.json) {
      json s{{"frames", frames_},
             {"frames_with_detections", frames_with_detections_},
             {"detections", detections_},
             {"unreadable", unreadable_},
             {"too_small", too_small_},
             {"end", end}};
      if (camera_ && o_.tag_size_m) s["poses_accepted"] = poses_accepted_;
      std::printf("%s\n", json{{"summary", s}}.dump().c_str());
    } else {
      std::printf("%ld frame%s read, %ld with detections, %ld detections", frames_, frames_ == 1 ? "" : "s",
                  frames_with_detections_, detections_);
      if (camera_ && o_.tag_size_m) std::printf(", %ld poses accepted", poses_accepted_);
      if (unreadable_) std::printf(", %ld unreadable", unreadable_);
      if (too_small_) std::printf(", %ld too small", too_small_);
      std::printf(" (%s)\n", end.c_str());
    }
  }

  long frames() const { return frames_; }
  long unreadable_count() const { return unreadable_; }
  // Ends a folder, image or video with an error when any frame was skipped (after the summary).
  void fail_if_skipped(const std::string& input) const {
    if (unreadable_ == 0 && too_small_ == 0) return;
    std::string what;
    if (unreadable_) what = std::to_string(unreadable_) + " image(s) could not be read";
    if (too_small_) what += (what.empty() ? "" : ", ") + std::to_string(too_small_) + " image(s) too small to search";
    throw CommandError(input + ": " + what);
  }

 private:
  const DetectOpts& o_;
  vision::TagDetector detector_;
  std::optional<vision::CameraModel> camera_;
  vision::TagPoseParams pose_params_;
  long frames_ = 0, frames_with_detections_ = 0, detections_ = 0, poses_accepted_ = 0, unreadable_ = 0, too_small_ = 0;
};

void run_video(Runner& r, const fs::path& path) {
  cv::VideoCapture cap;
  try {
    cap.open(path.string());
  } catch (const cv::Exception& e) {
    throw CommandError(path.string() + ": cannot open as video: " + e.what());
  }
  if (!cap.isOpened()) {
    throw CommandError(path.string() + ": not a readable image or video (unknown format or corrupt file)");
  }
  std::string end = "end of video";
  for (;;) {
    cv::Mat frame;
    bool ok = false;
    try {
      ok = cap.read(frame);
    } catch (const cv::Exception& e) {
      end = std::string("video stream error: ") + e.what();
      break;
    }
    if (!ok) break;  // the end of the stream, or a frame the decoder could not recover: stop cleanly
    const double ms = cap.get(cv::CAP_PROP_POS_MSEC);
    r.frame(frame, path.filename().string() + "#" + std::to_string(r.frames()), ms);
  }
  r.summary(end);
  r.fail_if_skipped(path.string());
}

bool is_bag_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char head[9] = {};
  in.read(head, sizeof head);
  const std::string h(head, static_cast<std::size_t>(in.gcount()));
  return h.rfind("#ROSBAG V", 0) == 0 || (h.size() >= 5 && h[0] == '\x89' && h.compare(1, 4, "MCAP") == 0);
}

// The calibration in the first message of a CameraInfo topic.
vision::CameraModel camera_from_bag(bag::BagSource& b, const std::string& topic) {
  const bag::TopicInfo& t = b.topic(topic);
  if (bag::kind_of(t) != bag::MessageKind::kCameraInfo)
    throw CommandError(b.path() + ": --camera-info-topic " + topic + " is " + t.type + ", not sensor_msgs/CameraInfo");
  std::optional<bag::BagCameraInfo> info;
  std::string error;
  b.read({topic}, [&](const bag::BagMessage& m) {
    if (info) return;
    bag::BagCameraInfo c;
    if (bag::decode_camera_info(m, c, error)) info = c;
  });
  if (!info) throw CommandError(b.path() + ": " + (error.empty() ? "topic " + topic + " has no messages" : error));
  try {
    return bag::camera_from_info(*info);
  } catch (const std::invalid_argument& e) {
    throw CommandError(b.path() + ": topic " + topic + ": " + e.what());
  }
}

// One bag image as 8-bit grey; empty Mat if it cannot be read (then `why` says why). An encoding netpen
// does not read stops the command.
cv::Mat bag_image_grey(const bag::BagImage& im, std::string& why) {
  cv::Mat g;
  if (bag::to_grey(im, g, why) == bag::GreyStatus::kUnsupportedEncoding) throw CommandError(why);
  return g;
}

void run_bag(const DetectOpts& o, const vision::TagDetectorParams& dp, const vision::TagPoseParams& pp,
             std::optional<vision::CameraModel> camera) {
  const auto b = open_bag_or_fail(o.input);
  if (o.list) {
    print_bag_listing(*b, o.json, "detect");
    return;
  }
  if (o.topic.empty()) {
    print_bag_listing(*b, false, "detect");
    throw CommandError(o.input + ": a bag needs --topic IMAGE_TOPIC (the topics are listed above)");
  }
  const bag::TopicInfo* topic = nullptr;
  try {
    topic = &b->topic(o.topic);
    if (!o.camera_info_topic.empty()) {
      if (camera) throw CommandError("give --camera or --camera-info-topic, not both");
      camera = camera_from_bag(*b, o.camera_info_topic);
    }
  } catch (const bag::BagError& e) {
    throw CommandError(e.what());
  }
  const bag::MessageKind kind = bag::kind_of(*topic);
  if (kind != bag::MessageKind::kImage && kind != bag::MessageKind::kCompressedImage)
    throw CommandError(o.input + ": topic " + o.topic + " is " + topic->type + " (" + topic->encoding_name +
                       "), not sensor_msgs/Image or CompressedImage");
  if (o.tag_size_m && !camera) throw CommandError("--tag-size needs --camera or --camera-info-topic: a pose needs the calibration");
  Runner r(o, vision::TagDetector(dp), std::move(camera), pp);
  std::optional<Time> t0;
  long index = 0;
  b->read({o.topic}, [&](const bag::BagMessage& m) {
    const std::string source = o.topic + "#" + std::to_string(index++);
    bag::BagImage im;
    std::string why;
    if (!bag::decode_image(m, im, why)) {
      std::fprintf(stderr, "netpen detect: warning: %s: %s\n", source.c_str(), why.c_str());
      r.unreadable(source);
      return;
    }
    const cv::Mat grey = bag_image_grey(im, why);
    if (grey.empty()) {
      std::fprintf(stderr, "netpen detect: warning: %s: %s\n", source.c_str(), why.c_str());
      r.unreadable(source);
      return;
    }
    if (!t0) t0 = m.log_time_ns;
    r.frame(grey, source, 1e-6 * static_cast<double>(m.log_time_ns - *t0));
  });
  const auto problems = b->problems();
  for (const auto& p : problems) std::fprintf(stderr, "netpen detect: warning: %s\n", p.c_str());
  r.summary(problems.empty() ? "end of bag" : std::to_string(problems.size()) + " problem(s) reading the bag");
  r.fail_if_skipped(o.input);
  if (!problems.empty()) throw CommandError(o.input + ": " + std::to_string(problems.size()) + " problem(s) reading the bag (see above)");
}

void run_detect(const DetectOpts& o) {
  const fs::path input(o.input);
  std::error_code ec;
  if (!fs::exists(input, ec)) throw CommandError(o.input + ": no such file or directory");

  vision::TagDetectorParams dp;
  vision::TagPoseParams pp;
  if (!o.config.empty()) {
    const io::YamlNode root = io::YamlNode::load_file(o.config);
    if (const auto n = root.find("detector")) dp = vision::parse_tag_detector_params(*n);
    if (const auto n = root.find("tag_pose")) pp = vision::parse_tag_pose_params(*n);
    root.expect_done();
  }
  if (o.family) dp.family = *o.family;
  if (o.decimate) dp.decimate = *o.decimate;
  try {
    vision::validate(dp);
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  std::optional<vision::CameraModel> camera;
  if (!o.camera.empty()) camera.emplace(vision::load_camera_file(o.camera, o.kalibr_camera));
  if (o.tag_size_m && !(*o.tag_size_m > 0.0)) throw CommandError("--tag-size must be > 0 (metres, black-square edge)");

  if (!fs::is_directory(input, ec) && is_bag_file(input)) return run_bag(o, dp, pp, std::move(camera));
  if (!o.topic.empty() || !o.camera_info_topic.empty() || o.list)
    throw CommandError(o.input + ": --topic, --camera-info-topic and --list are for bag input (a ROS 1 .bag or an MCAP file)");
  if (o.tag_size_m && !camera) throw CommandError("--tag-size needs --camera: a pose needs the calibration");
  Runner r(o, vision::TagDetector(dp), std::move(camera), pp);
  if (fs::is_directory(input, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(input)) {
      if (e.is_regular_file() && is_image_path(e.path())) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) throw CommandError(o.input + ": no images in this folder");
    for (const auto& f : files) {
      const cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
      if (img.empty()) {
        r.unreadable(f.string());
        continue;
      }
      r.frame(img, f.filename().string(), std::nullopt);
    }
    r.summary("end of folder");
    r.fail_if_skipped(o.input);
    return;
  }
  if (is_image_path(input)) {
    const cv::Mat img = cv::imread(input.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) throw CommandError(o.input + ": cannot read image (not an image, or corrupt)");
    r.frame(img, input.filename().string(), std::nullopt);
    r.summary("end of input");
    r.fail_if_skipped(o.input);
    return;
  }
  run_video(r, input);
}

}  // namespace

void register_detect(CLI::App& app) {
  auto o = std::make_shared<DetectOpts>();
  CLI::App* sub = app.add_subcommand(
      "detect",
      "Run the AprilTag front end on an image, a folder of images, a video, or an image topic of a ROS 1 or ROS 2 "
      "MCAP bag, frame by frame. With --camera and --tag-size it also estimates each tag's pose (IPPE) and reports "
      "its ambiguity.");
  sub->add_option("input", o->input, "image file, folder of images, video file, or bag (.bag, .mcap)")->required();
  sub->add_option("--topic", o->topic, "bag input: the sensor_msgs/Image or CompressedImage topic");
  sub->add_option("--camera-info-topic", o->camera_info_topic,
                  "bag input: take the calibration from this sensor_msgs/CameraInfo topic (its first message)");
  sub->add_flag("--list", o->list, "bag input: list the bag's topics (as netpen bag-info) and stop");
  sub->add_option("--camera", o->camera, "calibration: ROS camera_info or Kalibr camchain YAML");
  sub->add_option("--kalibr-camera", o->kalibr_camera, "which camchain entry to use (default cam0)");
  sub->add_option("--tag-size", o->tag_size_m, "tag black-square edge in metres (enables poses)")->check(kFinite);
  sub->add_option("--family", o->family,
                  "tag family (default tag36h11): tag36h11, tag36h10, tag25h9, tag16h5, tagCircle21h7, "
                  "tagCircle49h12, tagCustom48h12, tagStandard41h12, tagStandard52h13");
  sub->add_option("--decimate", o->decimate, "libapriltag quad_decimate (default from --config, else 2)")->check(kFinite);
  sub->add_option("--config", o->config,
                  "YAML with optional detector: and tag_pose: sections (see config/detectors/default.yaml)");
  sub->add_flag("--json", o->json, "JSON Lines output: one object per frame, then a summary object");
  sub->callback([o] { run_detect(*o); });
}

}  // namespace netpen::app
