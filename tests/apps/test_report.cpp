// `netpen report` end to end: a run folder's inspection outputs (written by findings::), the real
// binary, and the page opened in headless Chromium with no network (unshare -n): it must load with
// no error, every image it references must exist, and its numbers must match findings.json.
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "netpen/findings/output.hpp"
#include "netpen/io/atomic_file.hpp"

namespace netpen {
namespace {

namespace fs = std::filesystem;

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string& skip_reason() {
  static std::string r;
  return r;
}

// Opens DIR/report.html in headless Chromium with no network; checks that the page's load handler
// ran, every image loaded (`images` of them) and no error was raised. Returns the DOM, or "" (with
// skip_reason()) when chromium or `unshare -n` is not available.
std::string open_in_chromium(const fs::path& dir, int images) {
  if (run("command -v chromium > /dev/null 2>&1") != 0) {
    skip_reason() = "chromium is not installed (apt-get install chromium)";
    return "";
  }
  if (run("unshare -n true 2> /dev/null") != 0) {
    skip_reason() = "'unshare -n' is refused here (needs root): no offline browser";
    return "";
  }
  const fs::path dom = dir / "dom.html", err = dir / "chromium.log";
  const std::string cmd = "unshare -n timeout 120 chromium --headless --no-sandbox --disable-gpu --no-first-run "
                          "--user-data-dir=" + (dir / "profile").string() +
                          " --enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom file://" +
                          (dir / "report.html").string() + " > " + dom.string() + " 2> " + err.string();
  EXPECT_EQ(run(cmd), 0) << io::read_file(err);
  const std::string page = io::read_file(dom);
  const std::string log = io::read_file(err);
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;
  std::smatch m;
  EXPECT_TRUE(std::regex_search(page, m, std::regex("data-images=\"(\\d+)/(\\d+)\""))) << "the page's load handler never ran";
  if (!m.empty()) {
    EXPECT_EQ(m[1], m[2]) << "images that failed to load";
    EXPECT_EQ(std::stoi(m[2]), images);
  }
  EXPECT_TRUE(std::regex_search(page, m, std::regex("data-errors=\"(\\d+)\"")));
  if (!m.empty()) {
    EXPECT_EQ(m[1], "0");
  }
  return page;
}

// Every file the page references exists beside it (inline data otherwise); returns how many.
int referenced_files(const fs::path& dir, const std::string& html) {
  // A plain scan, not std::regex: libstdc++'s regex executor recurses once per character matched, and
  // a base64 image of a few hundred kB overflows the stack (it did under ASan).
  std::vector<std::string> refs;
  for (const std::string attr : {"src=\"", "href=\""}) {
    for (std::size_t at = html.find(attr); at != std::string::npos; at = html.find(attr, at + 1)) {
      if (at > 0 && std::isalnum(static_cast<unsigned char>(html[at - 1]))) continue;  // e.g. data-src
      const std::size_t begin = at + attr.size(), end = html.find('"', begin);
      if (end == std::string::npos) break;
      refs.push_back(html.substr(begin, end - begin));
    }
  }
  int files = 0;
  for (const std::string& ref : refs) {
    if (ref.rfind("data:image/png;base64,", 0) == 0) continue;
    EXPECT_EQ(ref.find("://"), std::string::npos) << "the page references a remote resource: " << ref;
    EXPECT_TRUE(fs::exists(dir / ref)) << ref;
    ++files;
  }
  return files;
}

// The numbers the page shows, finding by finding, against findings.json (at the page's rounding).
void expect_numbers_match(const std::string& page, const nlohmann::json& findings) {
  std::map<int, std::map<std::string, double>> shown;
  const std::regex row_re("<tr data-finding-id=\"(\\d+)\">([\\s\\S]*?)</tr>");
  const std::regex cell_re("<td data-field=\"(\\w+)\">([^<]*)</td>");
  for (auto it = std::sregex_iterator(page.begin(), page.end(), row_re); it != std::sregex_iterator(); ++it) {
    const std::string row = (*it)[2];
    for (auto c = std::sregex_iterator(row.begin(), row.end(), cell_re); c != std::sregex_iterator(); ++c)
      shown[std::stoi((*it)[1])][(*c)[1]] = std::stod((*c)[2]);
  }
  ASSERT_EQ(shown.size(), findings["findings"].size());
  for (const auto& f : findings["findings"]) {
    const auto& s = shown.at(f["id"].get<int>());
    for (const char* key : {"arc_m", "depth_m", "sigma_arc_m", "sigma_depth_m", "size_m"})
      EXPECT_NEAR(s.at(key), f[key].get<double>(), 0.0005 + 1e-12) << key;
    EXPECT_EQ(s.at("panel"), f["panel"].get<double>());
    EXPECT_EQ(s.at("sightings"), f["sightings"].get<double>());
  }
}

// A 10 m square net, camera 1.5 m off panel 0 sweeping along it, two holes and a fouling patch.
fs::path make_run_folder() {
  const fs::path dir = fs::temp_directory_path() / ("netpen_report_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const NetFrame net({{0.0, 0.0}, {10.0, 0.0}, {10.0, 10.0}, {0.0, 10.0}}, 0.0, 8.0);
  vision::CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 400.0;
  k.cx = 319.5;
  k.cy = 239.5;
  const vision::CameraModel cam(k);
  findings::FindingsParams params;
  findings::FindingMapper mapper(params, cam, net, 2.0, 4.0);
  const std::vector<std::pair<Eigen::Vector2d, NetDamageKind>> damage = {
      {{3.0, 3.0}, NetDamageKind::kHole}, {{5.5, 2.6}, NetDamageKind::kTornTwine}, {{7.0, 3.4}, NetDamageKind::kFouling}};
  Time t = 0;
  for (double x = 1.0; x <= 9.0; x += 0.1, t += 100'000'000) {
    Eigen::Matrix3d R;
    R << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // x_C = +x_W, y_C = +z_W (down), z_C = -y_W (toward panel 0)
    findings::CameraPoseEstimate pose;
    pose.X_WC = make_pose(R, Eigen::Vector3d(x, 1.5, 3.0));
    pose.covariance = Matrix6d::Identity() * 1e-4;
    cv::Mat image(480, 640, CV_8UC3, cv::Scalar(90, 120, 60));
    inspect::FrameInspection in;
    in.stamp = t;
    in.net_resolved = true;
    in.fouling_rows = 3;
    in.fouling_cols = 4;
    in.fouling_fraction.assign(12, static_cast<float>(0.1 + 0.05 * x));
    for (const auto& [ad, kind] : damage) {
      Eigen::Vector2d px;
      if (!cam.project(pose.X_WC.inverse() * net.point_W_m(ad.x(), ad.y()), &px) || !cam.in_image(px, 30)) continue;
      inspect::ImageDetection d;
      d.kind = kind;
      d.centroid_px = px;
      for (int a = 0; a < 8; ++a)
        d.outline_px.push_back(px + 20.0 * Eigen::Vector2d(std::cos(a * M_PI / 4), std::sin(a * M_PI / 4)));
      d.score = 0.8;
      cv::circle(image, cv::Point(static_cast<int>(px.x()), static_cast<int>(px.y())), 20, cv::Scalar(0, 0, 0), -1);
      in.detections.push_back(d);
    }
    mapper.add_frame(in, pose, image);
  }
  findings::write_inspection_outputs(dir, mapper);
  io::write_file_atomic(dir / "summary.json",
                        R"({"scenario": "report-test", "seed": 3, "controller": "nfc", "sim_time_s": 8.0,
                            "fsm_final_state": "Done", "localization_rmse_m": 0.021,
                            "errors": {"x_m": {"mae": 0.01, "rmse": 0.012, "max": 0.03},
                                       "z_m": {"mae": 0.02, "rmse": 0.022, "max": 0.05}}})");
  // As `netpen run` writes it: NaN before the estimate exists.
  std::string log = "t_s,x_m,y_m,x_est_m,y_est_m,err_x_m,err_z_m\n0,1,1.5,nan,nan,nan,nan\n";
  for (int i = 0; i <= 80; ++i)
    log += std::to_string(0.1 * i) + "," + std::to_string(1.0 + 0.1 * i) + ",1.5," + std::to_string(1.01 + 0.1 * i) +
           ",1.49,0.01,-0.02\n";
  io::write_file_atomic(dir / "log.csv", log);
  return dir;
}

TEST(Report, PageLoadsInHeadlessChromiumAndMatchesFindingsJson) {
  const fs::path dir = make_run_folder();
  const nlohmann::json findings = nlohmann::json::parse(io::read_file(dir / "findings.json"));
  ASSERT_EQ(findings["findings"].size(), 3u);
  ASSERT_EQ(run(std::string(NETPEN_BINARY) + " report " + dir.string() + " > " + (dir / "report.out").string()), 0);
  const std::string html = io::read_file(dir / "report.html");

  EXPECT_EQ(referenced_files(dir, html), 3);  // the three crops

  const std::string page = open_in_chromium(dir, 3);
  if (page.empty()) GTEST_SKIP() << skip_reason();

  expect_numbers_match(page, findings);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(page, m, std::regex("<b data-field=\"count\">(\\d+)</b>")));
  EXPECT_EQ(std::stoul(m[1]), findings["findings"].size());
  fs::remove_all(dir);
}

// The real pipeline: a short tank-line run with the inspection on (true map: no survey), its
// outputs, the report on them and the page in the browser, numbers against findings.json.
TEST(Report, OfARealRunWithTheInspectionOn) {
  const fs::path dir = fs::temp_directory_path() / ("netpen_report_run_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // The sea cage, started 1 m off the net at the 2 m layer so that the inspection resolves the net
  // within seconds (the tank's 0.61 m net is mostly tags, which the inspection masks out).
  std::string scenario = io::read_file(fs::path(NETPEN_CONFIG_DIR) / "scenarios" / "sea-cage.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = scenario.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    scenario.replace(at, from.size(), to);
  };
  replace("onboard: ../onboard/", std::string("onboard: ") + NETPEN_CONFIG_DIR + "/onboard/");
  replace("world: ../worlds/", std::string("world: ") + NETPEN_CONFIG_DIR + "/worlds/");
  replace("initial_state: {position_m: [22.0, 0.0, 0.3]", "initial_state: {position_m: [24.0, 0.0, 2.0]");
  const fs::path scenario_file = dir.string() + "-scenario.yaml";
  {
    std::ofstream out(scenario_file);
    out << scenario;
  }
  ASSERT_EQ(run(std::string(NETPEN_BINARY) + " run --scenario " + scenario_file.string() +
                " --true-map --duration 15 --inspect --no-plots --no-mcap --out " + dir.string() + " > " +
                (dir.string() + ".log") + " 2>&1"),
            0)
      << io::read_file(dir.string() + ".log");
  for (const char* f : {"findings.json", "coverage.json", "findings.geojson", "summary.json", "log.csv"})
    ASSERT_TRUE(fs::exists(dir / f)) << f;
  const nlohmann::json summary = nlohmann::json::parse(io::read_file(dir / "summary.json"));
  const nlohmann::json findings = nlohmann::json::parse(io::read_file(dir / "findings.json"));
  const nlohmann::json coverage = nlohmann::json::parse(io::read_file(dir / "coverage.json"));
  ASSERT_TRUE(summary.contains("inspection"));
  ASSERT_TRUE(summary.contains("inspection_eval"));
  EXPECT_EQ(summary["inspection"]["findings"], findings["findings"].size());
  EXPECT_GT(summary["inspection"]["frames_inspected"].get<int>(), 100);
  EXPECT_GT(coverage["band_seen_fraction"].get<double>(), 0.0);  // the pass saw part of the net
  EXPECT_EQ(summary["inspection"]["band_seen_fraction"], coverage["band_seen_fraction"]);
  ASSERT_EQ(run(std::string(NETPEN_BINARY) + " report " + dir.string() + " > /dev/null"), 0);
  const std::string html = io::read_file(dir / "report.html");
  int crops = 0;
  for (const auto& f : findings["findings"]) crops += f["crop"].is_string() ? 1 : 0;
  EXPECT_EQ(referenced_files(dir, html), crops);
  EXPECT_NE(html.find("<svg id=\"track\""), std::string::npos);
  const std::string page = open_in_chromium(dir, crops);
  if (page.empty()) GTEST_SKIP() << skip_reason();
  expect_numbers_match(page, findings);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(page, m, std::regex("<b data-field=\"count\">(\\d+)</b>")));
  EXPECT_EQ(std::stoul(m[1]), findings["findings"].size());
  ASSERT_TRUE(std::regex_search(page, m, std::regex("<b data-field=\"band_seen_fraction\">([0-9.]+)</b>")));
  EXPECT_NEAR(std::stod(m[1]), 100.0 * coverage["band_seen_fraction"].get<double>(), 0.005 + 1e-9);
  fs::remove_all(dir);
  fs::remove(dir.string() + ".log");
  fs::remove(scenario_file);
}

}  // namespace
}  // namespace netpen
