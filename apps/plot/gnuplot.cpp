#include "plot/gnuplot.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include "io/error.hpp"

namespace anpc::plot {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void append_number(std::string& s, double v) {
  if (!std::isfinite(v)) {
    s += "NaN";
    return;
  }
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  s.append(buffer, r.ptr);
}

std::string plot_command(const Figure& f, int panel, int last_panel) {
  std::string s = "plot ";
  bool first = true;
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    const Series& series = f.series[i];
    if (std::clamp(series.panel, 0, last_panel) != panel) continue;
    if (!first) s += ", ";
    first = false;
    s += "$d" + std::to_string(i) + " using 1:2 with " + series.style + " lw 2";
    // The figure's i-th colour, as in a one-panel plot, so that no two panels share one.
    if (series.colour > 0) {
      s += " lc " + std::to_string(series.colour);
    } else if (last_panel > 0) {
      s += " lc " + std::to_string(i + 1);
    }
    if (!series.dash.empty()) s += " dt " + series.dash;
    s += series.title.empty() ? std::string(" notitle") : " title " + quoted(series.title);
  }
  if (first) s += "NaN notitle";  // a panel without series stays in the layout, empty
  return s + "\n";
}

// The smallest of 1, 2, 2.5, 5 times a power of ten that is at least `v` (> 0).
double nice_step(double v) {
  const double decade = std::pow(10.0, std::floor(std::log10(v)));
  for (double m : {1.0, 2.0, 2.5, 5.0}) {
    if (m * decade >= v * (1 - 1e-9)) return m * decade;
  }
  return 10 * decade;
}

// Ranges, tics and tic labels of a figure with equal axes, readable for any extent (from
// millimetres to a diverged run's 1e7 m): the narrower axis widened to at least a third of the
// wider, since the same scale would otherwise leave it a sliver whose tic labels run together;
// one tic step for both axes, six or fewer to the wider; labels of as many digits as the step
// needs, with powers of ten as x10^n.
std::string equal_axes_settings(const Figure& f) {
  std::string s = "set size ratio -1\n";
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (const Series& series : f.series) {
    for (std::size_t k = 0; k < series.x.size() && k < series.y.size(); ++k) {
      const double p[2] = {series.x[k], series.y[k]};
      if (!std::isfinite(p[0]) || !std::isfinite(p[1])) continue;
      for (int a = 0; a < 2; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
      }
    }
  }
  const double wide = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  if (!(wide > 0) || !std::isfinite(wide)) return s;  // no points, one point, or overflow
  const double step = nice_step(wide / 6);
  double largest = 0;  // the largest |tic value|
  for (int a = 0; a < 2; ++a) {
    const std::string axis = a == 0 ? "x" : "y";
    const double span = hi[a] - lo[a];
    if (span < wide / 3) {
      // Out to whole tic steps, so that the range ends on tics (the wider one's autoscale does).
      const double centre = (lo[a] + hi[a]) / 2;
      lo[a] = std::floor((centre - wide / 6) / step) * step;
      hi[a] = std::ceil((centre + wide / 6) / step) * step;
      s += "set " + axis + "range [";
      append_number(s, lo[a]);
      s += ':';
      append_number(s, hi[a]);
      s += "]\n";
    }
    largest = std::max({largest, std::abs(lo[a]) + step, std::abs(hi[a]) + step});
    s += "set " + axis + "tics ";
    append_number(s, step);
    s += '\n';
  }
  const int digits = std::clamp(
      static_cast<int>(std::floor(std::log10(largest)) - std::floor(std::log10(step))) + 2, 2, 8);
  s += "set format xy \"%." + std::to_string(digits) + "h\"\n";
  return s;
}

