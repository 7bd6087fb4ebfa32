#pragma once
// PNG line plots through gnuplot (Debian's gnuplot-nox, pngcairo terminal), started without a
// shell: the data and the script are written beside the PNG (<name>.dat, <name>.gp), so a plot can
// be restyled and re-run by hand. Every file is replaced atomically. Failures name the file and
// gnuplot's exit status.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "hudor/core/files.hpp"
#include "hudor/core/png.hpp"
#include "hudor/core/process.hpp"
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
/// A gnuplot single-quoted string: nothing in it is interpreted (no backslash escapes, no
/// backquote command substitution, which double quotes do not stop, no macros); a quote is
/// doubled, and a control character (a newline would end the command) becomes a space.
[[nodiscard]] inline std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'') out += "''";
    else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) out += ' ';
    else out += c;
  }
  return out + "'";
}

/// The gnuplot script that draws series from the data file dat into png, both named relative to
/// the folder gnuplot runs in (the plot's own): the script holds no path of the caller's.
[[nodiscard]] inline std::string plot_script(const std::string& png, const std::string& dat, const std::vector<PlotSeries>& series,
                                             const PlotOptions& options) {
  std::ostringstream out;
  out << "set terminal pngcairo size " << options.width_px << "," << options.height_px << " noenhanced\n"
      << "set output " << gnuplot_quote(png) << "\n"
      << "set title " << gnuplot_quote(options.title) << "\n"
      << "set xlabel " << gnuplot_quote(options.x_label) << "\n"
      << "set ylabel " << gnuplot_quote(options.y_label) << "\n"
      << "set grid\nset key outside right top\n";
  if (options.y_reversed) out << "set yrange [*:*] reverse\n";
  if (options.equal_axes) out << "set size ratio -1\n";
  out << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i)
    out << (i ? ", \\\n     " : "") << gnuplot_quote(dat) << " index " << i << " using 1:2 with " << series[i].style << " title "
        << gnuplot_quote(series[i].title);
  out << "\n";
  return out.str();
}

}  // namespace internal

/// Writes png (and png with .dat / .gp extensions) from the series, each file atomically (a kill
/// leaves the old file or the new one). gnuplot runs without a shell (run_program), in a temporary
/// folder beside png, on a script and data of fixed names there; the kept .gp names its files
/// relative to its own folder (`cd` there and `gnuplot reward.gp` redraws it). Throws
/// PipelineError when a series is empty, a value is not finite, or gnuplot fails (with the first
/// line it wrote on its standard error).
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
  write_file_atomically<PipelineError>(gp, internal::plot_script(png.filename().string(), dat.filename().string(), series, options));
  // gnuplot draws into the temporary PNG, in its folder, from copies of the data and the script.
  write_atomically<PipelineError>(png, [&](const std::filesystem::path& tmp_png) {
    const std::filesystem::path folder = tmp_png.parent_path();
    write_file<PipelineError>(folder / "plot.dat", data.str());  // in the private folder: written in place
    write_file<PipelineError>(folder / "plot.gp", internal::plot_script("plot.png", "plot.dat", series, options));
    const ProgramEnding ending = run_program<PipelineError>({"gnuplot", "plot.gp"}, folder, folder / "gnuplot.err");
    std::string why;
    std::error_code ec;
    if (!ending.ok()) {
      const std::string err = read_file<PipelineError>(folder / "gnuplot.err");
      why = ending.describe() + (err.empty() ? "" : ": " + err.substr(0, err.find('\n')));
    } else if (!std::filesystem::exists(folder / "plot.png", ec) || !png_problem(read_file<PipelineError>(folder / "plot.png")).empty()) {
      why = "it wrote no whole PNG (a full disk or a file-size limit?)";
    } else {
      std::filesystem::rename(folder / "plot.png", tmp_png, ec);
      if (ec) why = "renaming its PNG failed: " + ec.message();
    }
    if (!why.empty())
      throw PipelineError(png.string() + ": gnuplot " + gp.string() + " failed (" + why +
                          "; is gnuplot with the pngcairo terminal installed? Debian: gnuplot-nox)");
  });
}

}  // namespace hudor::pipeline
