// The Python module `anpc` (python/anpc/__init__.py re-exports it): scenarios read with the
// tool's checks, and anpc.track, identify, compare, sweep, study and reproduce with the numbers
// of the tool's commands. The parts of a closed loop for a loop written in Python are in
// loop.cpp, the conversions every file shares in convert.hpp, the plant protocol in
// python_plant.hpp. Every number comes from the library or the tool's core (apps/); nothing here
// computes what they compute.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "anpc/plant/kinematics.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc/sim/closed_loop.hpp"
#include "anpc/sim/metric_table.hpp"
#include "anpc/sim/scenario.hpp"
#include "convert.hpp"
#include "io/controller_yaml.hpp"
#include "io/error.hpp"
#include "io/feedforward_json.hpp"
#include "io/metrics_table.hpp"
#include "io/model_json.hpp"
#include "io/number_text.hpp"
#include "io/scenario_yaml.hpp"
#include "python_plant.hpp"
#include "tool/common.hpp"
#include "tool/compare.hpp"
#include "tool/controller_spec.hpp"
#include "tool/identify.hpp"
#include "tool/metrics_json.hpp"
#include "tool/reproduce.hpp"
#include "tool/run_record.hpp"
#include "tool/simulate.hpp"
#include "tool/study.hpp"
#include "tool/sweep.hpp"
#include "tool/track.hpp"

namespace anpc::python {

void bind_loop(py::module_& m);  // loop.cpp

namespace {

// ---- Identification ------------------------------------------------------------------------

// A set of identification data as arrays: torques (n, 2) held over each sample, poses (n + 1, 3)
// measured at its ends.
py::dict data_arrays(const ident::IdentificationData& d) {
  py::array_t<double> poses({d.measured.size(), std::size_t{3}});
  py::array_t<double> torques({d.torque.size(), std::size_t{2}});
  std::copy_n(d.measured.front().data(), 3 * d.measured.size(), poses.mutable_data());
  std::copy_n(d.torque.front().data(), 2 * d.torque.size(), torques.mutable_data());
  py::dict out;
  out["torques"] = torques;
  out["poses"] = poses;
  out["sample_time_s"] = d.sample_time_s;
  return out;
}

ident::IdentificationData data_of(const Array& torques, const Array& poses, double ts_s,
                                  const char* what) {
  if (torques.ndim() != 2 || torques.shape(1) != 2 || poses.ndim() != 2 || poses.shape(1) != 3 ||
      poses.shape(0) != torques.shape(0) + 1 || torques.shape(0) < 1) {
    throw py::value_error(std::string(what) +
                          ": expected torques of shape (n, 2) and poses of shape (n + 1, 3)");
  }
  if (!(ts_s > 0.0) || !std::isfinite(ts_s)) {
    throw py::value_error(std::string(what) + ": expected a sample time > 0 [s]");
  }
  ident::IdentificationData d;
  d.sample_time_s = ts_s;
  const auto n = static_cast<std::size_t>(torques.shape(0));
  d.torque.resize(n);
  d.measured.resize(n + 1);
  d.time_s.resize(n + 1);
  std::copy_n(torques.data(), 2 * n, d.torque.front().data());
  std::copy_n(poses.data(), 3 * (n + 1), d.measured.front().data());
  d.excitation = d.torque;  // as a log's: no PRBS apart from the torques
  for (std::size_t k = 0; k <= n; ++k) d.time_s[k] = static_cast<double>(k) * ts_s;
  return d;
}

// ---- track -----------------------------------------------------------------------------------

struct TrackResult {
  py::dict metrics;
  py::dict trajectory;
  py::object identifier, feedforward;
  Scenario scenario;
  std::shared_ptr<const tool::TrackResult> run;  // for save()
};

// The run's folder as `anpc track --out FOLDER` writes it.
void save_track(const TrackResult& r, const py::object& folder_in, bool plots, bool report) {
  const auto folder = py::module_::import("os").attr("fspath")(folder_in).cast<std::string>();
  tool::check_output_dir(folder, "folder");
  const nlohmann::json record =
      tool::run_record("track", {"python", "anpc.track"}, r.scenario.scenario);
  py::gil_scoped_release release;
  tool::write_track_folder(folder, *r.run, r.scenario.scenario, record, plots, report);
}

py::dict trajectory_arrays(const std::vector<sim::SampleRecord>& samples) {
  const auto& columns = tool::trajectory_columns();
  py::array_t<double> table({samples.size(), columns.size()});
  auto t = table.mutable_unchecked<2>();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const std::vector<double> row = tool::trajectory_row(samples[k]);
    for (std::size_t c = 0; c < columns.size(); ++c) t(k, c) = row[c];
  }
  py::dict d;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    d[py::str(columns[c])] = table[py::make_tuple(py::slice(0, samples.size(), 1), c)];
  }
  return d;
}

TrackResult track(const py::object& scenario_in, const py::object& horizon,
                  const py::object& controller, const py::object& seed,
                  const py::object& identifier, const py::object& feedforward,
                  const py::dict& options, const py::object& plant) {
  Scenario scenario = as_scenario(scenario_in);
  set_seed(scenario, seed);
  use_plant(scenario, plant);
  scenario.controller =
      controller_over(scenario.controller, controller, horizon, options, "anpc.track");
  const recipe::TrainedModels given = models_of(identifier, feedforward);
  std::optional<tool::TrackResult> result;
  {
    py::gil_scoped_release release;
    result = tool::run_track(scenario.scenario, scenario.controller, given);
  }
  TrackResult out;
  out.metrics = to_python(tool::track_metrics_json(*result, scenario.scenario));
  out.trajectory = trajectory_arrays(result->run.samples);
  out.identifier = optional_object(result->models.identifier);
  out.feedforward = optional_object(result->models.feedforward);
  out.scenario = std::move(scenario);
  out.run = std::make_shared<const tool::TrackResult>(std::move(*result));
  return out;
}

// ---- metrics ---------------------------------------------------------------------------------

