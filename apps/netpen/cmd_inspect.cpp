// netpen inspect: the net inspector (inspect::NetInspector) offline, on an image, a folder of images,
// a video or the image topic of a ROS 1 / ROS 2 MCAP bag. Writes OUT/detections.jsonl (one line per
// frame inspected), OUT/summary.json, and with --annotate OUT/annotated/NNNNNN.png for each frame with
// detections. Unreadable frames and gaps in a bag's stream are counted, reported and skipped: never
// fatal. docs/inspection.md.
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
#include "netpen/inspect/net_inspector.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/atomic_stream.hpp"
#include "netpen/io/progress.hpp"
#include "netpen/io/yaml_node.hpp"

namespace netpen::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct InspectOpts {
  std::string input;
  std::string out;
  std::string config;
  std::string topic;
  double pitch_px = 0.0;
  double gap_s = 1.0;
  bool annotate = false;
  bool list = false;
};

bool is_image_path(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".pnm", ".bmp", ".tif", ".tiff", ".webp"}) {
    if (ext == e) return true;
  }
  return false;
}

bool is_bag_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char head[9] = {};
  in.read(head, sizeof head);
  const std::string h(head, static_cast<std::size_t>(in.gcount()));
  return h.rfind("#ROSBAG V", 0) == 0 || (h.size() >= 5 && h[0] == '\x89' && h.compare(1, 4, "MCAP") == 0);
}

json points_json(const std::vector<Eigen::Vector2d>& pts) {
  json a = json::array();
  for (const auto& p : pts) a.push_back({p.x(), p.y()});
  return a;
}

class Runner {
 public:
  Runner(const InspectOpts& o, const inspect::NetInspectorParams& p)
      : o_(o), inspector_(p), jsonl_(fs::path(o.out) / "detections.jsonl") {
    if (o_.annotate) fs::create_directories(fs::path(o_.out) / "annotated");
  }

  // One frame (grey, any size); `stamp_ns` is the video or bag time (0 for images).
  void frame(const cv::Mat& grey, const std::string& source, Time stamp_ns) {
    ImageU8 im;
    im.width = grey.cols;
    im.height = grey.rows;
    if (grey.isContinuous()) {
      im.pixels.assign(grey.datastart, grey.dataend);
    } else {
      const cv::Mat c = grey.clone();
      im.pixels.assign(c.datastart, c.dataend);
    }
    inspect::InspectHint hint;
    hint.mesh_pitch_px = o_.pitch_px;
    const std::int64_t rejected_before = inspector_.stats().frames_rejected;
    const inspect::FrameInspection f = inspector_.inspect(im, stamp_ns, hint);
    const bool rejected = inspector_.stats().frames_rejected > rejected_before;
    json j{{"frame", index_}, {"source", source}, {"stamp_ns", stamp_ns}, {"width", grey.cols},
           {"height", grey.rows}, {"rejected", rejected}, {"net_resolved", f.net_resolved},
           {"mesh_pitch_px", f.mesh_pitch_px}, {"openings_measured", f.openings_measured}};
    json dets = json::array();
    for (const auto& d : f.detections) {
      dets.push_back({{"kind", to_string(d.kind)},
                      {"centroid_px", {d.centroid_px.x(), d.centroid_px.y()}},
                      {"area_px2", d.area_px2},
                      {"opening_ratio", d.opening_ratio},
                      {"score", d.score},
                      {"outline_px", points_json(d.outline_px)}});
    }
    j["detections"] = dets;
    json grid = json::array();
    for (float v : f.fouling_fraction) grid.push_back(std::isfinite(v) ? json(v) : json(nullptr));
    j["fouling"] = {{"rows", f.fouling_rows}, {"cols", f.fouling_cols}, {"fraction", grid}};
    const std::string line = j.dump() + "\n";
    jsonl_.write(line.data(), line.size());
    if (o_.annotate && !f.detections.empty()) annotate(grey, f);
    ++index_;
  }

  void unreadable(const std::string& source, const std::string& why) {
    ++unreadable_;
    std::fprintf(stderr, "netpen inspect: warning: %s: %s; skipped\n", source.c_str(), why.c_str());
  }
  void gap(const std::string& source, double seconds) {
    ++gaps_;
    std::fprintf(stderr, "netpen inspect: warning: %s: %.3f s since the previous frame (a gap in the stream)\n",
                 source.c_str(), seconds);
  }

