#include "report/html_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "anpc/sim/metric_table.hpp"
#include "io/error.hpp"
#include "io/metrics_table.hpp"
#include "report/assets.hpp"

namespace anpc::report {

namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double v, const char* format = "%.3g") {
  if (!std::isfinite(v)) return "–";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

std::string triple(const Pose& p, const char* format = "%.3g") {
  return number(p.x(), format) + ", " + number(p.y(), format) + ", " + number(p.z(), format);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::input_error(path.string(), "", "cannot read the figure");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces every {{key}} of `text` by its value.
std::string fill(std::string text, const std::map<std::string, std::string>& values) {
  for (const auto& [key, value] : values) {
    const std::string mark = "{{" + key + "}}";
    for (std::size_t at = text.find(mark); at != std::string::npos;
         at = text.find(mark, at + value.size())) {
      text.replace(at, mark.size(), value);
    }
  }
  return text;
}

// A value of "key\tvalue" lines is a table of settings; any other value is text.
std::string setup_value_html(const std::string& value) {
  if (value.find('\t') == std::string::npos) return escape(value);
  std::string s = "<table class=\"settings\">";
  std::size_t start = 0;
  while (start < value.size()) {
    std::size_t end = value.find('\n', start);
    if (end == std::string::npos) end = value.size();
    const std::string line = value.substr(start, end - start);
    const std::size_t tab = line.find('\t');
    if (tab != std::string::npos) {
      s += "<tr><td class=\"text\">" + escape(line.substr(0, tab)) + "</td><td class=\"text\">" +
           escape(line.substr(tab + 1)) + "</td></tr>";
    }
    start = end + 1;
  }
  return s + "</table>";
}

std::string setup_html(const Document& d) {
  std::string s;
  for (const auto& [label, value] : d.setup) {
    s += "<dt>" + escape(label) + "</dt><dd>" + setup_value_html(value) + "</dd>\n";
  }
  return s;
}

// The figures the results table shows after the paper's MSE, in its order.
const std::vector<const sim::MetricColumn*>& result_columns() {
  static const std::vector<const sim::MetricColumn*> c = sim::metrics_named(
      {"rms_after_x", "rms_after_y", "rms_after_theta", "max_after_x", "max_after_y",
       "max_after_theta", "control_effort", "velocity_reversals_whole_run",
       "velocity_reversals_after_transient", "peak_speed_mps"});
  return c;
}

std::string table_html(const std::vector<ResultRow>& rows) {
  if (rows.empty()) return "";
  std::string s =
      "<h2>Mean-square errors beside the paper's</h2>\n<table id=\"results\">\n<tr><th "
      "class=\"text\">case</th><th>N</th><th>seed</th>"
      "<th>MSE x, y [m²], θ [rad²]</th><th>paper's MSE</th><th>ratio (ours / paper)</th>"
      "<th>transient [s]</th>";
  for (const sim::MetricColumn* c : result_columns()) {
    s += "<th title=\"" + escape(std::string(c->what)) + "\">" + escape(std::string(c->name)) +
         (c->unit.empty() || c->unit == "1" ? "" : " [" + escape(std::string(c->unit)) + "]") +
         "</th>";
  }
  s += "<th class=\"text\">tracking</th></tr>\n";
  for (const auto& r : rows) {
    const sim::Metrics& m = r.metrics;
    s += "<tr><td class=\"text\">" + escape(r.scenario) + "</td><td>" + std::to_string(r.horizon) +
         "</td><td>" + std::to_string(r.seed) + "</td><td>" + triple(m.mse) + "</td><td>" +
         (r.paper_mse ? triple(*r.paper_mse) : "–") + "</td><td>" +
         (r.paper_mse ? triple(m.mse.cwiseQuotient(*r.paper_mse), "%.2f") : "–") + "</td><td>" +
         number(r.transient_s) + "</td>";
    for (const sim::MetricColumn* c : result_columns()) {
      const double v = c->get(m);
      s += "<td>" + (c->kind == sim::MetricKind::Count ? number(v, "%.0f") : number(v)) + "</td>";
    }
    s += "<td class=\"text\">" +
         (m.lost ? "<strong>lost at " + number(m.lost->t_s, "%g") + " s</strong>"
                 : std::string("ok")) +
         "</td></tr>\n";
  }
  return s + "</table>\n";
}

std::string tables_html(const std::vector<Table>& tables) {
  std::string s;
  for (const auto& t : tables) {
    s += "<h2>" + escape(t.heading) + "</h2>\n<table id=\"" + escape(t.id) + "\">\n<tr>";
    for (const auto& h : t.header) s += "<th class=\"text\">" + escape(h) + "</th>";
    s += "</tr>\n";
    for (std::size_t i = 0; i < t.rows.size(); ++i) {
      const bool strong = i < t.strong.size() && t.strong[i];
      s += strong ? "<tr class=\"strong\">" : "<tr>";
      for (const auto& cell : t.rows[i]) {
        s += "<td class=\"text\">" +
             (strong ? "<strong>" + escape(cell) + "</strong>" : escape(cell)) + "</td>";
      }
      s += "</tr>\n";
    }
    s += "</table>\n";
  }
  return s;
}

std::string warnings_html(const std::vector<ResultRow>& rows) {
  std::string s;
  for (const auto& r : rows) {
    const sim::Metrics& m = r.metrics;
    const std::string run = escape(r.scenario) + ", N = " + std::to_string(r.horizon);
    const std::string id = escape(r.scenario) + "-n" + std::to_string(r.horizon);
    if (m.lost) {
      s += "<div class=\"warning\" id=\"lost-" + id + "\">Tracking lost in " + run + ": " +
           escape(sim::describe(*m.lost)) +
           ". Its run stops there; its figures and numbers cover only the samples before.</div>\n";
    }
    if (m.max_iterations_fraction() > 0.2) {
      s += "<div class=\"warning\" id=\"iterations-" + id + "\">" + run + ": " +
           std::to_string(m.status_counts[static_cast<std::size_t>(Status::MaxIterations)]) +
           " of " + std::to_string(m.samples) +
           " steps stopped on the optimiser's iteration limit.</div>\n";
    }
  }
  return s;
}

// Only in a page with a strip of pictures: a page without one has none of its rules.
constexpr const char* kStripStyle =
    ".strip { display: grid; grid-template-columns: repeat(4, minmax(0, 1fr)); gap: 0.5em;\n"
    "         max-width: 900px; }\n"
    ".strip figure { margin: 0; } .strip img { height: auto; }\n"
    ".strip figcaption { text-align: center; }\n";

std::string strip_html(const FrameStrip& strip) {
  const std::string id = escape(strip.id);
  std::string s = "<figure id=\"frames-" + id + "\" class=\"frames\"><div class=\"strip\">\n";
  for (std::size_t k = 0; k < strip.frames.size(); ++k) {
    const Frame& f = strip.frames[k];
    char index[24];
    std::snprintf(index, sizeof index, "%02zu", k);
    const std::string time = "t = " + number(f.t_s, "%.1f") + " s";
    s += "<figure id=\"frame-" + id + "-" + index + "\"><img alt=\"the run at " + time +
         "\" width=\"" + std::to_string(f.width_px) + "\" height=\"" + std::to_string(f.height_px) +
         "\" src=\"data:image/png;base64," + base64(f.png) + "\"><figcaption>" + time +
         "</figcaption></figure>\n";
  }
  return s + "</div><figcaption>" + escape(strip.caption) + "</figcaption></figure>\n";
}

std::string figures_html(const std::vector<Figure>& figures,
                         const std::vector<FrameStrip>& strips) {
  std::string s;
  for (const auto& strip : strips) {
    const bool follows_one = std::any_of(figures.begin(), figures.end(), [&](const Figure& f) {
      return f.name == strip.after_figure;
    });
    if (!follows_one) s += strip_html(strip);
  }
  for (const auto& f : figures) {
    s += "<figure id=\"fig-" + escape(f.name) + "\"><img alt=\"" + escape(f.caption) +
         "\" src=\"data:image/svg+xml;base64," + base64(read_file(f.svg)) + "\"><figcaption>" +
         escape(f.caption) + "</figcaption></figure>\n";
    for (const auto& strip : strips) {
      if (strip.after_figure == f.name) s += strip_html(strip);
    }
  }
  return s;
}

std::string points(const std::vector<sim::SampleRecord>& samples, bool reference) {
  std::string s;
  for (const auto& r : samples) {
    const double x = reference ? r.reference.x() : r.state.x_m;
    const double y = reference ? r.reference.y() : r.state.y_m;
    s += number(x, "%.4f") + "," + number(y, "%.4f") + " ";
  }
  return s;
}

// The robot in its own frame (x forward, y to the left, metres): body, two wheels with three
// marks each (moved by the script with the distance each wheel rolled), a nose for the heading.
std::string robot_svg(const Animation& a) {
  const double half_axle = a.axle_length_m / 2, r = a.wheel_radius_m;
  const double wheel_width = 0.3 * r, body_half_length = 1.3 * r;
  std::string s = "<g id=\"robot-" + escape(a.id) + "\" transform=\"translate(0 0) rotate(0)\">";
  s += "<rect class=\"body\" x=\"" + number(-body_half_length) + "\" y=\"" +
       number(-(half_axle - wheel_width / 2)) + "\" width=\"" + number(2 * body_half_length) +
       "\" height=\"" + number(2 * half_axle - wheel_width) + "\" stroke-width=\"0.003\"/>";
  for (int w = 0; w < 2; ++w) {
    // Wheel 0 is the right one (y < 0 in the robot's frame), as the data's wheel_r.
    const double y = w == 0 ? -half_axle : half_axle;
    s += "<rect class=\"wheel\" x=\"" + number(-r) + "\" y=\"" + number(y - wheel_width / 2) +
         "\" width=\"" + number(2 * r) + "\" height=\"" + number(wheel_width) + "\"/>";
    for (int k = 0; k < 3; ++k) {
      s += "<line class=\"mark mark-" + std::to_string(w) + "\" x1=\"0\" x2=\"0\" y1=\"" +
           number(y - wheel_width / 2) + "\" y2=\"" + number(y + wheel_width / 2) +
           "\" stroke-width=\"0.004\"/>";
    }
  }
  s += "<polygon class=\"nose\" points=\"" + number(body_half_length) + ",0 " +
       number(body_half_length - 0.4 * r) + "," + number(0.3 * r) + " " +
       number(body_half_length - 0.4 * r) + "," + number(-0.3 * r) + "\"/>";
  return s + "</g>";
}

std::string animation_html(const Animation& a) {
  double x_min = 1e9, x_max = -1e9, y_min = 1e9, y_max = -1e9;
  for (const auto& r : a.samples) {
    for (const auto& [x, y] :
         {std::pair{r.state.x_m, r.state.y_m}, std::pair{r.reference.x(), r.reference.y()}}) {
      x_min = std::min(x_min, x);
      x_max = std::max(x_max, x);
      y_min = std::min(y_min, y);
      y_max = std::max(y_max, y);
    }
  }
  const double margin = 0.1 + 0.05 * std::max(x_max - x_min, y_max - y_min);
  const std::string id = escape(a.id);
  const double t_end = a.samples.empty() ? 0.0 : a.samples.back().t_s;
  // y up: the drawing is flipped, so the viewBox spans -y_max .. -y_min.
  std::string s = "<div class=\"animation\"><h3>" + escape(a.title) + "</h3>\n";
  s += "<svg id=\"anim-" + id + "\" viewBox=\"" + number(x_min - margin, "%.4f") + " " +
       number(-y_max - margin, "%.4f") + " " + number(x_max - x_min + 2 * margin, "%.4f") + " " +
       number(y_max - y_min + 2 * margin, "%.4f") +
       "\" preserveAspectRatio=\"xMidYMid meet\"><g transform=\"scale(1,-1)\">";
  s +=
      "<polyline class=\"ref\" stroke-width=\"0.006\" points=\"" + points(a.samples, true) + "\"/>";
  s += "<polyline id=\"trail-" + id + "\" class=\"trail\" stroke-width=\"0.006\" points=\"\"/>";
  s += "<circle id=\"target-" + id + "\" class=\"target\" r=\"0.012\" cx=\"0\" cy=\"0\"/>";
  s += robot_svg(a) + "</g></svg>\n";
  s += "<div class=\"controls\"><button id=\"play-" + id + "\" type=\"button\">play</button>";
  s += "<input id=\"slider-" + id + "\" type=\"range\" min=\"" +
       number(a.samples.empty() ? 0.0 : a.samples.front().t_s, "%.3f") + "\" max=\"" +
       number(t_end, "%.3f") + "\" step=\"0.05\" value=\"0\" aria-label=\"time\">";
  s += "<span id=\"time-" + id + "\">t = 0.0 s</span></div>\n";
  s += "<p class=\"notes\">dashed: the reference; blue: the path so far; green dot: the reference "
       "point now; the wheel marks move with the distance each wheel rolled. Play runs at 5× "
       "real time.</p></div>\n";
  return s;
}

nlohmann::json animation_json(const Animation& a) {
  std::vector<double> t, x, y, theta, xr, yr, wheel_r, wheel_l;
  double distance_r = 0.0, distance_l = 0.0;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const auto& r = a.samples[k];
    if (k > 0) {
      // Trapezoid of each wheel's speed v -/+ omega L / 2 over the sample.
      const auto& p = a.samples[k - 1];
      const double dt = r.t_s - p.t_s, half = a.axle_length_m / 2;
      distance_r +=
          0.5 * dt *
          (p.state.v_mps + p.state.omega_radps * half + r.state.v_mps + r.state.omega_radps * half);
      distance_l +=
          0.5 * dt *
          (p.state.v_mps - p.state.omega_radps * half + r.state.v_mps - r.state.omega_radps * half);
    }
    t.push_back(r.t_s);
    x.push_back(r.state.x_m);
    y.push_back(r.state.y_m);
    theta.push_back(r.state.theta_rad);
    xr.push_back(r.reference.x());
    yr.push_back(r.reference.y());
    wheel_r.push_back(distance_r);
    wheel_l.push_back(distance_l);
  }
  return {{"id", a.id},
          {"t", t},
          {"x", x},
          {"y", y},
          {"theta", theta},
          {"x_r", xr},
          {"y_r", yr},
          {"wheel_r", wheel_r},
          {"wheel_l", wheel_l},
          {"wheel_radius", a.wheel_radius_m},
          {"axle_length", a.axle_length_m}};
}

}  // namespace

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto n = (static_cast<unsigned>(static_cast<unsigned char>(bytes[i])) << 16) |
                   (static_cast<unsigned>(static_cast<unsigned char>(bytes[i + 1])) << 8) |
                   static_cast<unsigned>(static_cast<unsigned char>(bytes[i + 2]));
    for (int shift : {18, 12, 6, 0}) out += kAlphabet[(n >> shift) & 63U];
  }
  if (const std::size_t rest = bytes.size() - i; rest > 0) {
    unsigned n = static_cast<unsigned>(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2) n |= static_cast<unsigned>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kAlphabet[(n >> 18) & 63U];
    out += kAlphabet[(n >> 12) & 63U];
    out += rest == 2 ? kAlphabet[(n >> 6) & 63U] : '=';
    out += '=';
  }
  return out;
}