// The metrics of a run's columns (trajectory.csv's names): those of a run of `anpc track`, with
// its loss test, from the scenario's transient, loss bound, slip threshold and torque limits.
py::dict metrics(const py::dict& trajectory, const py::object& scenario_in) {
  const Scenario scenario = as_scenario(scenario_in);
  const sim::Scenario& s = scenario.scenario;
  std::vector<Array> kept;  // the columns as float64 arrays, alive while the records are built
  const auto get = [&](const char* name, bool required) -> const double* {
    if (!trajectory.contains(name)) {
      if (!required) return nullptr;
      throw py::value_error(std::string("trajectory: expected a column '") + name +
                            "' (t, x_r, y_r, theta_r, x, y, theta, tau_r, tau_l are needed)");
    }
    Array a = Array::ensure(trajectory[name]);
    if (!a || a.ndim() != 1) {
      throw py::value_error(std::string("trajectory['") + name + "']: expected a 1-d array");
    }
    if (!kept.empty() && a.shape(0) != kept.front().shape(0)) {
      throw py::value_error(std::string("trajectory['") + name + "']: expected " +
                            std::to_string(kept.front().shape(0)) + " values (as 't'), got " +
                            std::to_string(a.shape(0)));
    }
    kept.push_back(std::move(a));
    return kept.back().data();  // numpy's buffer: it stays where it is when `kept` grows
  };
  const double* time = get("t", true);
  const auto n = static_cast<std::size_t>(kept.front().shape(0));
  const double *xr = get("x_r", true), *yr = get("y_r", true), *thr = get("theta_r", true),
               *x = get("x", true), *y = get("y", true), *th = get("theta", true),
               *tr = get("tau_r", true), *tl = get("tau_l", true), *v = get("v", false),
               *w = get("omega", false), *vr = get("v_r", false), *wr = get("omega_r", false),
               *status = get("status", false), *us = get("compute_us", false),
               *between = get("max_position_error_between", false),
               *slip = get("slip_speed", false), *limited = get("motion_limited", false),
               *iterations = get("iterations", false);
  if (n < 2) throw py::value_error("trajectory: expected at least 2 samples");
  std::vector<sim::SampleRecord> samples(n);
  const auto pose = [&](std::size_t k) { return Pose(x[k], y[k], th[k]); };
  // A velocity not recorded: the mean of the arc velocities of the samples either side.
  const auto velocity = [&](std::size_t k, const auto& at) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(k + 1, n - 1);
    if (a == k || b == k) return plant::arc_velocity(at(a), at(b), time[b] - time[a]);
    return Eigen::Vector2d(0.5 * (plant::arc_velocity(at(a), at(k), time[k] - time[a]) +
                                  plant::arc_velocity(at(k), at(b), time[b] - time[k])));
  };
  for (std::size_t k = 0; k < n; ++k) {
    sim::SampleRecord& r = samples[k];
    r.t_s = time[k];
    if (k > 0 && !(time[k] > time[k - 1])) {
      throw py::value_error("trajectory['t']: expected increasing times; sample " +
                            std::to_string(k) + " is not after the one before");
    }
    r.reference = Pose(xr[k], yr[k], thr[k]);
    r.state.x_m = x[k];
    r.state.y_m = y[k];
    r.state.theta_rad = th[k];
    r.tau = Torques(tr[k], tl[k]);
    const Eigen::Vector2d vel = v && w ? Eigen::Vector2d(v[k], w[k]) : velocity(k, pose);
    r.state.v_mps = vel.x();
    r.state.omega_radps = vel.y();
    r.reference_velocity =
        vr && wr ? Eigen::Vector2d(vr[k], wr[k])
                 : velocity(k, [&](std::size_t i) { return Pose(xr[i], yr[i], thr[i]); });
    if (status) {
      const double code = status[k];
      if (!(code >= 0 && code <= static_cast<double>(Status::InvalidInput)) ||
          code != std::floor(code)) {
        throw py::value_error("trajectory['status'][" + std::to_string(k) +
                              "]: expected a status code 0 to 4, got " + io::number_text(code));
      }
      r.status = static_cast<Status>(static_cast<int>(code));
    }
    if (us) r.compute_us = us[k];
    if (between) r.max_position_error_between_m = between[k];
    if (slip) r.slip_speed_mps = slip[k];
    if (limited) r.motion_limited = limited[k] != 0.0;
    if (iterations) r.iterations = static_cast<int>(iterations[k]);
  }
  sim::ClosedLoopSettings settings;
  settings.transient_s = s.transient_s;
  settings.lost_position_error_m = s.lost_position_error_m;
  settings.slip_threshold_mps = s.slip_threshold_mps;
  const sim::Metrics m = sim::metrics_of_record(samples, settings, s.robot.limits);
  nlohmann::json j = io::metrics_to_json(m, s.transient_s);
  // What the columns did not record is unknown, not zero.
  if (us == nullptr) j["compute_time_us"] = nullptr;
  if (between == nullptr) j["max_position_error_between_samples"] = nullptr;
  if (slip == nullptr) j["peak_slip_speed_mps"] = j["wheel_slip_samples"] = nullptr;
  if (limited == nullptr) j["motion_limited_samples"] = nullptr;
  if (status == nullptr) j["status_counts"] = j["max_iterations_fraction"] = nullptr;
  return to_python(j);
}

// ---- Tables: the tool's CSV files as rows and columns ------------------------------------------

// A CSV file of the tool as Python holds it: `rows`, a list of dicts (column -> value), and
// `columns`, a dict (column -> a list for a text column, a float64 array for a number column).
struct Table {
  py::list rows;
  py::dict columns;
};