std::string script(const Figure& f, const std::string& terminal, const std::string& output) {
  std::string s;
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    s += "$d" + std::to_string(i) + " << EOD\n";
    const Series& series = f.series[i];
    for (std::size_t k = 0; k < series.x.size() && k < series.y.size(); ++k) {
      append_number(s, series.x[k]);
      s += ' ';
      append_number(s, series.y[k]);
      s += '\n';
    }
    s += "EOD\n";
  }
  s += terminal + "\nset output " + quoted(output) + "\n";
  s += "set grid\nset key outside right top box\nset border lw 1.2\n";
  if (f.equal_axes) s += equal_axes_settings(f);
  const int last_panel = static_cast<int>(f.lower_panel_y_labels.size());
  if (last_panel == 0) {
    s += "set title " + quoted(f.title) + "\nset xlabel " + quoted(f.x_label) + "\nset ylabel " +
         quoted(f.y_label) + "\n";
    s += plot_command(f, 0, 0);
  } else {
    // Stacked panels in fixed margins (so that their x axes line up whatever their tic labels
    // and keys; the left one in characters, room for a label like -1.25x10^10 and the y label),
    // over one x range: the data's.
    double x_lo = INFINITY, x_hi = -INFINITY;
    for (const Series& series : f.series) {
      for (double x : series.x) {
        if (!std::isfinite(x)) continue;
        x_lo = std::min(x_lo, x);
        x_hi = std::max(x_hi, x);
      }
    }
    s += "set multiplot layout " + std::to_string(last_panel + 1) + ",1 title " + quoted(f.title) +
         " margins char 15, screen 0.78, screen 0.1, screen 0.92 spacing 0,0.07\n";
    if (x_lo < x_hi) {
      s += "set xrange [";
      append_number(s, x_lo);
      s += ':';
      append_number(s, x_hi);
      s += "]\n";
    }
    for (int p = 0; p <= last_panel; ++p) {
      const bool bottom_panel = p == last_panel;
      s += "set ylabel " +
           quoted(p == 0 ? f.y_label : f.lower_panel_y_labels[static_cast<std::size_t>(p - 1)]) +
           "\n";
      s += "set xlabel " + quoted(bottom_panel ? f.x_label : std::string()) + "\n";
      s += bottom_panel ? "set format x\n" : "set format x \"\"\n";
      // A panel whose curves all have no title has no key (an empty box otherwise).
      const bool titled = std::any_of(f.series.begin(), f.series.end(), [&](const Series& x) {
        return std::clamp(x.panel, 0, last_panel) == p && !x.title.empty();
      });
      s += titled ? "set key\n" : "unset key\n";
      s += plot_command(f, p, last_panel);
    }
    s += "unset multiplot\n";
  }
  s += "unset output\n";
  return s;
}

void run_gnuplot(const std::string& text, const std::string& what) {
  FILE* pipe = ::popen("gnuplot 2>/dev/null", "w");
  if (pipe == nullptr) throw io::InputError("cannot start gnuplot for " + what);
  std::fwrite(text.data(), 1, text.size(), pipe);
  const int status = ::pclose(pipe);
  if (status != 0) {
    throw io::InputError("gnuplot failed drawing " + what +
                         " (is gnuplot with the svg and pngcairo terminals installed?)");
  }
}

}  // namespace

bool gnuplot_available() {
  return std::system("gnuplot -e 'set terminal pngcairo; set terminal svg' >/dev/null 2>&1") == 0;
}

namespace {

// Writes DIR/NAME.svg and .png from `script_for(terminal, output)`, each through a temporary file
// and a rename.
void render_script(
    const std::string& name, const std::filesystem::path& dir,
    const std::function<std::string(const std::string&, const std::string&)>& script_for) {
  const std::string tag = ".tmp" + std::to_string(::getpid());
  for (const auto& [extension, terminal] :
       {std::pair<std::string, std::string>{
            "svg",
            "set terminal svg size 900,600 dynamic enhanced font 'Sans,12' background rgb 'white'"},
        std::pair<std::string, std::string>{"png",
                                            "set terminal pngcairo size 1200,800 enhanced font "
                                            "'Sans,13' background rgb 'white'"}}) {
    const auto final_path = dir / (name + "." + extension);
    const auto tmp = dir / ("." + name + tag + "." + extension);
    run_gnuplot(script_for(terminal, tmp.string()), final_path.string());
    std::error_code ec;
    std::filesystem::rename(tmp, final_path, ec);
    if (ec) {
      std::filesystem::remove(tmp, ec);
      throw io::InputError("cannot write " + final_path.string());
    }
  }
}

// `set xtics (...)` naming positions 0, 1, ... by `names`.
std::string named_tics(const std::string& axis, const std::vector<std::string>& names,
                       double first = 0.0, double step = 1.0) {
  std::string s = "set " + axis + "tics (";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) s += ", ";
    s += quoted(names[i]) + " ";
    append_number(s, first + step * static_cast<double>(i));
  }
  return s + ")\n";
}

