// netpen report RUN_DIR: the inspection report, one self-contained HTML page that opens from disk
// (no server, no network, no script library): the coverage map, the findings with their crops and
// positions, fouling per panel, the run's track and errors. Every number about findings comes from
// findings.json; the coverage from coverage.json; the run from summary.json and log.csv
// (docs/inspection.md, "The report").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "netpen/io/atomic_file.hpp"

namespace netpen::app {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(const std::vector<unsigned char>& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const unsigned v = (unsigned{in[i]} << 16) | (i + 1 < in.size() ? unsigned{in[i + 1]} << 8 : 0u) |
                       (i + 2 < in.size() ? unsigned{in[i + 2]} : 0u);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? t[v & 63] : '=';
  }
  return out;
}

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double num(const json& j, const char* key, double fallback = std::numeric_limits<double>::quiet_NaN()) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : fallback;
}

json load_json(const fs::path& path, bool required) {
  if (!fs::exists(path)) {
    if (required) throw CommandError(path.string() + ": missing (run `netpen run` with inspection enabled)", 2);
    return json();
  }
  try {
    return json::parse(io::read_file(path));
  } catch (const json::exception& e) {
    throw CommandError(path.string() + ": not valid JSON: " + e.what(), 2);
  }
}

// log.csv as `netpen run` writes it: a header and numeric rows, NaN where a value is undefined (no
// estimate yet, no reference). A malformed row is an error naming the file and line.
struct LogTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

LogTable read_log(const fs::path& path) {
  LogTable t;
  std::istringstream in(io::read_file(path));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (t.header.empty()) {
      t.header = cells;
      continue;
    }
    if (cells.size() != t.header.size())
      throw CommandError(path.string() + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) +
                             " columns, the header has " + std::to_string(t.header.size()), 2);
    std::vector<double> row;
    for (const std::string& v : cells) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0')
        throw CommandError(path.string() + ":" + std::to_string(n) + ": not a number: '" + v + "'", 2);
      row.push_back(x);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