// `names` the columns, the first `text_names` of them text; row i is text[i] then numbers[i].
Table table_of(const std::vector<std::string>& names, std::size_t text_names,
               const std::vector<std::vector<py::object>>& text,
               const std::vector<std::vector<double>>& numbers) {
  Table t;
  const std::size_t n = numbers.size();
  std::vector<py::list> text_columns(text_names);
  std::vector<py::array_t<double>> number_columns;
  for (std::size_t c = text_names; c < names.size(); ++c) {
    number_columns.emplace_back(static_cast<py::ssize_t>(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    py::dict row;
    for (std::size_t c = 0; c < text_names; ++c) {
      row[py::str(names[c])] = text[i][c];
      text_columns[c].append(text[i][c]);
    }
    for (std::size_t c = text_names; c < names.size(); ++c) {
      const double v = numbers[i][c - text_names];
      row[py::str(names[c])] = v;
      number_columns[c - text_names].mutable_data()[i] = v;
    }
    t.rows.append(row);
  }
  for (std::size_t c = 0; c < names.size(); ++c) {
    t.columns[py::str(names[c])] =
        c < text_names ? py::object(text_columns[c]) : py::object(number_columns[c - text_names]);
  }
  return t;
}

// The `rows` and `columns` of a result's table, named `file` in their docstrings; `units` says
// what the numbers are in.
template <typename Result>
void bind_table(py::class_<Result>& c, Table Result::*table, const std::string& file,
                const std::string& units) {
  c.def_property_readonly(
       "rows", [table](const Result& r) { return (r.*table).rows; },
       (file + "'s rows as dicts, column -> value (" + units + ")").c_str())
      .def_property_readonly(
          "columns", [table](const Result& r) { return (r.*table).columns; },
          (file + "'s columns: a list for a text column, a float64 array for a number").c_str());
}

// ---- simulate --------------------------------------------------------------------------------

struct SimulateResult {
  py::dict trajectory;  // simulation.csv's columns
  Scenario scenario;
};

// Torques held from each time on, from an (n, 3) array of t [s], tau_r, tau_l [N m], with the
// checks read_torque_file makes of a file's rows.
io::TorqueSchedule torque_schedule(
    const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  if (a.ndim() != 2 || a.shape(1) != 3 || a.shape(0) < 1) {
    throw py::value_error("torques: expected an array of shape (n, 3): t [s], tau_r, tau_l [N m]");
  }
  io::TorqueSchedule schedule;
  const auto v = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    for (py::ssize_t j = 0; j < 3; ++j) {
      if (!std::isfinite(v(i, j))) {
        throw py::value_error("torques: row " + std::to_string(i) + ", column " +
                              std::to_string(j) + ": expected a finite number");
      }
    }
    if (i > 0 && !(v(i, 0) > v(i - 1, 0))) {
      throw py::value_error("torques: row " + std::to_string(i) + ": t must increase");
    }
    schedule.t_s.push_back(v(i, 0));
    schedule.torque.emplace_back(v(i, 1), v(i, 2));
  }
  return schedule;
}

SimulateResult simulate(const py::object& scenario_in, const py::object& seed,
                        const py::object& torques, const std::optional<double>& duration_s,
                        const py::object& plant) {
  Scenario scenario = as_scenario(scenario_in);
  set_seed(scenario, seed);
  use_plant(scenario, plant);
  if (duration_s) {
    if (!(std::isfinite(*duration_s) && *duration_s > 0.0)) {
      throw py::value_error("duration_s: expected a positive number of seconds");
    }
    scenario.scenario.duration_s = *duration_s;
  }
  std::optional<io::TorqueSchedule> schedule;
  if (py::isinstance<py::str>(torques)) {
    schedule = io::read_torque_file(torques.cast<std::string>());
  } else if (!torques.is_none()) {
    schedule = torque_schedule(
        torques.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>());
  }
  std::optional<tool::Simulation> run;
  {
    py::gil_scoped_release release;
    run = tool::run_simulation(scenario.scenario, schedule, !duration_s.has_value());
  }
  SimulateResult out;
  const auto n = static_cast<py::ssize_t>(run->rows.size());
  for (std::size_t c = 0; c < tool::kSimulationColumns.size(); ++c) {
    py::array_t<double> column(n);
    double* d = column.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) d[i] = run->rows[static_cast<std::size_t>(i)][c];
    out.trajectory[py::str(tool::kSimulationColumns[c])] = column;
  }
  out.scenario = Scenario{run->scenario, scenario.controller};
  return out;
}

// ---- identify --------------------------------------------------------------------------------

struct IdentifyResult {
  py::dict metrics;
  py::object identifier;
  py::dict identification;  // "training", "validation": identification.csv's columns
  Scenario scenario;
};

py::dict identification_columns(const ident::IdentificationData& d,
                                const ident::IdentifierModel& model) {
  const ident::Predictions p = ident::predict(model, d);
  std::vector<std::vector<double>> numbers;
  for (int k = 0; k < d.samples(); ++k) {
    const auto row = tool::identification_row(d, p, k);
    numbers.emplace_back(row.begin(), row.end());
  }
  const auto& all = tool::identification_columns();
  const std::vector<std::string> names(all.begin() + 1, all.end());  // without `set`
  return table_of(names, 0, std::vector<std::vector<py::object>>(numbers.size()), numbers).columns;
}

IdentifyResult identify_result(const tool::Identification& r,
                               const tool::IdentifySettings& settings,
                               const recipe::ControllerSpec& controller) {
  IdentifyResult out;
  out.metrics = to_python(tool::identify_metrics_json(r, settings));
  out.identifier = py::cast(r.result.model);
  out.identification["training"] = identification_columns(r.training, r.result.model);
  out.identification["validation"] = identification_columns(r.validation, r.result.model);
  out.scenario = Scenario{r.scenario, controller};
  return out;
}

IdentifyResult identify(const py::object& scenario_in, const py::object& seed,
                        const tool::IdentifySettings& settings,
                        const std::optional<std::string>& log_file, const py::object& plant) {
  Scenario scenario = as_scenario(scenario_in);
  set_seed(scenario, seed);
  use_plant(scenario, plant);
  std::optional<tool::Identification> r;
  std::optional<io::PoseLog> log;
  if (log_file) log = io::read_log_file(*log_file);
  {
    py::gil_scoped_release release;
    r = log ? tool::run_identify_log(scenario.scenario, settings, *log, *log_file)
            : tool::run_identify(scenario.scenario, settings);
  }
  return identify_result(*r, settings, scenario.controller);
}

