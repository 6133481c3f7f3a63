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
};

struct Figure {
  std::string name;  ///< file stem
  std::string title;
  std::string x_label, y_label;  ///< with units, e.g. "t [s]"
  std::vector<Series> series;
  bool equal_axes = false;  ///< same scale on x and y (paths)
};

/// True when a gnuplot with the svg and pngcairo terminals is on the PATH.
[[nodiscard]] bool gnuplot_available();

/// Writes DIR/NAME.svg and DIR/NAME.png. Throws io::InputError when gnuplot fails.
void render(const Figure& figure, const std::filesystem::path& dir);

}  // namespace anpc::plot
