#pragma once
// PNG line plots through gnuplot (Debian's gnuplot-nox, pngcairo terminal): the data and the
// script are written beside the PNG (<name>.dat, <name>.gp), so a plot can be restyled and
// re-run by hand. Every file is replaced atomically. Failures name the file and gnuplot's exit status.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hudor/core/files.hpp"
#include "hudor/pipeline/error.hpp"

namespace hudor::pipeline {

/// One curve: a legend title and its (x, y) points.
struct PlotSeries {
  std::string title;
  std::vector<std::pair<double, double>> points;
  std::string style = "linespoints";  ///< gnuplot's "with" style
};

struct PlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool y_reversed = false;  ///< image coordinates: y grows downwards
  bool equal_axes = false;  ///< one unit on x is one unit on y (trajectories in the image)
  int width_px = 900, height_px = 600;
};

namespace internal {
[[nodiscard]] inline std::string gnuplot_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

/// The gnuplot script that draws series from dat into png.
[[nodiscard]] inline std::string plot_script(const std::filesystem::path& png, const std::filesystem::path& dat,
                                             const std::vector<PlotSeries>& series, const PlotOptions& options) {
  std::ostringstream out;
  out << "set terminal pngcairo size " << options.width_px << "," << options.height_px << " noenhanced\n"
      << "set output " << gnuplot_quote(png.string()) << "\n"
      << "set title " << gnuplot_quote(options.title) << "\n"
      << "set xlabel " << gnuplot_quote(options.x_label) << "\n"
      << "set ylabel " << gnuplot_quote(options.y_label) << "\n"
      << "set grid\nset key outside right top\n";
  if (options.y_reversed) out << "set yrange [*:*] reverse\n";
  if (options.equal_axes) out << "set size ratio -1\n";
  out << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i)
    out << (i ? ", \\\n     " : "") << gnuplot_quote(dat.string()) << " index " << i << " using 1:2 with " << series[i].style
        << " title " << gnuplot_quote(series[i].title);
  out << "\n";
  return out.str();
}

}  // namespace internal

/// Writes png (and png with .dat / .gp extensions) from the series, each file atomically (a kill
/// leaves the old file or the new one). Throws PipelineError when a series is empty, a value is not
/// finite, or gnuplot fails.
inline void write_plot_png(const std::filesystem::path& png, const std::vector<PlotSeries>& series, const PlotOptions& options) {
  if (series.empty()) throw PipelineError(png.string() + ": nothing to plot");
  std::filesystem::path dat = png, gp = png;
  dat.replace_extension(".dat");
  gp.replace_extension(".gp");
  std::ostringstream data;
  data.precision(10);
  for (const PlotSeries& s : series) {
    if (s.points.empty()) throw PipelineError(png.string() + ": series '" + s.title + "' has no points");
    data << "# " << s.title << "\n";
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y))
        throw PipelineError(png.string() + ": series '" + s.title + "' has a non-finite point (" + std::to_string(x) + ", " + std::to_string(y) + ")");
      data << x << " " << y << "\n";
    }
    data << "\n\n";  // a gnuplot data block per series
  }
  write_file_atomically<PipelineError>(dat, data.str());
  write_file_atomically<PipelineError>(gp, internal::plot_script(png, dat, series, options));
  // gnuplot draws into a temporary PNG (a script of its own that says so), renamed over png.
  write_atomically<PipelineError>(png, [&](const std::filesystem::path& tmp_png) {
    const std::filesystem::path tmp_gp = temporary_sibling(gp);
    const CleanupRegistration cleanup(tmp_gp);
    write_file_atomically<PipelineError>(tmp_gp, internal::plot_script(tmp_png, dat, series, options));
    const std::string command = "gnuplot " + internal::gnuplot_quote(tmp_gp.string()) + " 2>/dev/null";
    const int status = std::system(command.c_str());
    std::error_code ec;
    std::filesystem::remove(tmp_gp, ec);
    if (status != 0 || !std::filesystem::exists(tmp_png) || std::filesystem::file_size(tmp_png, ec) == 0)
      throw PipelineError(png.string() + ": gnuplot " + gp.string() + " failed (status " + std::to_string(status) +
                          "; is gnuplot with the pngcairo terminal installed? Debian: gnuplot-nox)");
  });
}

}  // namespace hudor::pipeline
