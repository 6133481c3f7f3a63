#include "tool/study.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

#include "io/builtin_files.hpp"
#include "io/controller_yaml.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/number_text.hpp"
#include "io/scenario_yaml.hpp"
#include "io/table.hpp"
#include "io/yaml_reader.hpp"
#include "tool/common.hpp"
#include "tool/parallel.hpp"
#include "tool/progress.hpp"
#include "tool/run_record.hpp"

namespace anpc::tool {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Names go into CSV fields, file names and HTML ids.
bool is_plain_name(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

std::string checked_name(const io::YamlReader& r) {
  const auto name = r.string("name");
  if (!name) throw r.error("name", "expected a name");
  if (!is_plain_name(*name)) {
    throw r.error("name", "expected letters, digits, '-', '_' or '.', got '" + *name + "'");
  }
  return *name;
}

// A file relative to the suite file when there is one, else the name as given (a built-in
// scenario, io::scenario_by_name_or_file).
std::string relative_to(const io::YamlReader& suite, const std::string& name_or_path) {
  if (name_or_path == "lemniscate" || name_or_path == "square") return name_or_path;
  const std::filesystem::path p(name_or_path);
  if (p.is_absolute()) return p.string();
  const std::filesystem::path beside = std::filesystem::path(suite.file()).parent_path() / p;
  std::error_code ec;
  return std::filesystem::exists(beside, ec) ? beside.string() : name_or_path;
}

// The scenario of `r`'s `scenario` key over `base`: a mapping of scenario keys, or a file.
sim::Scenario scenario_over(const io::YamlReader& r, const std::string& name,
                            const sim::Scenario& base) {
  if (!r.has("scenario")) {
    sim::Scenario s = base;
    s.name = name;
    return s;
  }
  const io::YamlReader m = r.child("scenario");
  if (!m.is_scalar() && !m.is_map()) {
    throw r.error("scenario", "expected a mapping of scenario keys or a file");
  }
  const io::YamlReader keys =
      m.is_scalar() ? io::YamlReader::load_file(
                          io::builtin_or_file(relative_to(r, m.scalar()), "scenario", "").string())
                    : m;
  // A controller section here would be read by nobody: the suite's controllers are the study's.
  if (keys.is_map() && keys.has("controller")) {
    throw keys.error("controller", "a study's controllers are its `controllers:` list");
  }
  return io::read_scenario(keys, name, base);
}

StudyController read_controller_entry(const io::YamlReader& r,
                                      const std::vector<StudyController>& builtins) {
  auto builtin = [&](const std::string& name, const io::YamlReader& at,
                     const std::string& key) -> const StudyController& {
    for (const auto& c : builtins)
      if (c.name == name) return c;
    std::string names;
    for (const auto& c : builtins) names += (names.empty() ? "" : ", ") + c.name;
    throw at.error(key, "expected one of: " + names + ", got '" + name + "'");
  };
  if (r.is_scalar()) return builtin(r.scalar(), r, "");
  r.allow_only({"name", "like", "controller"});
  StudyController c{checked_name(r), builtin(r.string("like").value_or("anpc"), r, "like").spec};
  if (r.has("controller")) io::read_controller(r.child("controller"), c.spec);
  return c;
}

template <typename T>
void require_unique(const std::vector<T>& items, const io::YamlReader& r, const std::string& key) {
  std::set<std::string> seen;
  for (const auto& item : items) {
    if (!seen.insert(item.name).second) {
      throw r.error(key, "expected different names, '" + item.name + "' is there twice");
    }
  }
}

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

const std::vector<std::string>& study_text_columns() {
  static const std::vector<std::string> c{"scenario", "controller", "seed", "status"};
  return c;
}
const std::vector<std::string>& study_number_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> names{"tracking_lost_at_s"};
    for (const char* pose : {"mse", "rms_after"}) {
      for (auto& name : io::pose_columns(pose)) names.push_back(std::move(name));
    }
    for (const char* name :
         {"position_rms_after_m", "max_after_position_m", "velocity_reversals",
          "velocity_reversals_after_transient", "peak_speed_mps", "control_effort",
          "motion_limited_samples", "max_iteration_steps", "samples", "step_us_median"}) {
      names.emplace_back(name);
    }
    return names;
  }();
  return c;
}

