#pragma once
// Figures through gnuplot: each figure is written as SVG and PNG, via temporary files and a
// rename, so that a failed run leaves no half-drawn picture.

#include <filesystem>
#include <string>
#include <vector>

namespace anpc::plot {

struct Series {
  std::string title;  ///< in the key; none when empty
  std::vector<double> x, y;
  std::string style = "lines";  ///< a gnuplot style: lines, points, linespoints, steps
  std::string dash;             ///< empty for solid, else a gnuplot dash type such as "2"
  int panel = 0;                ///< 0 the figure's top panel, k its k-th lower panel
  /// 0: the figure's colour for this series' place in the list; k > 0: the colour of the k-th
  /// series (a lower panel's curve of the same thing as a top one's).
  int colour = 0;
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

/// One box of a box plot: the quartiles and the extremes of the samples drawn (whiskers from the
/// smallest to the largest), and how many samples were left out (a lost run).
struct Box {
  double low = 0, q1 = 0, median = 0, q3 = 0, high = 0;
  int drawn = 0;     ///< samples behind the box; no box when 0
  int left_out = 0;  ///< counted above the box
};

/// For each group (a tic on the x axis) one box per series, side by side.
struct BoxPlot {
  std::string name;
  std::string title;
  std::string y_label;
  std::vector<std::string> groups;
  std::vector<std::string> series;
  std::vector<std::vector<Box>> boxes;  ///< [group][series]
  bool log_y = false;
};

/// A table of numbers as coloured cells, each labelled with its value (`cell_text`, or "lost" for
/// a value that is not finite); the colour follows log10 of the value when `log_colour`.
struct HeatMap {
  std::string name;
  std::string title;
  std::string value_label;
  std::vector<std::string> rows, columns;
  std::vector<std::vector<double>> values;  ///< [row][column]
  std::vector<std::vector<std::string>> cell_text;
  bool log_colour = false;
};

/// True when a gnuplot with the svg and pngcairo terminals is on the PATH.
[[nodiscard]] bool gnuplot_available();

/// Writes DIR/NAME.svg and DIR/NAME.png. Throws io::InputError when gnuplot fails.
void render(const Figure& figure, const std::filesystem::path& dir);
void render(const BoxPlot& figure, const std::filesystem::path& dir);
void render(const HeatMap& figure, const std::filesystem::path& dir);

}  // namespace anpc::plot