nlohmann::json result_json(const ResultRow& row) {
  const sim::Metrics& m = row.metrics;
  auto pose = [](const Pose& p) {
    return nlohmann::json{{"x", p.x()}, {"y", p.y()}, {"theta", p.z()}};
  };
  nlohmann::json j = io::metrics_to_json(m, row.transient_s);
  j["scenario"] = row.scenario;
  j["horizon"] = row.horizon;
  j["seed"] = row.seed;
  j["settings"] = row.settings;
  if (row.paper_mse) {
    j["paper_mse"] = pose(*row.paper_mse);
    j["ratio"] = pose(m.mse.cwiseQuotient(*row.paper_mse));
  } else {
    j["paper_mse"] = nullptr;
    j["ratio"] = nullptr;
  }
  return j;
}

std::string render_html(const Document& d) {
  nlohmann::json data{{"title", d.title},
                      {"animations", nlohmann::json::array()},
                      {"figures", nlohmann::json::array()},
                      {"results", nlohmann::json::array()}};
  std::string animations;
  if (!d.animations.empty()) animations = "<h2>Animations</h2>\n";
  for (const auto& a : d.animations) {
    animations += animation_html(a);
    data["animations"].push_back(animation_json(a));
  }
  for (const auto& f : d.figures) data["figures"].push_back(f.name);
  for (const auto& r : d.results) data["results"].push_back(result_json(r));
  // A JSON blob inside <script> must not contain "</".
  std::string blob = data.dump();
  for (std::size_t at = blob.find("</"); at != std::string::npos; at = blob.find("</", at + 3)) {
    blob.replace(at, 2, "<\\/");
  }
  return fill(assets::kPage, {{"title", escape(d.title)},
                              {"warnings", warnings_html(d.results)},
                              {"setup", setup_html(d)},
                              {"table", table_html(d.results) + tables_html(d.tables)},
                              {"notes", escape(d.notes)},
                              {"animations", animations},
                              {"figures", figures_html(d.figures, d.frame_strips)},
                              {"style", d.frame_strips.empty() ? "" : kStripStyle},
                              {"data", blob},
                              {"script", assets::kScript}});
}

}  // namespace anpc::report