StudyRow row_of(const std::string& scenario, const std::string& controller, std::uint64_t seed,
                const sim::Metrics& m) {
  StudyRow r;
  r.scenario = scenario;
  r.controller = controller;
  r.seed = seed;
  r.lost = m.lost.has_value();
  r.tracking_lost_at_s = m.lost ? m.lost->t_s : kNaN;
  r.mse = m.mse;
  r.rms_after = m.rms_after_transient;
  r.max_after_position_m = m.max_position_error_at_samples_after_transient_m;
  r.velocity_reversals = m.velocity_reversals_whole_run;
  r.velocity_reversals_after_transient = m.velocity_reversals_after_transient;
  r.peak_speed_mps = m.peak_speed_mps;
  r.control_effort = m.control_effort;
  r.motion_limited_samples = m.motion_limited_samples;
  r.max_iteration_steps = m.status_counts[static_cast<std::size_t>(Status::MaxIterations)];
  r.samples = m.samples;
  r.step_us_median = m.compute_us_median;
  return r;
}

// The index of `name` in `items`, or -1.
template <typename T>
int index_of(const std::vector<T>& items, const std::string& name) {
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return static_cast<int>(i);
  return -1;
}

// `text` as a whole number of type T, all of it.
template <typename T>
bool whole_number(std::string_view text, T& out) {
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && r.ec == std::errc() && r.ptr == text.data() + text.size();
}

std::string millimetres(double m) {
  if (std::isinf(m)) return "lost";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", m * 1e3);
  return text;
}

}  // namespace

double StudyRow::position_rms_after_m() const {
  return lost ? kInf : std::hypot(rms_after.x(), rms_after.y());
}

std::vector<StudyController> builtin_study_controllers(const ControllerSpec& base) {
  std::vector<StudyController> out;
  // adapt: the identifier's online adaptation on or off; none keeps the base's (the recipe's
  // default: on, behind its dead zone).
  auto add = [&](const std::string& name, ControllerKind kind, PredictorKind predictor,
                 std::optional<bool> adapt) {
    StudyController c{name, base};
    c.spec.kind = kind;
    c.spec.predictor = predictor;
    if (adapt) c.spec.adaptation.enabled = *adapt;
    out.push_back(std::move(c));
  };
  add("anpc", ControllerKind::Anpc, PredictorKind::Neural, std::nullopt);
  add("anpc-adaptive", ControllerKind::Anpc, PredictorKind::Neural, true);
  add("anpc-offline", ControllerKind::Anpc, PredictorKind::Neural, false);
  add("anpc-nominal", ControllerKind::Anpc, PredictorKind::Nominal, false);
  add("kanayama", ControllerKind::Kanayama, base.predictor, false);
  add("linear-mpc", ControllerKind::LinearMpc, base.predictor, false);
  return out;
}

std::vector<std::uint64_t> parse_seeds(const std::string& text, const std::string& what) {
  std::vector<std::uint64_t> seeds;
  auto fail = [&] {
    return io::InputError(what + ": expected seeds such as 1,2,7 or 1-5, got '" + text + "'");
  };
  auto number = [&](std::string_view s) {
    std::uint64_t v = 0;
    if (!whole_number(s, v)) throw fail();
    return v;
  };
  std::istringstream parts(text);
  std::string part;
  while (std::getline(parts, part, ',')) {
    const auto dash = part.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(number(part));
      continue;
    }
    const std::uint64_t a = number(std::string_view(part).substr(0, dash));
    const std::uint64_t b = number(std::string_view(part).substr(dash + 1));
    if (b < a || b - a > 100000) throw fail();
    for (std::uint64_t s = a; s <= b; ++s) seeds.push_back(s);
  }
  if (seeds.empty()) throw fail();
  std::set<std::uint64_t> unique(seeds.begin(), seeds.end());
  if (unique.size() != seeds.size()) {
    throw io::InputError(what + ": a seed is there twice in '" + text + "'");
  }
  return seeds;
}