  void finish(const std::string& end, const std::vector<std::string>& problems = {}) {
    jsonl_.commit();
    const inspect::InspectStats& s = inspector_.stats();
    json sum{{"input", o_.input},
             {"frames", s.frames},
             {"frames_rejected", s.frames_rejected},
             {"frames_resolved", s.frames_resolved},
             {"unreadable", unreadable_},
             {"gaps", gaps_},
             {"detections", {{"hole", s.detections_by_kind[0]}, {"torn_twine", s.detections_by_kind[1]},
                             {"fouling", s.detections_by_kind[2]}}},
             {"detections_dropped", s.detections_dropped},
             {"annotated", annotated_},
             {"problems", problems},
             {"end", end}};
    io::write_file_atomic(fs::path(o_.out) / "summary.json", sum.dump(2) + "\n");
    std::printf("%lld frame%s inspected (%lld net resolved, %lld rejected), %ld unreadable, %ld gap%s; detections: "
                "%lld hole, %lld torn_twine, %lld fouling (%s)\n",
                static_cast<long long>(s.frames), s.frames == 1 ? "" : "s", static_cast<long long>(s.frames_resolved),
                static_cast<long long>(s.frames_rejected), unreadable_, gaps_, gaps_ == 1 ? "" : "s",
                static_cast<long long>(s.detections_by_kind[0]), static_cast<long long>(s.detections_by_kind[1]),
                static_cast<long long>(s.detections_by_kind[2]), end.c_str());
    std::printf("wrote %s/detections.jsonl and %s/summary.json%s\n", o_.out.c_str(), o_.out.c_str(),
                o_.annotate ? (", " + std::to_string(annotated_) + " annotated frame(s) in " + o_.out + "/annotated").c_str()
                            : "");
  }

  long frames() const { return index_; }

 private:
  void annotate(const cv::Mat& grey, const inspect::FrameInspection& f) {
    cv::Mat bgr;
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
    for (const auto& d : f.detections) {
      const cv::Scalar colour = d.kind == NetDamageKind::kHole        ? cv::Scalar(0, 0, 255)
                                : d.kind == NetDamageKind::kTornTwine ? cv::Scalar(0, 200, 255)
                                                                      : cv::Scalar(0, 200, 0);
      std::vector<cv::Point> poly;
      for (const auto& p : d.outline_px) poly.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
      if (poly.size() >= 2) cv::polylines(bgr, std::vector<std::vector<cv::Point>>{poly}, true, colour, 1, cv::LINE_AA);
      const cv::Point at(static_cast<int>(d.centroid_px.x()), static_cast<int>(d.centroid_px.y()));
      char label[64];
      std::snprintf(label, sizeof label, "%s %.1f", to_string(d.kind), d.opening_ratio);
      cv::putText(bgr, label, at + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
    }
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", bgr, png)) throw CommandError("could not encode an annotated PNG");
    char name[32];
    std::snprintf(name, sizeof name, "%06ld.png", index_);
    io::write_file_atomic(fs::path(o_.out) / "annotated" / name, std::string(png.begin(), png.end()));
    ++annotated_;
  }

  const InspectOpts& o_;
  inspect::NetInspector inspector_;
  io::AtomicOutputFile jsonl_;
  long index_ = 0, unreadable_ = 0, gaps_ = 0, annotated_ = 0;
};

void run_video(Runner& r, const fs::path& path) {
  cv::VideoCapture cap;
  try {
    cap.open(path.string());
  } catch (const cv::Exception& e) {
    throw CommandError(path.string() + ": cannot open as video: " + e.what());
  }
  if (!cap.isOpened()) throw CommandError(path.string() + ": not a readable image, video or bag (unknown format or corrupt file)");
  const double total = cap.get(cv::CAP_PROP_FRAME_COUNT);
  io::ProgressBar bar("inspect", total > 0 ? total : 1.0);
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
    if (!ok) break;
    const double ms = cap.get(cv::CAP_PROP_POS_MSEC);
    cv::Mat grey;
    if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    else if (frame.channels() == 4) cv::cvtColor(frame, grey, cv::COLOR_BGRA2GRAY);
    else grey = frame;
    if (grey.depth() != CV_8U) {
      r.unreadable(path.filename().string() + "#" + std::to_string(r.frames()), "not an 8-bit frame");
      continue;
    }
    r.frame(grey, path.filename().string() + "#" + std::to_string(r.frames()), static_cast<Time>(ms * 1e6));
    bar.update(static_cast<double>(r.frames()));
  }
  bar.finish();
  r.finish(end);
}

