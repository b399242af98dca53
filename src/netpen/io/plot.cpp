#include "netpen/io/plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <unistd.h>

#include "netpen/io/atomic_file.hpp"

namespace netpen::io {
namespace {

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void emit_plot_body(std::ostringstream& gp, const Plot& plot, const std::string& prefix) {
  gp << "unset title; unset xlabel; unset ylabel; unset zlabel\n";
  if (!plot.title.empty()) gp << "set title " << quote(plot.title) << "\n";
  if (!plot.xlabel.empty()) gp << "set xlabel " << quote(plot.xlabel) << "\n";
  if (!plot.ylabel.empty()) gp << "set ylabel " << quote(plot.ylabel) << "\n";
  if (!plot.zlabel.empty()) gp << "set zlabel " << quote(plot.zlabel) << "\n";
  gp << (plot.equal_axes ? (plot.three_d ? "set view equal xyz\n" : "set size ratio -1\n") : "set size noratio\n");
  gp << "set grid\n";
  for (const auto& c : plot.extra_commands) gp << c << "\n";
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    gp << "$" << prefix << i << " << EOD\n";
    for (const auto& row : plot.series[i].rows) {
      for (std::size_t c = 0; c < row.size(); ++c) gp << (c ? " " : "") << row[c];
      gp << "\n";
    }
    gp << "EOD\n";
  }
  // gnuplot refuses to plot an empty data block, so empty series are left out; a plot with no
  // data at all still renders, labelled, so that a figure is never silently missing.
  bool any = false;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const auto& s = plot.series[i];
    if (s.rows.empty()) continue;
    gp << (any ? ", " : (plot.three_d ? "splot " : "plot ")) << "$" << prefix << i << " using " << s.using_clause
       << " with " << s.style << " title " << quote(s.title);
    any = true;
  }
  if (!any) gp << "set label 1 'no data' at graph 0.5, graph 0.5 center\nset xrange [0:1]\nset yrange [0:1]\nplot 1/0 notitle\nunset label 1";
  gp << "\n";
}

bool run_gnuplot(const std::string& script, const std::filesystem::path& png_path, std::string* error) {
  const std::filesystem::path script_path =
      std::filesystem::temp_directory_path() / ("netpen-plot-" + std::to_string(::getpid()) + ".gp");
  try {
    write_file_atomic(script_path, script);
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
  const std::string cmd = "gnuplot " + script_path.string() + " 2>/dev/null";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  std::filesystem::remove(script_path, ec);
  if (rc != 0 || !std::filesystem::exists(png_path)) {
    if (error) *error = "gnuplot failed (exit " + std::to_string(rc) + ") writing " + png_path.string();
    return false;
  }
  return true;
}

}  // namespace

bool render_plot(const Plot& plot, const std::filesystem::path& png_path, std::string* error) {
  std::error_code ec;
  if (png_path.has_parent_path()) std::filesystem::create_directories(png_path.parent_path(), ec);
  std::ostringstream gp;
  gp.precision(10);
  gp << "set terminal pngcairo size " << plot.width_px << "," << plot.height_px << " enhanced font 'Sans,10'\n";
  gp << "set output " << quote(png_path.string()) << "\n";
  emit_plot_body(gp, plot, "d");
  gp << "unset output\n";
  return run_gnuplot(gp.str(), png_path, error);
}

bool render_stacked_plots(const std::vector<Plot>& plots, const std::filesystem::path& png_path, int width_px,
                          int height_px, std::string* error) {
  std::error_code ec;
  if (png_path.has_parent_path()) std::filesystem::create_directories(png_path.parent_path(), ec);
  std::ostringstream gp;
  gp.precision(10);
  gp << "set terminal pngcairo size " << width_px << "," << height_px << " enhanced font 'Sans,10'\n";
  gp << "set output " << quote(png_path.string()) << "\n";
  gp << "set multiplot layout " << plots.size() << ",1\n";
  for (std::size_t i = 0; i < plots.size(); ++i) emit_plot_body(gp, plots[i], "p" + std::to_string(i) + "_");
  gp << "unset multiplot\nunset output\n";
  return run_gnuplot(gp.str(), png_path, error);
}

}  // namespace netpen::io