std::string box_script(const BoxPlot& f, const std::string& terminal, const std::string& output) {
  const std::size_t n = f.series.size();
  const double width = 0.8 / static_cast<double>(std::max<std::size_t>(n, 1));
  std::string s, labels, plot;
  // Per series one block: x, q1, low, high, q3, median of each group's box (candlesticks: a
  // box of identical samples draws too, where gnuplot's boxplot style gives up).
  for (std::size_t k = 0; k < n; ++k) {
    const std::string block = "$b" + std::to_string(k);
    s += block + " << EOD\n";
    for (std::size_t g = 0; g < f.groups.size(); ++g) {
      const Box& b = f.boxes[g][k];
      const double x = static_cast<double>(g) - 0.4 + width * (static_cast<double>(k) + 0.5);
      if (b.left_out > 0) {
        labels += "set label " + quoted(std::to_string(b.left_out) + " lost") + " at first ";
        append_number(labels, x);
        labels += ", graph 0.97 right rotate by 90 tc rgb 'red' font ',9'\n";
      }
      if (b.drawn == 0) continue;
      for (double v : {x, b.q1, b.low, b.high, b.q3, b.median}) {
        append_number(s, v);
        s += ' ';
      }
      s += '\n';
    }
    s += "EOD\n";
    const bool any = std::any_of(f.boxes.begin(), f.boxes.end(),
                                 [k](const std::vector<Box>& group) { return group[k].drawn > 0; });
    if (!any) continue;  // gnuplot refuses a series without points
    if (!plot.empty()) plot += ", ";
    const std::string colour = " lc " + std::to_string(k + 1);
    plot += block + " using 1:2:3:4:5 with candlesticks whiskerbars" + colour + " fs solid 0.35" +
            " title " + quoted(f.series[k]) + ", " + block + " using 1:6:6:6:6 with candlesticks" +
            colour + " lw 2 notitle";
  }
  s += terminal + "\nset output " + quoted(output) + "\n";
  s += "set grid ytics\nset key outside right top box\nset border lw 1.2\n";
  s += "set boxwidth ";
  append_number(s, width * 0.9);
  s += "\nset xrange [-0.6:";
  append_number(s, static_cast<double>(f.groups.size()) - 0.4);
  s += "]\n" + named_tics("x", f.groups) + "set xtics rotate by -30 left\n";
  if (f.log_y) s += "set logscale y\n";
  s += "set title " + quoted(f.title) + "\nset ylabel " + quoted(f.y_label) + "\n" + labels;
  // Nothing drawn (every run lost): an empty frame with its labels, on a range of its own.
  if (plot.empty()) s += f.log_y ? "set yrange [1:1000]\n" : "set yrange [0:1]\n";
  s += "plot " + (plot.empty() ? std::string("NaN notitle") : plot) + "\nunset output\n";
  return s;
}

std::string heat_script(const HeatMap& f, const std::string& terminal, const std::string& output) {
  std::string s = "$m << EOD\n";
  std::string labels;
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& row : f.values) {
    for (double v : row) {
      if (std::isfinite(v) && (!f.log_colour || v > 0)) {
        const double c = f.log_colour ? std::log10(v) : v;
        lo = std::min(lo, c);
        hi = std::max(hi, c);
      }
    }
  }
  if (!(lo <= hi)) lo = 0, hi = 1;
  if (lo == hi) hi = lo + 1;
  for (std::size_t r = 0; r < f.rows.size(); ++r) {
    for (std::size_t c = 0; c < f.columns.size(); ++c) {
      const double v = f.values[r][c];
      const bool finite = std::isfinite(v) && (!f.log_colour || v > 0);
      append_number(s, static_cast<double>(c));
      s += ' ';
      append_number(s, static_cast<double>(r));
      s += ' ';
      append_number(s, finite ? (f.log_colour ? std::log10(v) : v) : hi);  // lost: the worst
      s += '\n';
      labels += "set label " + quoted(finite ? f.cell_text[r][c] : "lost") + " at ";
      append_number(labels, static_cast<double>(c));
      labels += ", ";
      append_number(labels, static_cast<double>(r));
      labels += " center front font ',10'\n";
    }
    s += '\n';
  }
  s += "EOD\n" + terminal + "\nset output " + quoted(output) + "\n";
  s += "set title " + quoted(f.title) + "\nset border lw 1.2\nunset key\n";
  s += named_tics("x", f.columns) + named_tics("y", f.rows);
  s += "set xtics rotate by -30 left\n";
  s += "set palette defined (0 '#e8f4e8', 0.5 '#fff2b3', 1 '#f4a582')\n";
  s += "set cbrange [";
  append_number(s, lo);
  s += ':';
  append_number(s, hi);
  s += "]\nset cblabel " + quoted(f.value_label) + "\n";
  s += "set xrange [-0.5:";
  append_number(s, static_cast<double>(f.columns.size()) - 0.5);
  s += "]\nset yrange [";
  append_number(s, static_cast<double>(f.rows.size()) - 0.5);
  s += ":-0.5]\n" + labels + "plot $m using 1:2:3 with image\nunset output\n";
  return s;
}

}  // namespace

void render(const BoxPlot& figure, const std::filesystem::path& dir) {
  render_script(figure.name, dir, [&](const std::string& terminal, const std::string& output) {
    return box_script(figure, terminal, output);
  });
}

void render(const HeatMap& figure, const std::filesystem::path& dir) {
  render_script(figure.name, dir, [&](const std::string& terminal, const std::string& output) {
    return heat_script(figure, terminal, output);
  });
}

void render(const Figure& figure, const std::filesystem::path& dir) {
  render_script(figure.name, dir, [&](const std::string& terminal, const std::string& output) {
    return script(figure, terminal, output);
  });
}

}  // namespace anpc::plot