// An IdentifierModel trained on arrays with the settings of `anpc identify` (`settings`'s set
// lengths are the arrays'), the scenario giving the seed.
IdentifyResult train_identifier(const Array& torques, const Array& poses, double sample_time_s,
                                const Array& validation_torques, const Array& validation_poses,
                                std::uint64_t seed, tool::IdentifySettings settings) {
  ident::IdentificationData training = data_of(torques, poses, sample_time_s, "training data");
  ident::IdentificationData validation =
      data_of(validation_torques, validation_poses, sample_time_s, "validation data");
  settings.samples = training.samples();
  settings.validation_samples = validation.samples();
  Scenario scenario;
  scenario.scenario.seed = seed;
  scenario.scenario.sample_time_s = sample_time_s;
  std::optional<tool::Identification> r;
  {
    py::gil_scoped_release release;
    r = tool::run_identify_data(scenario.scenario, settings, std::move(training),
                                std::move(validation));
  }
  return identify_result(*r, settings, scenario.controller);
}

// ---- compare and sweep -------------------------------------------------------------------------

struct CompareResult {
  Table table;
  py::list runs;
  std::string csv, markdown;
};

CompareResult compare(const std::vector<std::string>& scenarios,
                      const std::optional<std::uint64_t>& seed, const py::object& plant) {
  std::optional<plant::EngineSettings> engine;
  if (!plant.is_none()) engine = python_engine(plant);
  std::optional<tool::Comparison> c;
  {
    py::gil_scoped_release release;
    c = tool::run_compare(scenarios, seed, {}, [&](sim::Scenario& s) {
      if (engine) s.engine = *engine;
    });
  }
  std::vector<std::vector<py::object>> text;
  std::vector<std::vector<double>> numbers;
  for (const auto& row : c->rows) {
    text.push_back({py::str(row.scenario), py::str(row.controller)});
    numbers.push_back(row.values);
  }
  return {table_of(tool::compare_columns(), 2, text, numbers), to_python(c->runs), c->csv,
          c->markdown};
}

// sweep.csv's rows.
Table sweep_table(const std::vector<tool::SweepRow>& rows) {
  std::vector<std::string> names{"scenario"};
  for (const auto& c : tool::sweep_columns()) names.push_back(c);
  std::vector<std::vector<py::object>> text;
  std::vector<std::vector<double>> numbers;
  for (const auto& row : rows) {
    text.push_back({py::str(row.scenario)});
    numbers.push_back(tool::sweep_values(row));
  }
  return table_of(names, 1, text, numbers);
}

struct SweepResult {
  Table table;
  std::string csv;
  Scenario scenario;
};

SweepResult sweep(const py::object& scenario_in, const std::vector<double>& q,
                  const std::vector<double>& r, const std::vector<int>& horizon,
                  const std::vector<std::uint64_t>& seeds, const py::dict& options) {
  Scenario scenario = as_scenario(scenario_in);
  scenario.controller =
      controller_over(scenario.controller, py::none(), py::none(), options, "anpc.sweep");
  const tool::SweepGrid grid =
      tool::complete_grid({q, r, horizon, seeds}, scenario.scenario, scenario.controller);
  std::vector<tool::SweepRow> rows;
  {
    py::gil_scoped_release release;
    tool::IdentifierCache cache;
    rows = tool::run_sweep(scenario.scenario, scenario.controller, grid, cache, {});
  }
  return {sweep_table(rows), tool::sweep_csv(rows), std::move(scenario)};
}

// ---- study -----------------------------------------------------------------------------------

// The suite file with `seeds` ("1-5", "1,4,9"; empty: the suite's) in place of its seeds.
tool::Suite suite_of(const std::string& path, const std::string& seeds) {
  tool::Suite suite = tool::load_suite(path);
  if (!seeds.empty()) suite.seeds = tool::parse_seeds(seeds, "seeds");
  return suite;
}

// Shard `index` of `count` of a study (tool::run_study on one thread): the unit a study submits
// to an executor.
std::vector<tool::StudyRow> study_shard(const std::string& path, const std::string& seeds,
                                        int index, int count, const py::object& plant) {
  tool::Suite suite = suite_of(path, seeds);
  if (!plant.is_none()) {
    const plant::EngineSettings engine = python_engine(plant);
    for (tool::StudyVariation& v : suite.variations) v.scenario.engine = engine;
  }
  if (count < 1 || index < 0 || index >= count) {
    throw py::value_error("shard: expected 0 <= index < count");
  }
  py::gil_scoped_release release;
  tool::IdentifierCache cache;
  return tool::run_study(suite, {index, count}, 1, cache, {});
}

struct StudyResult {
  Table table;    // study.csv
  Table summary;  // summary.csv
  std::string csv, summary_csv, summary_markdown;
};

// The rows of every shard, in any order, into what `anpc study` writes (tool::ordered_rows,
// tool::summarise: `anpc merge`'s path).
StudyResult study_result(const std::string& path, const std::string& seeds,
                         std::vector<tool::StudyRow> rows) {
  const tool::Suite suite = suite_of(path, seeds);
  rows = tool::ordered_rows(suite, std::move(rows));
  const std::vector<tool::SummaryRow> summary = tool::summarise(suite, rows);
  std::vector<std::vector<py::object>> text;
  std::vector<std::vector<double>> numbers;
  for (const auto& r : rows) {
    text.push_back({py::str(r.scenario), py::str(r.controller), py::int_(r.seed),
                    py::str(r.lost() ? "lost" : "ok")});
    numbers.push_back(tool::study_values(r));
  }
  StudyResult out;
  out.table = table_of(tool::study_columns(), 4, text, numbers);
  out.csv = tool::study_csv(rows);
  out.summary_csv = tool::summary_csv(summary);
  out.summary_markdown = tool::summary_markdown(suite, summary);
  for (const auto& r : summary) {
    py::dict d;
    d["scenario"] = r.scenario;
    d["controller"] = r.controller;
    d["runs"] = r.runs;
    d["lost"] = r.lost;
    d["median_position_rms_after_m"] = r.median_m;
    d["p90_position_rms_after_m"] = r.p90_m;
    d["worst_position_rms_after_m"] = r.worst_m;
    d["velocity_reversals"] = r.velocity_reversals;
    d["winner"] = r.winner;
    out.summary.rows.append(d);
  }
  for (const char* key :
       {"scenario", "controller", "runs", "lost", "median_position_rms_after_m",
        "p90_position_rms_after_m", "worst_position_rms_after_m", "velocity_reversals", "winner"}) {
    py::list values;
    for (const auto& row : out.summary.rows) values.append(row[key]);
    out.summary.columns[key] = values;
  }
  return out;
}