Shard parse_shard(const std::string& text) {
  Shard s;
  const auto slash = text.find('/');
  if (slash == std::string::npos ||
      !whole_number(std::string_view(text).substr(0, slash), s.index) ||
      !whole_number(std::string_view(text).substr(slash + 1), s.count) || s.count < 1 ||
      s.index < 0 || s.index >= s.count) {
    throw io::InputError("--shard: expected K/N with 0 <= K < N, got '" + text + "'");
  }
  return s;
}

Suite load_suite(const std::string& name_or_path) {
  const std::string path = io::builtin_or_file(name_or_path, "--suite", "suites").string();
  const io::YamlReader r = io::YamlReader::load_file(path);
  r.allow_only({"name", "base", "scenario", "seeds", "controllers", "variations"});
  Suite suite;
  suite.name = r.string("name").value_or(std::filesystem::path(path).stem().string());

  const std::string base_name = relative_to(r, r.string("base").value_or("lemniscate"));
  const sim::Scenario base = scenario_over(r, "base", io::scenario_by_name_or_file(base_name));
  const ControllerSpec base_spec = controller_spec_from(base_name);

  if (!r.has("seeds")) throw r.error("seeds", "expected the seeds, e.g. [1, 2, 3] or 1-5");
  const io::YamlReader seeds = r.child("seeds");
  if (seeds.is_sequence()) {
    std::string list;
    for (std::size_t i = 0; i < seeds.size(); ++i)
      list += (i ? "," : "") + seeds.element(i).scalar();
    suite.seeds = parse_seeds(list, path + ": seeds");
  } else {
    suite.seeds = parse_seeds(seeds.scalar(), path + ": seeds");
  }

  const std::vector<StudyController> builtins = builtin_study_controllers(base_spec);
  if (r.has("controllers")) {
    const io::YamlReader list = r.child("controllers");
    if (!list.is_sequence() || list.size() == 0) {
      throw r.error("controllers", "expected a list of controllers");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      suite.controllers.push_back(read_controller_entry(list.element(i), builtins));
    }
    require_unique(suite.controllers, r, "controllers");
  } else {
    suite.controllers = builtins;
  }

  if (!r.has("variations")) throw r.error("variations", "expected a list of variations");
  const io::YamlReader list = r.child("variations");
  if (!list.is_sequence() || list.size() == 0) {
    throw r.error("variations", "expected a list of variations");
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const io::YamlReader v = list.element(i);
    v.allow_only({"name", "base", "scenario"});
    const std::string name = checked_name(v);
    sim::Scenario own_base = base;
    if (const auto b = v.string("base")) {
      own_base = scenario_over(r, name, io::scenario_by_name_or_file(relative_to(v, *b)));
    }
    sim::Scenario s = scenario_over(v, name, own_base);
    s.name = name;
    // A study ranks the RMS after the transient, which a shorter run does not have.
    const double run_s = sim::duration(s, *load_trajectory(s));
    if (run_s < s.transient_s - 1e-9) {
      throw v.error("scenario", "expected runs at least as long as the transient of " +
                                    io::number_text(s.transient_s) +
                                    " s, after which the study ranks them, got runs of " +
                                    io::number_text(run_s) + " s (set duration_s or transient_s)");
    }
    suite.variations.push_back({name, std::move(s)});
  }
  require_unique(suite.variations, r, "variations");
  return suite;
}

std::vector<StudyRow> run_study(const Suite& suite, const Shard& shard, unsigned threads,
                                IdentifierCache& cache, const BatchProgress& progress) {
  std::vector<Job> jobs;
  struct Label {
    std::size_t variation, controller, seed;
  };
  std::vector<Label> labels;
  for (std::size_t v = 0; v < suite.variations.size(); ++v) {
    for (std::size_t c = 0; c < suite.controllers.size(); ++c) {
      for (std::size_t k = 0; k < suite.seeds.size(); ++k) {
        const std::size_t group = v * suite.seeds.size() + k;
        if (static_cast<int>(group % static_cast<std::size_t>(shard.count)) != shard.index)
          continue;
        Job job{suite.variations[v].scenario, suite.controllers[c].spec};
        job.scenario.seed = suite.seeds[k];
        jobs.push_back(std::move(job));
        labels.push_back({v, c, k});
      }
    }
  }
  const std::vector<TrackResult> results = run_batch(jobs, cache, progress, threads);
  std::vector<StudyRow> rows;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    rows.push_back(row_of(suite.variations[labels[i].variation].name,
                          suite.controllers[labels[i].controller].name, suite.seeds[labels[i].seed],
                          results[i].run.metrics));
  }
  return rows;
}

