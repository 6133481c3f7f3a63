// The readers of user files refuse what they cannot use with an io::InputError of one line that
// names the file and the field. Each case here is a bug found by the fuzzers (fuzz/) or while
// writing them; its input is in the seed corpus fuzz/corpus/<target>/ as well.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "anpc/sim/metric_table.hpp"
#include "anpc_test/cli_runner.hpp"
#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/feedforward_json.hpp"
#include "io/metrics_table.hpp"
#include "io/model_json.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/controller_spec.hpp"

namespace {
using anpc_test::read_text;
using anpc_test::TempDir;

std::string corpus(const std::string& name) {
  return read_text(std::filesystem::path(ANPC_SOURCE_DIR) / "fuzz" / "corpus" / name);
}

// `text` with `from` replaced by `to` (once).
std::string edited(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// `read` throws an InputError of one line that starts with `file` and contains `expected`.
template <typename Read>
void expect_refusal(const std::filesystem::path& file, const std::string& expected, Read read) {
  try {
    read();
    ADD_FAILURE() << "accepted " << file;
  } catch (const anpc::io::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind(file.string() + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(expected), std::string::npos) << what;
  }
}

TEST(Readers, AModelSizeTooLargeIsRefusedBeforeTheLayoutIsComputed) {
  // hidden = 5e9 made the layout's hidden * hidden overflow (undefined behaviour).
  TempDir dir;
  const auto file = dir / "model.json";
  dir.write("model.json", edited(corpus("identifier_model/paper-2-hidden.json"), "\"hidden\": 2",
                                 "\"hidden\": 5000000000"));
  expect_refusal(file, "key 'sizes.hidden': expected an integer in [1, 100000]",
                 [&] { (void)anpc::io::load_model(file.string()); });
  const auto ff = dir / "feedforward.json";
  dir.write("feedforward.json", edited(corpus("feedforward_model/increment-2-hidden.json"),
                                       "\"hidden\": 2", "\"hidden\": 3037000500"));
  expect_refusal(ff, "key 'sizes.hidden': expected an integer in [1, 100000]",
                 [&] { (void)anpc::io::load_feedforward(ff.string()); });
}

TEST(Readers, ATrainingCountBeyondAnIntIsRefused) {
  // It was cast to int: 4294967297 read as 1.
  TempDir dir;
  const auto file = dir / "model.json";
  dir.write("model.json", edited(corpus("identifier_model/paper-2-hidden.json"),
                                 "\"training_samples\": 1000", "\"training_samples\": 4294967297"));
  expect_refusal(file, "key 'training.training_samples': expected an integer in [0, 2147483647]",
                 [&] { (void)anpc::io::load_model(file.string()); });
}

TEST(Readers, AScenarioKeyThatIsAListIsRefused) {
  // yaml-cpp's conversion error escaped: "anpc: error: bad conversion", exit 1.
  TempDir dir;
  const auto file = dir / "s.yaml";
  dir.write("s.yaml", "name: x\n[a, b]: 1\n");
  expect_refusal(file, "expected names as keys, got a list or mapping (line 2)",
                 [&] { (void)anpc::io::load_scenario(file.string()); });
  dir.write("s.yaml", "controller:\n  {kind: anpc}: 1\n");
  expect_refusal(file, "key 'controller': expected names as keys",
                 [&] { (void)anpc::tool::controller_spec_from(file.string()); });
}

TEST(Readers, ANestedListWhereNumbersBelongIsRefused) {
  // The same conversion error, from the message's own conversion of the element.
  TempDir dir;
  const auto file = dir / "s.yaml";
  dir.write("s.yaml", "initial_pose: [[1], 2, 3]\n");
  expect_refusal(file, "key 'initial_pose': expected a list of 3 numbers, got a nested list",
                 [&] { (void)anpc::io::load_scenario(file.string()); });
}

TEST(Readers, AValueWithALineBreakIsQuotedOnOneLine) {
  TempDir dir;
  const auto file = dir / "s.yaml";
  dir.write("s.yaml", "estimator: {kind: \"e\\nkf\\t\"}\n");
  expect_refusal(file, "key 'estimator.kind': expected one of: auto, none, ekf, got 'e\\nkf\\x09'",
                 [&] { (void)anpc::io::load_scenario(file.string()); });
  dir.write("s.yaml", "controller: {kind: \"an\\npc\"}\n");
  expect_refusal(file, "got 'an\\npc'",
                 [&] { (void)anpc::tool::controller_spec_from(file.string()); });
}

TEST(Readers, AScenarioStringThatIsNotUtf8IsRefused) {
  // It was read, and run.json's writer threw nlohmann's "invalid UTF-8 byte" after the run.
  TempDir dir;
  const auto file = dir / "s.yaml";
  dir.write("s.yaml", "name: caf\xe9\n");
  expect_refusal(file, "key 'name': expected UTF-8 text",
                 [&] { (void)anpc::io::load_scenario(file.string()); });
  dir.write("s.yaml", "name: caf\xc3\xa9 \xf0\x9f\x9a\x97\n");  // "cafe" with an accent, a car
  EXPECT_EQ(anpc::io::load_scenario(file.string()).name, "caf\xc3\xa9 \xf0\x9f\x9a\x97");
  for (const char* bad : {"\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\xe2\x82"}) {
    dir.write("s.yaml", std::string("trajectory: {kind: file, file: \"") + bad + "\"}\n");
    expect_refusal(file, "key 'trajectory.file': expected UTF-8 text",
                   [&] { (void)anpc::io::load_scenario(file.string()); });
  }
}

}  // namespace

namespace {
using anpc::io::read_torque_file;
using anpc::io::read_trajectory_file;

// The CSV readers (libcsv underneath): RFC 4180 text, blank lines skipped, fields trimmed, the
// line of every refusal counted in the file as written.
TEST(Readers, ACsvTrajectoryReadsQuotedTrimmedFieldsAndSkipsBlankLines) {
  TempDir dir;
  const auto file = dir / "lap.csv";
  dir.write("lap.csv", "t, x ,\"y\",note\r\n0,0,0,start\r\n\r\n1, 1 ,\"2\",\"a, b\"\r\n");
  const anpc::trajectory::Sampled lap = read_trajectory_file(file.string());
  EXPECT_DOUBLE_EQ(lap.lap_s(), 1.0);
  EXPECT_DOUBLE_EQ(lap.pose(1.0).x(), 1.0);
  EXPECT_DOUBLE_EQ(lap.pose(1.0).y(), 2.0);
}

TEST(Readers, ACsvRefusalNamesTheLineAsWritten) {
  TempDir dir;
  const auto file = dir / "torques.csv";
  const auto refused = [&](const std::string& text, const std::string& expected) {
    dir.write("torques.csv", text);
    expect_refusal(file, expected, [&] { (void)read_torque_file(file.string()); });
  };
  refused("t,tau_r,tau_l\n0,0,0\n\n1,nan,0\n", "line 4, column 'tau_r': expected a finite number");
  refused("t,tau_r\n0,0\n", "missing column 'tau_l' in the header (expected t,tau_r,tau_l");
  refused("t,tau_r,tau_l,t\n0,0,0,0\n", "column 't' named twice in the header");
  refused("t,tau_r,tau_l\n0,0\n", "line 2: expected 3 fields as in the header, got 2");
  refused("t,tau_r,tau_l\n0,0,0,0\n", "line 2: expected 3 fields as in the header, got more");
  refused("t,tau_r,tau_l\n0,\"0\"1,0\n", "line 2: not a valid CSV file");
  refused("", "expected a header naming the columns (t,tau_r,tau_l), got an empty file");
  refused("t,tau_r,tau_l\n1,0,0\n1,0,0\n", "line 3: expected strictly increasing t");
}

TEST(Readers, ACsvFieldWithALineBreakIsQuotedOnOneLine) {
  TempDir dir;
  const auto file = dir / "lap.csv";
  dir.write("lap.csv", "t,x,y\n0,0,\"1\n2\"\n1,1,1\n");
  expect_refusal(file, "line 3, column 'y': expected a finite number, got '1\\n2'",
                 [&] { (void)read_trajectory_file(file.string()); });
}

// A run's metrics whose every stored figure has its own value (a loss at t = 12.5 s, flipped).
anpc::sim::Metrics distinct_metrics() {
  anpc::sim::Metrics m;
  double value = 1.0;
  for (const auto& c : anpc::sim::metric_columns()) {
    if (c.set == nullptr) continue;
    c.set(m, c.kind == anpc::sim::MetricKind::LossReason ? 3.0
             : c.name == "tracking_lost_at_s"            ? 12.5
                                                         : (value += 1.0));
  }
  return m;
}

// metrics.json's schema, written out: every figure's place, which readers of the file (scripts,
// notebooks, the report) rely on.
TEST(MetricsFiles, EveryFigureHasItsPlaceInMetricsJson) {
  const std::vector<std::pair<std::string, std::string>> expected{
      {"samples", "/samples"},
      {"mse_x", "/mse/x"},
      {"mse_y", "/mse/y"},
      {"mse_theta", "/mse/theta"},
      {"rms_after_x", "/rms_after_transient/x"},
      {"rms_after_y", "/rms_after_transient/y"},
      {"rms_after_theta", "/rms_after_transient/theta"},
      {"position_rms_after_m", "/position_rms_after_transient"},
      {"max_after_x", "/max_abs_error_after_transient/x"},
      {"max_after_y", "/max_abs_error_after_transient/y"},
      {"max_after_theta", "/max_abs_error_after_transient/theta"},
      {"max_after_position_m", "/max_position_error_at_samples_after_transient"},
      {"max_between_samples_m", "/max_position_error_between_samples"},
      {"max_abs_torque_right", "/max_abs_torque/right"},
      {"max_abs_torque_left", "/max_abs_torque/left"},
      {"control_effort", "/control_effort"},
      {"torque_total_variation", "/torque_total_variation"},
      {"velocity_reversals_whole_run", "/velocity_reversals_whole_run"},
      {"velocity_reversals_after_transient", "/velocity_reversals_after_transient"},
      {"peak_speed_mps", "/peak_speed_mps"},
      {"peak_angular_speed_radps", "/peak_angular_speed_radps"},
      {"reference_peak_speed_mps", "/reference_peak_speed_mps"},
      {"motion_limited_samples", "/motion_limited_samples"},
      {"wheel_slip_samples", "/wheel_slip_samples"},
      {"peak_slip_speed_mps", "/peak_slip_speed_mps"},
      {"status_ok", "/status_counts/ok"},
      {"status_max_iterations", "/status_counts/max_iterations"},
      {"status_time_budget", "/status_counts/time_budget"},
      {"status_non_finite", "/status_counts/non_finite"},
      {"status_invalid_input", "/status_counts/invalid_input"},
      {"max_iterations_fraction", "/max_iterations_fraction"},
      {"tracking_lost_at_s", "/tracking_lost_at_s"},
      {"tracking_lost_reason", "/tracking_lost_reason"},
      {"step_us_median", "/compute_time_us/median"},
      {"step_us_p99", "/compute_time_us/p99"},
      {"step_us_max", "/compute_time_us/max"}};
  std::vector<std::pair<std::string, std::string>> table;
  for (const auto& c : anpc::sim::metric_columns()) {
    table.emplace_back(std::string(c.name), std::string(c.json_pointer));
  }
  EXPECT_EQ(table, expected);
}

TEST(MetricsFiles, MetricsJsonHoldsEveryFigureAtItsPlace) {
  const anpc::sim::Metrics m = distinct_metrics();
  const nlohmann::json j = anpc::io::metrics_to_json(m, 10.0);
  for (const auto& c : anpc::sim::metric_columns()) {
    const nlohmann::json& v = j.at(nlohmann::json::json_pointer(std::string(c.json_pointer)));
    switch (c.kind) {
      case anpc::sim::MetricKind::Count:
        EXPECT_TRUE(v.is_number_integer()) << c.name;
        EXPECT_EQ(v.get<double>(), c.get(m)) << c.name;
        break;
      case anpc::sim::MetricKind::LossReason:
        EXPECT_EQ(v, "flipped") << c.name;
        break;
      default:
        if (std::isfinite(c.get(m))) {
          EXPECT_EQ(v.get<double>(), c.get(m)) << c.name;
        } else {
          EXPECT_TRUE(v.is_null()) << c.name;  // the lost run's position RMS, +inf
        }
    }
  }
  EXPECT_EQ(j["transient_s"], 10.0);
  EXPECT_EQ(j["tracking_lost"], anpc::sim::describe(*m.lost));
  anpc::sim::Metrics tracked = m;
  tracked.lost.reset();
  const nlohmann::json t = anpc::io::metrics_to_json(tracked, 10.0);
  EXPECT_TRUE(t["tracking_lost_at_s"].is_null());
  EXPECT_TRUE(t["tracking_lost_reason"].is_null());
  EXPECT_TRUE(t["tracking_lost"].is_null());
}

TEST(MetricsFiles, ARowOfMetricsReadsBackOrIsRefusedNamingTheColumnAndLine) {
  const anpc::sim::Metrics m = distinct_metrics();
  std::vector<double> values = anpc::io::metric_values(m);
  ASSERT_EQ(values.size(), anpc::io::metric_names().size());
  const auto at = [&](std::size_t i) { return values[i]; };
  const std::vector<double> back =
      anpc::io::metric_values(anpc::io::metrics_from_values(at, "study.csv", 7));
  for (std::size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(back[i], values[i]) << anpc::io::metric_names()[i];
  }
  const auto index = [](const std::string& name) {
    const auto& names = anpc::io::metric_names();
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  values[index("velocity_reversals_whole_run")] = 2.5;
  expect_refusal("study.csv", "velocity_reversals_whole_run",
                 [&] { (void)anpc::io::metrics_from_values(at, "study.csv", 7); });
  values[index("velocity_reversals_whole_run")] = 2;
  values[index("tracking_lost_reason")] = std::nan("");  // a time without a reason
  expect_refusal("study.csv", "line 7",
                 [&] { (void)anpc::io::metrics_from_values(at, "study.csv", 7); });
}

}  // namespace
