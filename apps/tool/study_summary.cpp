// A study's summary: the rows in the suite's order, the ranking per variation, summary.csv,
// summary.md, the report's table and the figures.
#include "tool/study.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "tool/common.hpp"

namespace anpc::tool {

namespace {

// Linear interpolation between order statistics (the "linear" definition), infinities kept.
double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double frac = pos - static_cast<double>(i);
  if (frac == 0.0 || i + 1 >= v.size()) return v[i];
  if (std::isinf(v[i + 1])) return kInf;
  return v[i] + frac * (v[i + 1] - v[i]);
}

// The index of `name` in `items`, or -1.
template <typename T>
int index_of(const std::vector<T>& items, const std::string& name) {
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return static_cast<int>(i);
  return -1;
}

std::string millimetres(double m) {
  if (std::isinf(m)) return "lost";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", m * 1e3);
  return text;
}

}  // namespace

std::vector<StudyRow> ordered_rows(const Suite& suite, std::vector<StudyRow> rows) {
  // Each row's (variation, controller, seed) indices, found once.
  std::vector<std::pair<std::array<std::size_t, 3>, std::size_t>> keys;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const StudyRow& r = rows[i];
    const int v = index_of(suite.variations, r.scenario);
    const int c = index_of(suite.controllers, r.controller);
    const auto s = std::find(suite.seeds.begin(), suite.seeds.end(), r.seed);
    if (v < 0 || c < 0 || s == suite.seeds.end()) {
      throw io::InputError("study: the run " + r.scenario + " / " + r.controller + " / seed " +
                           std::to_string(r.seed) + " is not one of the suite's");
    }
    keys.push_back({{static_cast<std::size_t>(v), static_cast<std::size_t>(c),
                     static_cast<std::size_t>(s - suite.seeds.begin())},
                    i});
  }
  std::sort(keys.begin(), keys.end());
  std::vector<StudyRow> sorted;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const StudyRow& r = rows[keys[k].second];
    if (k > 0 && keys[k].first == keys[k - 1].first) {
      throw io::InputError("study: the run " + r.scenario + " / " + r.controller + " / seed " +
                           std::to_string(r.seed) + " is there twice");
    }
    sorted.push_back(std::move(rows[keys[k].second]));
  }
  rows = std::move(sorted);
  const std::size_t expected =
      suite.variations.size() * suite.controllers.size() * suite.seeds.size();
  if (rows.size() != expected) {
    throw io::InputError("study: " + std::to_string(rows.size()) + " runs of the suite's " +
                         std::to_string(expected) + " are there; a shard is missing");
  }
  return rows;
}

std::vector<SummaryRow> summarise(const Suite& suite, const std::vector<StudyRow>& rows) {
  std::vector<SummaryRow> out;
  for (const auto& v : suite.variations) {
    const std::size_t first = out.size();
    for (const auto& c : suite.controllers) {
      SummaryRow s{v.name, c.name};
      std::vector<double> rms;
      for (const auto& r : rows) {
        if (r.scenario != v.name || r.controller != c.name) continue;
        ++s.runs;
        if (r.lost()) ++s.lost;
        s.velocity_reversals += r.metrics.velocity_reversals_whole_run;
        rms.push_back(r.position_rms_after_m());
      }
      if (rms.empty()) continue;
      s.median_m = quantile(rms, 0.5);
      s.p90_m = quantile(rms, 0.9);
      s.worst_m = *std::max_element(rms.begin(), rms.end());
      out.push_back(s);
    }
    if (out.size() == first) continue;
    auto better = [](const SummaryRow& a, const SummaryRow& b) {
      if (a.lost != b.lost) return a.lost < b.lost;
      if (a.median_m != b.median_m) return a.median_m < b.median_m;
      return a.p90_m < b.p90_m;
    };
    std::min_element(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), better)->winner =
        true;
  }
  return out;
}

std::string summary_csv(const std::vector<SummaryRow>& rows) {
  io::CsvText csv({"scenario", "controller", "runs", "lost", "median_position_rms_after_m",
                   "p90_position_rms_after_m", "worst_position_rms_after_m", "velocity_reversals",
                   "winner"});
  for (const auto& r : rows) {
    csv.row({r.scenario, r.controller},
            {static_cast<double>(r.runs), static_cast<double>(r.lost), r.median_m, r.p90_m,
             r.worst_m, static_cast<double>(r.velocity_reversals), r.winner ? 1.0 : 0.0});
  }
  return csv.str();
}

