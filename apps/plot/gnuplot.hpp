#pragma once
// Figures through gnuplot: each figure is written as SVG and PNG, via temporary files and a
// rename, so that a failed run leaves no half-drawn picture.

#include <filesystem>
#include <string>
#include <vector>

namespace anpc::plot {

struct Series {
  std::string title;
  std::vector<double> x, y;
  std::string style = "lines";  ///< a gnuplot style: lines, points, linespoints, steps
  std::string dash;             ///< empty for solid, else a gnuplot dash type such as "2"
  int panel = 0;                ///< 0 the figure's top panel, k its k-th lower panel
};

struct Figure {
  std::string name;  ///< file stem
  std::string title;
  std::string x_label, y_label;  ///< with units, e.g. "t [s]"
  std::vector<Series> series;
  /// Same scale on x and y (paths), with ranges and tic labels that read at any extent, from
  /// millimetres to a diverged run's 1e7 m.
  bool equal_axes = false;
  /// Panels stacked below the top one (whose y label is y_label), one per y label, sharing its x
  /// axis: for quantities of other units. Empty for a figure of one panel.
  std::vector<std::string> lower_panel_y_labels{};
};

/// True when a gnuplot with the svg and pngcairo terminals is on the PATH.
[[nodiscard]] bool gnuplot_available();

/// Writes DIR/NAME.svg and DIR/NAME.png. Throws io::InputError when gnuplot fails.
void render(const Figure& figure, const std::filesystem::path& dir);

}  // namespace anpc::plot