const std::vector<std::string>& study_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> columns = study_text_columns();
    for (const auto& name : study_number_columns()) columns.push_back(name);
    return columns;
  }();
  return c;
}

std::vector<std::string> study_text(const StudyRow& r) {
  return {r.scenario, r.controller, std::to_string(r.seed), r.lost ? "lost" : "ok"};
}

std::vector<double> study_values(const StudyRow& r) {
  return {r.tracking_lost_at_s,
          r.mse.x(),
          r.mse.y(),
          r.mse.z(),
          r.rms_after.x(),
          r.rms_after.y(),
          r.rms_after.z(),
          r.position_rms_after_m(),
          r.max_after_position_m,
          static_cast<double>(r.velocity_reversals),
          static_cast<double>(r.velocity_reversals_after_transient),
          r.peak_speed_mps,
          r.control_effort,
          static_cast<double>(r.motion_limited_samples),
          static_cast<double>(r.max_iteration_steps),
          static_cast<double>(r.samples),
          r.step_us_median};
}

std::string study_csv(const std::vector<StudyRow>& rows) {
  io::CsvText csv(study_columns());
  for (const auto& r : rows) csv.row(study_text(r), study_values(r));
  return csv.str();
}

std::vector<StudyRow> read_study_csv(const std::filesystem::path& path) {
  const io::Table t = io::Table::read(path);
  std::map<std::string, std::vector<double>> c;
  for (const auto& name : study_number_columns()) c[name] = t.numbers(name);
  const auto scenarios = t.text("scenario");
  const auto controllers = t.text("controller");
  const auto seeds = t.numbers("seed");
  const auto statuses = t.text("status");
  std::vector<StudyRow> rows(t.rows());
  auto as_int = [&](const std::string& column, std::size_t i) {
    const double v = c[column][i];
    if (!(v >= 0 && v <= 1e9) || v != std::floor(v)) {
      throw io::input_error(path.string(), column,
                            "line " + std::to_string(i + 2) + ": expected a count");
    }
    return static_cast<int>(v);
  };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    StudyRow& r = rows[i];
    r.scenario = scenarios[i];
    r.controller = controllers[i];
    if (!(seeds[i] >= 0) || seeds[i] != std::floor(seeds[i])) {
      throw io::input_error(path.string(), "seed",
                            "line " + std::to_string(i + 2) + ": expected a seed");
    }
    r.seed = static_cast<std::uint64_t>(seeds[i]);
    if (statuses[i] != "ok" && statuses[i] != "lost") {
      throw io::input_error(path.string(), "status",
                            "line " + std::to_string(i + 2) + ": expected ok or lost");
    }
    r.lost = statuses[i] == "lost";
    r.tracking_lost_at_s = c["tracking_lost_at_s"][i];
    r.mse = Pose(c["mse_x"][i], c["mse_y"][i], c["mse_theta"][i]);
    r.rms_after = Pose(c["rms_after_x"][i], c["rms_after_y"][i], c["rms_after_theta"][i]);
    r.max_after_position_m = c["max_after_position_m"][i];
    r.velocity_reversals = as_int("velocity_reversals", i);
    r.velocity_reversals_after_transient = as_int("velocity_reversals_after_transient", i);
    r.peak_speed_mps = c["peak_speed_mps"][i];
    r.control_effort = c["control_effort"][i];
    r.motion_limited_samples = as_int("motion_limited_samples", i);
    r.max_iteration_steps = as_int("max_iteration_steps", i);
    r.samples = as_int("samples", i);
    r.step_us_median = c["step_us_median"][i];
  }
  return rows;
}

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
        if (r.lost) ++s.lost;
        s.velocity_reversals += r.velocity_reversals;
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
        if (r.lost) {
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

nlohmann::json suite_json(const Suite& suite) {
  nlohmann::json j;
  j["name"] = suite.name;
  j["seeds"] = suite.seeds;
  for (const auto& v : suite.variations) {
    j["variations"].push_back({{"name", v.name}, {"scenario", io::to_json(v.scenario)}});
  }
  for (const auto& c : suite.controllers) {
    j["controllers"].push_back({{"name", c.name}, {"controller", io::controller_to_json(c.spec)}});
  }
  return nlohmann::json::parse(j.dump());
}

Suite suite_names(const nlohmann::json& j, const std::string& file) {
  Suite suite;
  try {
    suite.name = j.at("name").get<std::string>();
    suite.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
    for (const auto& v : j.at("variations")) {
      suite.variations.push_back({v.at("name").get<std::string>(), {}});
    }
    for (const auto& c : j.at("controllers")) {
      suite.controllers.push_back({c.at("name").get<std::string>(), {}});
    }
  } catch (const nlohmann::json::exception& e) {
    throw io::InputError(file + ": key 'suite': not a study's suite (" + e.what() + ")");
  }
  return suite;
}

nlohmann::json read_record(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw io::InputError(file.string() + ": cannot be read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw io::InputError(file.string() + ": not JSON (" + e.what() + ")");
  }
}

void write_study(const std::filesystem::path& out, const Suite& suite,
                 const std::vector<StudyRow>& rows, nlohmann::json record, bool partial,
                 const StudyOutputs& o,
                 const std::function<void(const std::filesystem::path&)>& write_scenarios) {
  clear_outputs(out, {"study.csv", "run.json", "scenarios/*.yaml", "summary.csv", "summary.md",
                      "report.html", kFigureSvgs, kFigurePngs});
  io::make_output_dir(out);
  io::write_file_atomically(out / "study.csv", study_csv(rows));
  int lost = 0;
  for (const auto& r : rows) lost += r.lost ? 1 : 0;
  record["runs"] = rows.size();
  record["lost"] = lost;
  io::make_output_dir(out / "scenarios");
  write_scenarios(out / "scenarios");
  std::string wrote = "study.csv,run.json,scenarios/";
  if (!partial) {
    const std::vector<SummaryRow> summary = summarise(suite, rows);
    io::write_file_atomically(out / "summary.csv", summary_csv(summary));
    const std::string md = summary_markdown(suite, summary);
    io::write_file_atomically(out / "summary.md", md);
    wrote += ",summary.csv,summary.md";
    std::vector<report::Figure> figures;
    if (o.plots) {
      const std::filesystem::path dir = out / "figures";
      io::make_output_dir(dir);
      const plot::BoxPlot box = study_box_plot(suite, rows);
      const plot::HeatMap heat = study_heat_map(suite, summary);
      plot::render(box, dir);
      plot::render(heat, dir);
      figures.push_back(
          {box.name, box.title + ": a box per controller", dir / (box.name + ".svg")});
      figures.push_back({heat.name, heat.title, dir / (heat.name + ".svg")});
      wrote += ",figures/";
    }
    if (o.report) {
      report::Document d;
      d.title = "anpc study: " + suite.name;
      d.setup = {
          {"runs", std::to_string(rows.size()) + " (" + std::to_string(suite.variations.size()) +
                       " scenarios x " + std::to_string(suite.controllers.size()) +
                       " controllers x " + std::to_string(suite.seeds.size()) + " seeds)"},
          {"lost runs", std::to_string(lost)},
          {"version", ANPC_VERSION}};
      d.tables.push_back(summary_table(summary));
      d.figures = figures;
      d.notes =
          "A lost run ranks last; the winner of each scenario (bold) has the fewest lost runs, "
          "then the smallest median, then the smallest 90th percentile.";
      io::write_file_atomically(out / "report.html", report::render_html(d));
      wrote += ",report.html";
    }
    std::cout << md;
  }
  write_json(out / "run.json", record);
  std::cout << "wrote " << out.string() << "/{" << wrote << "} (" << rows.size() << " runs; "
            << (lost == 0 ? std::string("every run tracked to its end")
                          : std::to_string(lost) + " of " + std::to_string(rows.size()) +
                                " runs lost the robot")
            << ")\n";
  if (lost > 0) {
    throw RunLost("study: " + std::to_string(lost) + " of " + std::to_string(rows.size()) +
                  " runs lost the robot (status lost in study.csv)");
  }
}

}  // namespace anpc::tool