// The coverage grid as an inline PNG (data URI), with the findings drawn over it in SVG.
std::string coverage_svg(const json& cov, const json& findings) {
  const int nc = cov.value("arc_cells", 0), nr = cov.value("depth_cells", 0);
  const json& grid = cov["finest_resolvable_m"];
  if (nc <= 0 || nr <= 0 || !grid.is_array() || grid.size() != static_cast<std::size_t>(nr))
    return "<p>coverage.json holds no grid.</p>";
  const double threshold = num(cov, "resolve_threshold_m", 0.05);
  const double top = num(cov, "top_depth_m", 0.0), cell_arc = num(cov, "cell_arc_m"), cell_depth = num(cov, "cell_depth_m");
  const double band_top = num(cov["band"], "top_m"), band_bottom = num(cov["band"], "bottom_m");
  const int sx = std::max(1, 1200 / nc), sy = std::max(2, std::min(12, 360 / nr));
  cv::Mat img(nr * sy, nc * sx, CV_8UC3);
  for (int r = 0; r < nr; ++r) {
    const double z = top + (r + 0.5) * cell_depth;
    const bool band = z >= band_top && z <= band_bottom;
    for (int c = 0; c < nc; ++c) {
      const json& v = grid[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      cv::Vec3b bgr;
      if (v.is_number() && v.get<double>() <= threshold) {
        const double q = std::clamp(v.get<double>() / threshold, 0.0, 1.0);  // finer = darker
        bgr = cv::Vec3b(static_cast<unsigned char>(60 + 100 * q), static_cast<unsigned char>(130 + 90 * q),
                        static_cast<unsigned char>(40 + 100 * q));
      } else if (v.is_number()) {
        bgr = band ? cv::Vec3b(40, 160, 240) : cv::Vec3b(170, 200, 220);  // covered, not resolved: orange
      } else {
        bgr = band ? cv::Vec3b(60, 60, 220) : cv::Vec3b(225, 225, 225);  // never covered: red in the band
      }
      img(cv::Rect(c * sx, r * sy, sx, sy)).setTo(bgr);
    }
  }
  std::vector<unsigned char> png;
  cv::imencode(".png", img, png);
  const double W = img.cols, H = img.rows, ml = 50, mt = 10, mb = 30;
  std::ostringstream s;
  s << "<svg id=\"coverage-map\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W + ml + 10 << "\" height=\""
    << H + mt + mb << "\">";
  s << "<image x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << W << "\" height=\"" << H
    << "\" preserveAspectRatio=\"none\" href=\"data:image/png;base64," << base64(png) << "\"/>";
  const double perimeter = nc * cell_arc, height = nr * cell_depth;
  auto X = [&](double arc) { return ml + arc / perimeter * W; };
  auto Y = [&](double depth) { return mt + (depth - top) / height * H; };
  for (double b : {band_top, band_bottom})
    s << "<line x1=\"" << ml << "\" x2=\"" << ml + W << "\" y1=\"" << Y(b) << "\" y2=\"" << Y(b)
      << "\" stroke=\"#333\" stroke-dasharray=\"4 3\"/>";
  const double step = perimeter > 100 ? 20.0 : perimeter > 20 ? 5.0 : 1.0;
  for (double a = 0; a <= perimeter + 1e-9; a += step)
    s << "<text x=\"" << X(a) << "\" y=\"" << mt + H + 16 << "\" font-size=\"11\" text-anchor=\"middle\">" << fmt(a, 0)
      << "</text>";
  const double dstep = height > 10 ? 5.0 : 1.0;
  for (double d = std::ceil(top / dstep) * dstep; d <= top + height + 1e-9; d += dstep)
    s << "<text x=\"" << ml - 6 << "\" y=\"" << Y(d) + 4 << "\" font-size=\"11\" text-anchor=\"end\">" << fmt(d, 0)
      << "</text>";
  s << "<text x=\"" << ml + W / 2 << "\" y=\"" << mt + H + 29 << "\" font-size=\"11\" text-anchor=\"middle\">arc length "
                                                                    "along the net (m)</text>";
  for (const json& f : findings) {
    const bool fouling = f.value("kind", "") == "fouling";
    s << "<circle cx=\"" << X(num(f, "arc_m")) << "\" cy=\"" << Y(num(f, "depth_m")) << "\" r=\"5\" fill=\"none\" stroke=\""
      << (fouling ? "#7a4" : "#000") << "\" stroke-width=\"2\"><title>finding " << f.value("id", 0) << "</title></circle>";
  }
  s << "</svg>";
  return s.str();
}

// A polyline plot of named series in one SVG.
struct Series {
  std::string name, colour;
  std::vector<double> x, y;
};
std::string plot_svg(const std::string& id, const std::vector<Series>& series, const std::string& xlabel,
                     const std::string& ylabel, bool equal_axes) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (!(x1 > x0)) x1 = x0 + 1.0;
  if (!(y1 > y0)) y1 = y0 + 1.0;
  const double W = 520, H = equal_axes ? 520 * (y1 - y0) / (x1 - x0) : 220, ml = 60, mt = 10, mb = 36;
  const double h = std::clamp(H, 120.0, 560.0);
  std::ostringstream s;
  s << "<svg id=\"" << id << "\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W + ml + 130 << "\" height=\"" << h + mt + mb
    << "\"><rect x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << W << "\" height=\"" << h
    << "\" fill=\"#fafafa\" stroke=\"#999\"/>";
  auto X = [&](double v) { return ml + (v - x0) / (x1 - x0) * W; };
  auto Y = [&](double v) { return mt + h - (v - y0) / (y1 - y0) * h; };
  int k = 0;
  for (const auto& sr : series) {
    s << "<polyline fill=\"none\" stroke=\"" << sr.colour << "\" stroke-width=\"1.2\" points=\"";
    for (std::size_t i = 0; i < sr.x.size(); ++i)
      if (std::isfinite(sr.x[i]) && std::isfinite(sr.y[i])) s << fmt(X(sr.x[i]), 1) << ',' << fmt(Y(sr.y[i]), 1) << ' ';
    s << "\"/><text x=\"" << ml + W + 8 << "\" y=\"" << mt + 14 + 16 * k++ << "\" font-size=\"12\" fill=\"" << sr.colour
      << "\">" << escape(sr.name) << "</text>";
  }
  s << "<text x=\"" << ml << "\" y=\"" << mt + h + 14 << "\" font-size=\"11\">" << fmt(x0, 1) << "</text><text x=\""
    << ml + W << "\" y=\"" << mt + h + 14 << "\" font-size=\"11\" text-anchor=\"end\">" << fmt(x1, 1) << "</text>";
  s << "<text x=\"" << ml - 4 << "\" y=\"" << mt + h << "\" font-size=\"11\" text-anchor=\"end\">" << fmt(y0, 2)
    << "</text><text x=\"" << ml - 4 << "\" y=\"" << mt + 10 << "\" font-size=\"11\" text-anchor=\"end\">" << fmt(y1, 2)
    << "</text>";
  s << "<text x=\"" << ml + W / 2 << "\" y=\"" << mt + h + 30 << "\" font-size=\"12\" text-anchor=\"middle\">"
    << escape(xlabel) << "</text><text x=\"12\" y=\"" << mt + h / 2 << "\" font-size=\"12\" transform=\"rotate(-90 12 "
    << mt + h / 2 << ")\" text-anchor=\"middle\">" << escape(ylabel) << "</text></svg>";
  return s.str();
}