void run_bag(const InspectOpts& o, Runner& r) {
  const auto b = open_bag_or_fail(o.input);
  if (o.topic.empty()) {
    print_bag_listing(*b, false, "inspect");
    throw CommandError(o.input + ": a bag needs --topic IMAGE_TOPIC (the topics are listed above)");
  }
  const bag::TopicInfo* topic = nullptr;
  try {
    topic = &b->topic(o.topic);
  } catch (const bag::BagError& e) {
    throw CommandError(e.what());
  }
  const bag::MessageKind kind = bag::kind_of(*topic);
  if (kind != bag::MessageKind::kImage && kind != bag::MessageKind::kCompressedImage)
    throw CommandError(o.input + ": topic " + o.topic + " is " + topic->type + " (" + topic->encoding_name +
                       "), not sensor_msgs/Image or CompressedImage");
  io::ProgressBar bar("inspect", static_cast<double>(std::max<std::uint64_t>(1, topic->count)));
  std::optional<Time> last;
  long index = 0;
  b->read({o.topic}, [&](const bag::BagMessage& m) {
    const std::string source = o.topic + "#" + std::to_string(index++);
    bar.update(static_cast<double>(index));
    if (last && o.gap_s > 0.0 && 1e-9 * static_cast<double>(m.log_time_ns - *last) > o.gap_s)
      r.gap(source, 1e-9 * static_cast<double>(m.log_time_ns - *last));
    last = m.log_time_ns;
    bag::BagImage im;
    std::string why;
    if (!bag::decode_image(m, im, why)) {
      r.unreadable(source, why);
      return;
    }
    cv::Mat grey;
    if (bag::to_grey(im, grey, why) != bag::GreyStatus::kOk || grey.empty()) {
      r.unreadable(source, why.empty() ? "cannot convert to grey" : why);
      return;
    }
    r.frame(grey, source, m.log_time_ns);
  });
  bar.finish();
  const auto problems = b->problems();
  for (const auto& p : problems) std::fprintf(stderr, "netpen inspect: warning: %s\n", p.c_str());
  r.finish(problems.empty() ? "end of bag" : std::to_string(problems.size()) + " problem(s) reading the bag (skipped)",
           problems);
}

void run_inspect(const InspectOpts& o) {
  const fs::path input(o.input);
  std::error_code ec;
  if (!fs::exists(input, ec)) throw CommandError(o.input + ": no such file or directory");
  inspect::NetInspectorParams p;
  if (!o.config.empty()) p = inspect::load_net_inspector_params(o.config);
  const bool bag = !fs::is_directory(input, ec) && is_bag_file(input);
  if (bag && o.list) {
    print_bag_listing(*open_bag_or_fail(o.input), false, "inspect");
    return;
  }
  if (!bag && (!o.topic.empty() || o.list)) throw CommandError(o.input + ": --topic and --list are for bag input (a ROS 1 .bag or an MCAP file)");
  if (o.out.empty()) throw CommandError("--out DIR is required (where detections.jsonl and summary.json go)");
  fs::create_directories(o.out, ec);
  if (ec) throw CommandError(o.out + ": cannot create the output folder: " + ec.message());
  Runner r(o, p);
  if (bag) return run_bag(o, r);
  if (fs::is_directory(input, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(input))
      if (e.is_regular_file() && is_image_path(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw CommandError(o.input + ": no images in this folder (png, jpg, pgm, ppm, bmp, tif, webp)");
    io::ProgressBar bar("inspect", static_cast<double>(files.size()));
    std::size_t done = 0;
    for (const auto& f : files) {
      cv::Mat img;
      try {
        img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
      } catch (const cv::Exception& e) {
        img.release();
      }
      if (img.empty()) r.unreadable(f.filename().string(), "cannot read image (not an image, or corrupt)");
      else r.frame(img, f.filename().string(), 0);
      bar.update(static_cast<double>(++done));
    }
    bar.finish();
    r.finish("end of folder");
    return;
  }
  if (is_image_path(input)) {
    const cv::Mat img = cv::imread(input.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) r.unreadable(input.filename().string(), "cannot read image (not an image, or corrupt)");
    else r.frame(img, input.filename().string(), 0);
    r.finish("end of input");
    return;
  }
  run_video(r, input);
}

}  // namespace

void register_inspect(CLI::App& app) {
  auto o = std::make_shared<InspectOpts>();
  CLI::App* sub = app.add_subcommand(
      "inspect",
      "Find net damage (holes, torn twines, fouling) in an image, a folder of images, a video, or an image topic of "
      "a ROS 1 or ROS 2 MCAP bag, frame by frame, with the classical net inspector (docs/inspection.md). Writes "
      "OUT/detections.jsonl (one line per frame), OUT/summary.json and, with --annotate, OUT/annotated/*.png. "
      "Unreadable frames and gaps in a bag are counted and skipped.");
  sub->add_option("input", o->input, "image file, folder of images, video file, or bag (.bag, .mcap)")->required();
  sub->add_option("--out", o->out, "output folder (created if needed)");
  sub->add_option("--config", o->config, "YAML with an inspector: section (see config/inspect/default.yaml)");
  sub->add_option("--pitch-px", o->pitch_px, "expected mesh pitch in pixels (twine centre to centre; 0 = measure it)")
      ->check(kFinite)
      ->check(CLI::Range(0.0, 1000.0));
  sub->add_option("--topic", o->topic, "bag input: the sensor_msgs/Image or CompressedImage topic");
  sub->add_flag("--list", o->list, "bag input: list the bag's topics and stop");
  sub->add_option("--gap-s", o->gap_s, "bag input: count a gap when frames are further apart than this (s; 0 = never)")
      ->check(kFinite)
      ->check(CLI::Range(0.0, 1e6));
  sub->add_flag("--annotate", o->annotate, "write an annotated PNG of every frame with detections");
  sub->callback([o] { run_inspect(*o); });
}

}  // namespace netpen::app