// A study row pickled: its text and its metrics, study.csv's fields.
py::tuple study_row_state(const tool::StudyRow& r) {
  return py::make_tuple(tool::study_text(r), tool::study_values(r));
}

tool::StudyRow study_row_from(const py::tuple& t) {
  if (t.size() != 2) throw py::value_error("pickled study row: expected (text, values)");
  return tool::study_row_from(t[0].cast<std::vector<std::string>>(),
                              t[1].cast<std::vector<double>>(), "pickled study row", 1);
}

// ---- reproduce -------------------------------------------------------------------------------

struct ReproduceResult {
  py::list cases;         // runs/CASE/metrics.json of each paper case
  py::list trajectories;  // runs/CASE/trajectory.csv's columns
  Table sweep;            // sweep/sweep.csv
  std::string sweep_csv;
  py::dict identification;  // results.json's
  py::object identifier, feedforward;
};

ReproduceResult reproduce(const std::optional<std::uint64_t>& seed, const std::vector<double>& q,
                          const std::vector<double>& r) {
  std::optional<tool::Reproduction> rep;
  {
    py::gil_scoped_release release;
    rep = tool::run_reproduce(seed, q, r);
  }
  ReproduceResult out;
  for (std::size_t i = 0; i < tool::reproduce_cases(); ++i) {
    out.cases.append(to_python(tool::reproduce_case_metrics(*rep, i)));
    out.trajectories.append(trajectory_arrays(rep->results[i].run.samples));
  }
  out.sweep = sweep_table(rep->sweep_rows);
  out.sweep_csv = tool::sweep_csv(rep->sweep_rows);
  out.identification = to_python(tool::reproduce_identification_json(*rep));
  out.identifier = optional_object(rep->models.identifier);
  out.feedforward = optional_object(rep->models.feedforward);
  return out;
}

}  // namespace