std::string summary_markdown(const Suite& suite, const std::vector<SummaryRow>& rows) {
  std::ostringstream md;
  md << "# Study " << suite.name << "\n\n"
     << "Position RMS after the transient, |(e_x, e_y)| in mm, over " << suite.seeds.size()
     << " seeds; a lost run ranks last (\"lost\"). The winner of each scenario (**bold**) has "
        "the fewest lost runs, then the smallest median, then the smallest 90th percentile. "
        "Reversals: the velocity reversals of the runs from their start, summed over the "
        "seeds.\n\n"
     << "| scenario | controller | runs | lost | median | p90 | worst | reversals, whole runs |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& r : rows) {
    const std::string b = r.winner ? "**" : "";
    md << "| " << r.scenario << " | " << b << r.controller << b << " | " << r.runs << " | "
       << r.lost << " | " << b << millimetres(r.median_m) << b << " | " << millimetres(r.p90_m)
       << " | " << millimetres(r.worst_m) << " | " << r.velocity_reversals << " |\n";
  }
  md << "\nWinners:";
  for (const auto& r : rows)
    if (r.winner) md << " " << r.scenario << ": " << r.controller << ";";
  md << "\n";
  return md.str();
}

plot::BoxPlot study_box_plot(const Suite& suite, const std::vector<StudyRow>& rows) {
  plot::BoxPlot f{"study_position_rms",
                  "Position RMS after the transient, over " + std::to_string(suite.seeds.size()) +
                      " seeds (box: quartiles; whiskers: smallest and largest)",
                  "|(e_x, e_y)| RMS after the transient [mm]",
                  {},
                  {},
                  {},
                  true};
  for (const auto& v : suite.variations) f.groups.push_back(v.name);
  for (const auto& c : suite.controllers) f.series.push_back(c.name);
  f.boxes.assign(f.groups.size(), std::vector<plot::Box>(f.series.size()));
  for (std::size_t v = 0; v < f.groups.size(); ++v) {
    for (std::size_t c = 0; c < f.series.size(); ++c) {
      std::vector<double> mm;
      plot::Box& b = f.boxes[v][c];
      for (const auto& r : rows) {
        if (r.scenario != f.groups[v] || r.controller != f.series[c]) continue;
        if (r.lost()) {
          ++b.left_out;
        } else {
          mm.push_back(r.position_rms_after_m() * 1e3);
        }
      }
      b.drawn = static_cast<int>(mm.size());
      if (mm.empty()) continue;
      b.low = quantile(mm, 0.0);
      b.q1 = quantile(mm, 0.25);
      b.median = quantile(mm, 0.5);
      b.q3 = quantile(mm, 0.75);
      b.high = quantile(mm, 1.0);
    }
  }
  return f;
}

plot::HeatMap study_heat_map(const Suite& suite, const std::vector<SummaryRow>& summary) {
  plot::HeatMap f{"study_median_heat_map",
                  "Median position RMS after the transient [mm]",
                  "log10 median [mm]",
                  {},
                  {},
                  {},
                  {},
                  true};
  for (const auto& v : suite.variations) f.rows.push_back(v.name);
  for (const auto& c : suite.controllers) f.columns.push_back(c.name);
  f.values.assign(f.rows.size(), std::vector<double>(f.columns.size(), kNaN));
  f.cell_text.assign(f.rows.size(), std::vector<std::string>(f.columns.size()));
  for (const auto& s : summary) {
    const int v = index_of(suite.variations, s.scenario);
    const int c = index_of(suite.controllers, s.controller);
    if (v < 0 || c < 0) continue;
    const auto vi = static_cast<std::size_t>(v), ci = static_cast<std::size_t>(c);
    f.values[vi][ci] = s.median_m * 1e3;
    f.cell_text[vi][ci] =
        millimetres(s.median_m) + (s.lost > 0 ? " (" + std::to_string(s.lost) + " lost)" : "");
  }
  return f;
}

report::Table summary_table(const std::vector<SummaryRow>& summary) {
  report::Table t{"summary",
                  "Position RMS after the transient [mm], per scenario and controller",
                  {"scenario", "controller", "runs", "lost", "median", "p90", "worst",
                   "velocity reversals, whole runs"},
                  {},
                  {}};
  for (const auto& r : summary) {
    t.rows.push_back({r.scenario, r.controller, std::to_string(r.runs), std::to_string(r.lost),
                      millimetres(r.median_m), millimetres(r.p90_m), millimetres(r.worst_m),
                      std::to_string(r.velocity_reversals)});
    t.strong.push_back(r.winner);
  }
  return t;
}

}  // namespace anpc::tool