std::string build_report(const fs::path& dir) {
  const json findings = load_json(dir / "findings.json", true);
  const json coverage = load_json(dir / "coverage.json", false);
  const json summary = load_json(dir / "summary.json", false);
  const json& list = findings.contains("findings") && findings["findings"].is_array() ? findings["findings"] : json::array();
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>netpen inspection report</title>\n"
       "<style>body{font-family:sans-serif;margin:1.5em;max-width:1300px}table{border-collapse:collapse;margin:.5em 0}"
       "td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}th{background:#eee}td.t{text-align:left}"
       "img.crop{max-width:160px;image-rendering:pixelated}.legend span{display:inline-block;width:1em;height:1em;"
       "vertical-align:middle;margin:0 .3em 0 1em}</style></head>\n<body>\n";
  h << "<h1>Net inspection report</h1>\n";
  if (summary.is_object()) {
    h << "<p id=\"run\">scenario <b>" << escape(summary.value("scenario", "?")) << "</b>, seed "
      << summary.value("seed", 0) << ", controller " << escape(summary.value("controller", "?")) << ", "
      << fmt(num(summary, "sim_time_s"), 1) << " s simulated, final state "
      << escape(summary.value("fsm_final_state", "?")) << "</p>\n";
  }
  h << "<p>Positions are in the net frame: arc length along the net from the believed net's vertex 0 (m), and depth (m, "
       "positive down). Not geographic coordinates.</p>\n";

  // Coverage.
  h << "<h2>Coverage</h2>\n";
  if (coverage.is_object()) {
    h << "<p id=\"coverage-summary\">planned band " << fmt(num(coverage["band"], "top_m"), 2) << "&ndash;"
      << fmt(num(coverage["band"], "bottom_m"), 2) << " m deep: <b data-field=\"band_seen_fraction\">"
      << fmt(100.0 * num(coverage, "band_seen_fraction"), 2) << "</b> % seen (a cell is seen once a "
      << fmt(100.0 * num(coverage, "resolve_threshold_m"), 1) << " cm mesh was resolvable there), "
      << coverage["gaps"].size() << " gaps.</p>\n";
    h << "<div class=\"legend\"><span style=\"background:#2a8240\"></span>seen (darker: finer)"
         "<span style=\"background:#f0a028\"></span>covered, not resolved"
         "<span style=\"background:#dc3c3c\"></span>not covered, in the band"
         "<span style=\"background:#e1e1e1\"></span>not covered, outside the band; dashed: the band; circles: findings</div>\n";
    h << coverage_svg(coverage, list) << "\n";
    if (!coverage["gaps"].empty()) {
      h << "<table id=\"gaps\"><tr><th>gap</th><th>arc start (m)</th><th>length (m)</th><th>depth (m)</th><th>area "
           "(m&sup2;)</th><th>panels</th></tr>\n";
      int k = 0;
      for (const json& g : coverage["gaps"]) {
        std::string panels;
        for (const json& p : g["panels"]) panels += (panels.empty() ? "" : " ") + std::to_string(p.get<int>());
        h << "<tr><td>" << ++k << "</td><td>" << fmt(num(g, "arc_start_m"), 2) << "</td><td>"
          << fmt(num(g, "arc_length_m"), 2) << "</td><td>" << fmt(num(g, "depth_min_m"), 2) << "&ndash;"
          << fmt(num(g, "depth_max_m"), 2) << "</td><td>" << fmt(num(g, "area_m2"), 2) << "</td><td class=\"t\">"
          << panels << "</td></tr>\n";
      }
      h << "</table>\n";
    }
  } else {
    h << "<p>No coverage.json in this run.</p>\n";
  }

  // Findings.
  h << "<h2>Findings</h2>\n<p id=\"findings-count\"><b data-field=\"count\">" << list.size()
    << "</b> confirmed findings.</p>\n";
  h << "<table id=\"findings\"><tr><th>id</th><th>kind</th><th>panel</th><th>arc (m)</th><th>&plusmn;</th>"
       "<th>depth (m)</th><th>&plusmn;</th><th>size (m)</th><th>sightings</th><th>first seen (s)</th>"
       "<th>last seen (s)</th><th>crop</th></tr>\n";
  for (const json& f : list) {
    h << "<tr data-finding-id=\"" << f.value("id", 0) << "\"><td>" << f.value("id", 0) << "</td><td class=\"t\">"
      << escape(f.value("kind", "?")) << "</td><td data-field=\"panel\">" << f.value("panel", -1)
      << "</td><td data-field=\"arc_m\">" << fmt(num(f, "arc_m"), 3) << "</td><td data-field=\"sigma_arc_m\">"
      << fmt(num(f, "sigma_arc_m"), 3) << "</td><td data-field=\"depth_m\">" << fmt(num(f, "depth_m"), 3)
      << "</td><td data-field=\"sigma_depth_m\">" << fmt(num(f, "sigma_depth_m"), 3) << "</td><td data-field=\"size_m\">"
      << fmt(num(f, "size_m"), 3) << "</td><td data-field=\"sightings\">" << f.value("sightings", 0)
      << "</td><td data-field=\"first_seen_s\">" << fmt(num(f, "first_seen_s"), 2)
      << "</td><td data-field=\"last_seen_s\">" << fmt(num(f, "last_seen_s"), 2) << "</td><td>";
    if (f.contains("crop") && f["crop"].is_string())
      h << "<img class=\"crop\" src=\"" << escape(f["crop"].get<std::string>()) << "\" alt=\"finding "
        << f.value("id", 0) << "\">";
    h << "</td></tr>\n";
  }
  h << "</table>\n";

  // Fouling per panel.
  h << "<h2>Fouling per panel</h2>\n";
  const json& fouling = findings.contains("fouling_per_panel") ? findings["fouling_per_panel"] : json::array();
  int observed = 0;
  for (const json& p : fouling) observed += p["fraction"].is_number() ? 1 : 0;
  if (observed == 0) {
    h << "<p>No panel's fouling was measured.</p>\n";
  } else {
    h << "<table id=\"fouling\"><tr><th>panel</th><th>fouled fraction</th><th>net area observed (m&sup2;)</th><th></th></tr>\n";
    for (const json& p : fouling) {
      if (!p["fraction"].is_number()) continue;
      const double f = p["fraction"].get<double>();
      h << "<tr data-panel=\"" << p.value("panel", -1) << "\"><td>" << p.value("panel", -1)
        << "</td><td data-field=\"fraction\">" << fmt(f, 3) << "</td><td>" << fmt(num(p, "observed_m2"), 1)
        << "</td><td class=\"t\"><svg width=\"200\" height=\"12\"><rect width=\"" << fmt(200 * std::clamp(f, 0.0, 1.0), 1)
        << "\" height=\"12\" fill=\"#7a4\"/></svg></td></tr>\n";
    }
    h << "</table>\n";
  }

  // The run: track and errors.
  h << "<h2>The run</h2>\n";
  if (summary.is_object()) {
    h << "<table id=\"errors\"><tr><th>error (truth vs reference)</th><th>MAE</th><th>RMSE</th><th>max</th></tr>\n";
    const json& e = summary.contains("errors") ? summary["errors"] : json::object();
    for (const char* k : {"x_m", "y_along_track_m", "z_m", "yaw_rad"}) {
      if (!e.contains(k)) continue;
      h << "<tr><td class=\"t\">" << k << "</td><td>" << fmt(num(e[k], "mae"), 4) << "</td><td>"
        << fmt(num(e[k], "rmse"), 4) << "</td><td>" << fmt(num(e[k], "max"), 4) << "</td></tr>\n";
    }
    h << "<tr><td class=\"t\">localization RMSE (m)</td><td colspan=\"3\">" << fmt(num(summary, "localization_rmse_m"), 4)
      << "</td></tr></table>\n";
  }
  if (fs::exists(dir / "log.csv")) {
    const LogTable log = read_log(dir / "log.csv");
    const int ct = log.column("t_s"), cx = log.column("x_m"), cy = log.column("y_m"), cxe = log.column("x_est_m"),
              cye = log.column("y_est_m"), cex = log.column("err_x_m"), cez = log.column("err_z_m");
    if (ct >= 0 && cx >= 0 && cy >= 0) {
      const std::size_t stride = std::max<std::size_t>(1, log.rows.size() / 2000);
      Series net{"believed net", "#888", {}, {}}, truth{"true track", "#1f5fbf", {}, {}}, est{"estimate", "#d0641e", {}, {}};
      Series ex{"net-normal error x (m)", "#1f5fbf", {}, {}}, ez{"depth error z (m)", "#2a8240", {}, {}};
      for (const json& v : findings.value("net_polygon_W_m", json::array())) {
        net.x.push_back(v[1].get<double>());  // east right
        net.y.push_back(v[0].get<double>());  // north up
      }
      if (!net.x.empty()) {
        net.x.push_back(net.x.front());
        net.y.push_back(net.y.front());
      }
      for (std::size_t i = 0; i < log.rows.size(); i += stride) {
        const auto& r = log.rows[i];
        truth.x.push_back(r[cy]);
        truth.y.push_back(r[cx]);
        if (cxe >= 0 && cye >= 0) {
          est.x.push_back(r[cye]);
          est.y.push_back(r[cxe]);
        }
        if (cex >= 0) {
          ex.x.push_back(r[ct]);
          ex.y.push_back(r[cex]);
        }
        if (cez >= 0) {
          ez.x.push_back(r[ct]);
          ez.y.push_back(r[cez]);
        }
      }
      h << "<h3>Track (top view)</h3>\n" << plot_svg("track", {net, truth, est}, "east (m)", "north (m)", true) << "\n";
      h << "<h3>Path-frame errors</h3>\n" << plot_svg("errors-plot", {ex, ez}, "time (s)", "error (m)", false) << "\n";
    }
  } else {
    h << "<p>No log.csv in this run.</p>\n";
  }
  const json& c = findings.value("counters", json::object());
  h << "<h2>Counters</h2>\n<table id=\"counters\">";
  for (auto it = c.begin(); it != c.end(); ++it)
    h << "<tr><td class=\"t\">" << escape(it.key()) << "</td><td>" << it.value().dump() << "</td></tr>";
  h << "</table>\n";
  // The page checks itself: errors and images that failed to load are written into the DOM.
  h << "<script>\nvar netpenErrors = 0;\nwindow.addEventListener('error', function () { netpenErrors++; }, true);\n"
       "window.addEventListener('load', function () {\n  var imgs = document.images, ok = 0;\n"
       "  for (var i = 0; i < imgs.length; i++) if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++;\n"
       "  document.body.setAttribute('data-images', ok + '/' + imgs.length);\n"
       "  document.body.setAttribute('data-errors', String(netpenErrors));\n});\n</script>\n";
  h << "</body></html>\n";
  return h.str();
}

}  // namespace

void register_report(CLI::App& app) {
  struct Opts {
    std::string dir, out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "report",
      "Write the inspection report of a run folder: one self-contained HTML page (coverage map, findings with crops "
      "and positions, fouling per panel, the run's track and errors) that opens from disk. Reads findings.json, "
      "coverage.json, summary.json and log.csv.");
  sub->add_option("RUN_DIR", o->dir, "a `netpen run` output folder with findings.json")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--out", o->out, "the HTML file (default RUN_DIR/report.html)");
  sub->callback([o] {
    const fs::path dir = o->dir;
    const fs::path out = o->out.empty() ? dir / "report.html" : fs::path(o->out);
    io::write_file_atomic(out, build_report(dir));
    std::printf("report: %s\n", out.string().c_str());
  });
}

}  // namespace netpen::app