void bind(py::module_& m) {
  m.doc() =
      "anpc: the adaptive neural predictive controller of Al-Araji et al. (2011) for a "
      "differential-drive robot, its simulated plant and its studies. Units: metres, radians, "
      "seconds, newton metres; torques are (tau_R, tau_L), poses (x, y, theta).";
  m.attr("__version__") = ANPC_VERSION;

  py::register_exception<io::InputError>(m, "InputError", PyExc_ValueError);

  py::enum_<Status>(m, "Status", "The status of a control step (never an exception).")
      .value("Ok", Status::Ok, "converged or finished the configured work")
      .value("MaxIterations", Status::MaxIterations, "stopped on the iteration limit")
      .value("TimeBudget", Status::TimeBudget, "stopped on the time budget")
      .value("NonFinite", Status::NonFinite, "a non-finite number appeared; safe fallback")
      .value("InvalidInput", Status::InvalidInput, "the input was unusable; safe fallback");

  py::class_<Scenario>(m, "Scenario",
                       "A scenario (docs/scenarios.md) with its controller: section.")
      .def_static("from_yaml", &scenario_from, py::arg("path"),
                  "Reads a scenario file, or a built-in name ('lemniscate', 'square'), with the "
                  "checks and messages of `anpc track --scenario`; a bad key raises ValueError "
                  "naming the key.")
      .def_static("from_dict", &scenario_from_dict, py::arg("d"),
                  "A scenario from a dict of the keys of a scenario file (to_dict's form); keys "
                  "absent keep the paper's lemniscate case; ValueError names a bad key.")
      .def(
          "to_dict", [](const Scenario& s) { return to_python(scenario_json(s)); },
          "Every key of the resolved scenario and its controller: section; from_dict of it "
          "gives the same scenario.")
      .def(
          "to_yaml",
          [](const Scenario& s) {
            return io::scenario_yaml(s.scenario, io::controller_to_json(s.controller));
          },
          "The scenario as a scenario file (what `anpc track` writes as scenario.yaml).")
      .def(py::pickle([](const Scenario& s) { return to_python(scenario_json(s)); },
                      [](const py::object& d) { return scenario_from_dict(d.cast<py::dict>()); }))
      .def_property_readonly("name", [](const Scenario& s) { return s.scenario.name; })
      .def_property_readonly("seed", [](const Scenario& s) { return s.scenario.seed; })
      .def_property_readonly(
          "sample_time_s", [](const Scenario& s) { return s.scenario.sample_time_s; }, "Ts [s]")
      .def("__repr__", [](const Scenario& s) {
        return "<anpc.Scenario '" + s.scenario.name +
               "', Ts = " + std::to_string(s.scenario.sample_time_s) + " s>";
      });

  py::class_<ident::IdentifierModel> identifier_model(
      m, "IdentifierModel", "A trained posture identifier (the model.json of `anpc identify`).");
  identifier_model
      .def_static("load", &io::load_model, py::arg("path"), "Reads an identifier model file.")
      .def(
          "save",
          [](const ident::IdentifierModel& model, const std::string& path) {
            io::save_model(path, model);
          },
          py::arg("path"), "Writes the model file `anpc track --model` reads.")
      .def_property_readonly(
          "torque_history",
          [](const ident::IdentifierModel& model) { return model.torque_history; },
          "the previous torques in the increment form's input (docs/identification.md)")
      .def(py::pickle(  // as its file, for a process pool's workers
          [](const ident::IdentifierModel& model) { return io::model_to_json(model).dump(); },
          [](const std::string& text) {
            return io::model_from_json(nlohmann::json::parse(text), "pickled identifier");
          }));
  m.def(
      "identification_data",
      [](const py::object& s, const py::object& plant) {
        Scenario scenario = as_scenario(s);
        use_plant(scenario, plant);
        std::optional<recipe::IdentificationSets> sets;
        {
          py::gil_scoped_release release;
          sets = recipe::identification_sets(scenario.scenario);
        }
        py::dict out;
        out["training"] = data_arrays(sets->training);
        out["validation"] = data_arrays(sets->validation);
        return out;
      },
      py::arg("scenario"), py::kw_only(), py::arg("plant") = py::none(),
      "The data the recipe trains a scenario's identifier on (recipe::identification_sets): the "
      "excitation (PRBS and waypoint feedback, from the scenario's seed) driving the scenario's "
      "plant, or `plant` (docs/python.md), measured by its sensor: "
      "{'training': {...}, 'validation': {...}}, each with torques (n, 2) [N m] held over each "
      "sample, poses (n + 1, 3) measured at its ends (x [m], y [m], theta [rad]) and "
      "sample_time_s [s].");
  identifier_model
      .def_static(
          "train",
          [](const Array& torques, const Array& poses, double sample_time_s,
             const Array& validation_torques, const Array& validation_poses, std::uint64_t seed,
             const std::string& form, const std::string& optimizer, const std::string& coordinates,
             int torque_history) {
            return train_identifier(
                torques, poses, sample_time_s, validation_torques, validation_poses, seed,
                {form, optimizer, coordinates, 0, 0, std::nullopt, torque_history});
          },
          py::arg("torques"), py::arg("poses"), py::arg("sample_time_s"),
          py::arg("validation_torques"), py::arg("validation_poses"), py::arg("seed") = 1,
          py::kw_only(), py::arg("form") = "increment", py::arg("optimizer") = "lm",
          py::arg("coordinates") = "arc", py::arg("torque_history") = 0,
          "Trains the posture identifier on torques (n, 2) [N m] held over each sample and the "
          "poses (n + 1, 3) measured at its ends, at sample_time_s [s], as `anpc identify` "
          "trains it (the defaults are the recipe's: anpc.track's identifier, with the "
          "scenario's seed); the validation set decides when to stop. form, optimizer, "
          "coordinates and torque_history as anpc.identify's. Returns an IdentifyResult: "
          ".identifier the model, "
          ".metrics the report of `anpc identify` (MSEs, the identifier check and its warning, "
          "epochs; the Jacobian check is NaN: arrays have no plant to differentiate). The GIL "
          "is released while it trains.")
      .def(
          "check",
          [](const ident::IdentifierModel& model, const Array& torques, const Array& poses,
             double sample_time_s) {
            const ident::PredictionCheck c =
                ident::check_predictions(model, data_of(torques, poses, sample_time_s, "data"));
            nlohmann::json j = tool::to_json(c);
            j["warning"] = c.usable() ? nlohmann::json(nullptr)
                                      : nlohmann::json(tool::poor_identifier_warning(c));
            return to_python(j);
          },
          py::arg("torques"), py::arg("poses"), py::arg("sample_time_s"),
          "The identifier check of `anpc identify` on any data: the position error predicting "
          "free-running over the check's steps from each sample, against the distance covered, "
          "and whether it is usable to control with (with the warning when it is not).")
      .def(
          "predict",
          [](const ident::IdentifierModel& model, const Array& torques, const Array& poses,
             double sample_time_s) {
            const ident::Predictions p =
                ident::predict(model, data_of(torques, poses, sample_time_s, "data"));
            py::array_t<double> series({p.series_parallel.size(), std::size_t{3}});
            py::array_t<double> parallel({p.parallel.size(), std::size_t{3}});
            std::copy_n(p.series_parallel.front().data(), 3 * p.series_parallel.size(),
                        series.mutable_data());
            std::copy_n(p.parallel.front().data(), 3 * p.parallel.size(), parallel.mutable_data());
            return py::make_tuple(series, parallel);
          },
          py::arg("torques"), py::arg("poses"), py::arg("sample_time_s"),
          "(series_parallel, parallel): the predictions q_m(k+1), k = 0 .. n-1, each (n, 3), "
          "from the measured pose of each sample and free-running from poses[0].");
  py::class_<control::FeedforwardModel>(
      m, "FeedforwardModel", "A trained neural feedforward (feedforward.json of `anpc track`).")
      .def_static("load", &io::load_feedforward, py::arg("path"), "Reads a feedforward file.")
      .def(
          "save",
          [](const control::FeedforwardModel& model, const std::string& path) {
            io::save_feedforward(path, model);
          },
          py::arg("path"), "Writes the file `anpc track --feedforward-model` reads.")
      .def(py::pickle(
          [](const control::FeedforwardModel& model) {
            return io::feedforward_to_json(model).dump();
          },
          [](const std::string& text) {
            return io::feedforward_from_json(nlohmann::json::parse(text), "pickled feedforward");
          }))
      .def_static(
          "train",
          [](const ident::IdentifierModel& identifier, std::uint64_t seed) {
            sim::Scenario scenario;
            scenario.seed = seed;
            py::gil_scoped_release release;
            return recipe::train_feedforward(scenario, identifier);
          },
          py::arg("identifier"), py::arg("seed") = 1,
          "The neural feedforward trained through `identifier` (its inverse over the "
          "identifier's sample time) as the recipe trains anpc.track's, seeded by `seed`. The "
          "GIL is released while it trains.")
      .def_readonly("sample_time_s", &control::FeedforwardModel::sample_time_s,
                    "the Ts it was trained at [s]");

  py::class_<TrackResult>(m, "TrackResult", "What anpc.track returns.")
      .def_readonly("metrics", &TrackResult::metrics,
                    "the dict `anpc track` writes as metrics.json (errors in m and rad, "
                    "torques in N m, times in s and us)")
      .def_readonly("trajectory", &TrackResult::trajectory,
                    "the columns of trajectory.csv as numpy arrays, one value per sample")
      .def_readonly("identifier", &TrackResult::identifier,
                    "the IdentifierModel it ran through, or None")
      .def_readonly("feedforward", &TrackResult::feedforward,
                    "the FeedforwardModel it ran with, or None")
      .def_readonly("scenario", &TrackResult::scenario, "the scenario with the run's controller")
      .def("save", &save_track, py::arg("folder"), py::kw_only(), py::arg("plots") = true,
           py::arg("report") = true,
           "Writes the run's folder as `anpc track --out FOLDER` does: trajectory.csv, "
           "metrics.json, run.json, scenario.yaml, the networks it trained, and with `plots` "
           "the figures (gnuplot) and with `report` report.html; what an earlier run left there "
           "is removed first.");

  m.def("track", &track, py::arg("scenario") = "lemniscate", py::arg("horizon") = py::none(),
        py::arg("controller") = py::none(), py::arg("seed") = py::none(), py::kw_only(),
        py::arg("model") = py::none(), py::arg("feedforward_model") = py::none(),
        py::arg("options") = py::dict(), py::arg("plant") = py::none(),
        "One closed-loop run, as `anpc track` does it (the GIL released while it runs).\n\n"
        "scenario: a Scenario, a built-in name or a scenario file's path.\n"
        "horizon: the prediction horizon N [samples], 1 to 50.\n"
        "controller: 'anpc', 'kanayama' or 'linear-mpc'.\n"
        "seed: the seed of the training data and the sensor [integer >= 0].\n"
        "model, feedforward_model: an IdentifierModel and a FeedforwardModel to run with instead "
        "of training them (--model and --feedforward-model of `anpc track`).\n"
        "options: other keys of the scenario's controller: section (docs/scenarios.md), e.g. "
        "{'q': 100.0} (weight on the position errors [1/m^2]).\n"
        "plant: a plant of one's own (docs/python.md) in place of the scenario's.\n"
        "Returns a TrackResult; a bad key or value raises ValueError naming it.");

  m.def("metrics", &metrics, py::arg("trajectory"), py::arg("scenario") = "lemniscate",
        "The metrics of any run (a robot's log, a loop of one's own) as `anpc track` computes "
        "them, with its loss test: the dict metrics.json holds.\n\n"
        "trajectory: a dict of 1-d arrays named as trajectory.csv's columns (a TrackResult's "
        ".trajectory is one): t [s], the reference x_r, y_r, theta_r and the true pose x, y, "
        "theta [m, rad], the torques applied tau_r, tau_l [N m]; optionally v, omega (else from "
        "the poses), v_r, omega_r, status, compute_us, max_position_error_between, slip_speed, "
        "motion_limited, iterations.\n"
        "scenario: gives the transient, the loss bound, the slip threshold and the torque "
        "limits.");

  bind_loop(m);

  // ---- identify, compare, sweep, study ----

  py::class_<IdentifyResult>(m, "IdentifyResult", "What anpc.identify returns.")
      .def_readonly("metrics", &IdentifyResult::metrics,
                    "the dict `anpc identify` writes as metrics.json (MSEs in m^2 and rad^2, "
                    "the check's errors in m, training_seconds in s)")
      .def_readonly("identifier", &IdentifyResult::identifier,
                    "the trained IdentifierModel (its model.json)")
      .def_readonly("identification", &IdentifyResult::identification,
                    "{'training': {...}, 'validation': {...}}: identification.csv's columns as "
                    "numpy arrays (t [s], torques [N m], poses and predictions [m, rad])")
      .def_readonly("scenario", &IdentifyResult::scenario,
                    "the scenario, with the disturbance the data was generated with");
  m.def(
      "metric_columns",
      [] {
        py::list out;
        for (const sim::MetricColumn& c : sim::metric_columns()) {
          py::dict d;
          d["name"] = std::string(c.name);
          d["json_pointer"] = std::string(c.json_pointer);
          d["unit"] = std::string(c.unit);
          d["what"] = std::string(c.what);
          d["kind"] = std::string(sim::to_string(c.kind));
          d["derived"] = c.set == nullptr;
          d["wall_clock"] = c.wall_clock;
          out.append(d);
        }
        return out;
      },
      "The metrics table (docs/metrics.md): per figure of a run, its name (the column of the "
      "compare, sweep and study tables), json_pointer (its place in metrics.json), unit, what it "
      "is, kind (real, count, optional, loss_reason), whether it is derived from the others, and "
      "whether it is a wall-clock time (wall_clock: the figures that differ between two runs of "
      "the same thing).");
  m.def(
      "_identify",
      [](const py::object& scenario, const py::object& seed, const std::string& form,
         const std::string& optimizer, const std::string& coordinates, int samples,
         int validation_samples, const std::optional<std::string>& disturbance,
         const std::optional<std::string>& log, const py::object& plant, int torque_history) {
        return identify(scenario, seed,
                        {form, optimizer, coordinates, samples, validation_samples, disturbance,
                         torque_history},
                        log, plant);
      },
      py::arg("scenario"), py::arg("seed"), py::arg("form"), py::arg("optimizer"),
      py::arg("coordinates"), py::arg("samples"), py::arg("validation_samples"),
      py::arg("disturbance"), py::arg("log"), py::arg("plant") = py::none(),
      py::arg("torque_history") = 0, "anpc.identify's compiled part.");

  py::class_<SimulateResult>(m, "SimulateResult", "What anpc.simulate returns.")
      .def_readonly("trajectory", &SimulateResult::trajectory,
                    "simulation.csv's columns as float64 arrays: t [s], x, y [m], theta [rad], "
                    "v [m/s], omega [rad/s], tau_r, tau_l [N m] (the torques applied)")
      .def_readonly("scenario", &SimulateResult::scenario,
                    "the scenario as run: its duration and the excitation's seed set");
  m.def("_simulate", &simulate, py::arg("scenario"), py::arg("seed"), py::arg("torques"),
        py::arg("duration_s"), py::arg("plant") = py::none(), "anpc.simulate's compiled part.");

  py::class_<CompareResult> compare_result(m, "CompareResult", "What anpc.compare returns.");
  bind_table(compare_result, &CompareResult::table, "compare.csv",
             "scenario, controller, then the metrics of anpc.metric_columns() in their units "
             "(docs/metrics.md)");
  compare_result
      .def_readonly("runs", &CompareResult::runs,
                    "compare.json's runs: each run's metrics, scenario, label and controller")
      .def_readonly("csv", &CompareResult::csv, "the text of compare.csv")
      .def_readonly("markdown", &CompareResult::markdown, "the text of compare.md");
  m.def("compare", &compare,
        py::arg("scenarios") = std::vector<std::string>{"lemniscate", "square"},
        py::arg("seed") = py::none(), py::kw_only(), py::arg("plant") = py::none(),
        "Every controller (anpc with the neural and the nominal predictor, kanayama, "
        "linear-mpc) on each scenario, as `anpc compare --scenario ... --seed ...` runs them.\n\n"
        "scenarios: built-in names or scenario files (their controller: sections are the "
        "base of the four runs).\nseed: overrides the scenarios' seeds [integer >= 0].\n"
        "plant: a plant of one's own (docs/python.md) in place of every scenario's.\n"
        "Returns a CompareResult; the GIL is released while it runs.");

  py::class_<SweepResult> sweep_result(m, "SweepResult", "What anpc.sweep returns.");
  bind_table(sweep_result, &SweepResult::table, "sweep.csv",
             "q [1/m^2], r [1/(N m)^2], N, seed, then the metrics of anpc.metric_columns() in "
             "their units (docs/metrics.md)");
  sweep_result.def_readonly("csv", &SweepResult::csv, "the text of sweep.csv")
      .def_readonly("scenario", &SweepResult::scenario, "the scenario and controller swept");
  m.def("_sweep", &sweep, py::arg("scenario"), py::arg("q"), py::arg("r"), py::arg("horizon"),
        py::arg("seeds"), py::arg("options"), "anpc.sweep's compiled part.");

  py::class_<tool::StudyRow>(m, "_StudyRow", "One run of a study (a row of study.csv).")
      .def_readonly("scenario", &tool::StudyRow::scenario)
      .def_readonly("controller", &tool::StudyRow::controller)
      .def_readonly("seed", &tool::StudyRow::seed)
      .def(py::pickle(&study_row_state, &study_row_from));
  py::class_<StudyResult> study_result_class(m, "StudyResult", "What anpc.study returns.");
  bind_table(study_result_class, &StudyResult::table, "study.csv",
             "one per (variation, controller, seed): scenario, controller, seed, status, then "
             "the metrics of anpc.metric_columns() in their units (docs/metrics.md)");
  study_result_class
      .def_property_readonly(
          "summary", [](const StudyResult& r) { return r.summary.rows; },
          "summary.csv's rows as dicts, one per (variation, controller): runs, lost, the "
          "median, p90 and worst position RMS after the transient [m] (inf where lost runs "
          "reach them), velocity_reversals, winner")
      .def_property_readonly(
          "summary_columns", [](const StudyResult& r) { return r.summary.columns; },
          "summary.csv's columns as lists")
      .def_readonly("csv", &StudyResult::csv, "the text of study.csv")
      .def_readonly("summary_csv", &StudyResult::summary_csv, "the text of summary.csv")
      .def_readonly("summary_markdown", &StudyResult::summary_markdown, "the text of summary.md");
  m.def(
      "_study_groups",
      [](const std::string& path, const std::string& seeds) {
        return tool::study_groups(suite_of(path, seeds));
      },
      py::arg("suite"), py::arg("seeds"),
      "The (variation, seed) groups of a study: the shards anpc.study submits to an executor.");
  m.def("_study_shard", &study_shard, py::arg("suite"), py::arg("seeds"), py::arg("index"),
        py::arg("count"), py::arg("plant") = py::none(),
        "The runs of shard index/count of a study, on one thread (`plant`: a factory of the "
        "plant of every variation, or None).");
  m.def("_study_result", &study_result, py::arg("suite"), py::arg("seeds"), py::arg("rows"),
        "Every shard's runs into a StudyResult (the summary of `anpc study`).");
  py::class_<ReproduceResult> reproduce_result(m, "ReproduceResult",
                                               "What anpc.reproduce returns.");
  reproduce_result
      .def_property_readonly(
          "sweep", [](const ReproduceResult& r) { return r.sweep.rows; },
          "sweep/sweep.csv's rows as dicts: the Q/R sweep at N = 5 on the lemniscate (q "
          "[1/m^2], r [1/(N m)^2], N, seed and the metrics of anpc.metric_columns())")
      .def_property_readonly(
          "sweep_columns", [](const ReproduceResult& r) { return r.sweep.columns; },
          "sweep/sweep.csv's columns: a list of names, numpy arrays of numbers")
      .def_readonly("cases", &ReproduceResult::cases,
                    "the paper's cases (lemniscate N = 1, 5, square N = 1, 5): each the dict "
                    "`anpc reproduce` writes as runs/CASE/metrics.json")
      .def_readonly("trajectories", &ReproduceResult::trajectories,
                    "each case's runs/CASE/trajectory.csv columns as numpy arrays")
      .def_readonly("sweep_csv", &ReproduceResult::sweep_csv, "the text of sweep/sweep.csv")
      .def_readonly("identification", &ReproduceResult::identification,
                    "results.json's identification: the identifier's MSEs [m^2, rad^2]")
      .def_readonly("identifier", &ReproduceResult::identifier,
                    "the IdentifierModel every run shares")
      .def_readonly("feedforward", &ReproduceResult::feedforward,
                    "the FeedforwardModel every run shares, or None");
  m.def("reproduce", &reproduce, py::arg("seed") = py::none(),
        py::arg("q") = tool::ReproduceGrid{}.q, py::arg("r") = tool::ReproduceGrid{}.r,
        "The paper's section IV as `anpc reproduce --seed ... --q ... --r ...` computes it "
        "(without its figures and report): the identifier, the feedforward, the lemniscate and "
        "the square at N = 1 and N = 5 with the disturbance, and the sweep over q [1/m^2] x r "
        "[1/(N m)^2] at N = 5. seed overrides the scenarios' [integer >= 0]. Returns a "
        "ReproduceResult; the GIL is released while it runs (minutes with the full grid).");
}

}  // namespace anpc::python

PYBIND11_MODULE(_anpc, m) { anpc::python::bind(m); }
