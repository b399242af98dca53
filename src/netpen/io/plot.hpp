#pragma once
// gnuplot from C++: a plot is a gnuplot script plus inline data blocks, written to a temporary
// script file and run with `gnuplot`. Output is PNG through the pngcairo terminal.
#include <filesystem>
#include <string>
#include <vector>

namespace netpen::io {

struct PlotSeries {
  std::string title;
  std::string style = "lines";             // gnuplot "with" clause, e.g. "lines lw 2", "points pt 7"
  std::vector<std::vector<double>> rows;   // columns used by `using`
  std::string using_clause = "1:2";        // e.g. "1:2", "1:2:3" for splot
};

struct Plot {
  std::string title;
  std::string xlabel, ylabel, zlabel;
  bool three_d = false;
  bool equal_axes = false;
  int width_px = 1000;
  int height_px = 700;
  std::vector<std::string> extra_commands;  // raw gnuplot lines (set key, ranges, multiplot not supported)
  std::vector<PlotSeries> series;
};

// Renders `plot` to `png_path`. Returns false (and fills `error`) if gnuplot is missing or fails;
// plotting never aborts a run.
bool render_plot(const Plot& plot, const std::filesystem::path& png_path, std::string* error = nullptr);

// Renders several plots stacked vertically into one PNG (gnuplot multiplot).
bool render_stacked_plots(const std::vector<Plot>& plots, const std::filesystem::path& png_path, int width_px,
                          int height_px, std::string* error = nullptr);

}  // namespace netpen::io
