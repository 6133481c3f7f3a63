// The settings tables of recipe/options.hpp: each choice's names are its enum's own, keys and
// flags are unique, a section written out reads back to the same settings, and the keys read are
// exactly the keys docs/scenarios.md documents.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "anpc/recipe/controller_spec.hpp"
#include "anpc/recipe/options.hpp"
#include "io/controller_yaml.hpp"
#include "io/option_table.hpp"
#include "io/scenario_yaml.hpp"

namespace {
using namespace anpc;

template <typename S>
void expect_consistent(std::span<const recipe::Option<S>> table) {
  std::set<std::string_view> keys, flags;
  for (const auto& o : table) {
    EXPECT_TRUE(keys.insert(o.key).second) << "duplicate key " << o.key;
    if (!o.flag.empty()) {
      EXPECT_TRUE(flags.insert(o.flag).second) << "duplicate flag " << o.flag;
    }
    EXPECT_FALSE(o.help.empty()) << o.key;
    if (o.type == recipe::OptionType::Choice) {
      ASSERT_FALSE(o.choices.empty()) << o.key;
      for (const std::string_view name : o.choices) {
        S s{};
        o.set_choice(s, name);
        EXPECT_EQ(o.choice(s), name) << o.key;  // the enum's to_string gives the name back
      }
    } else if (o.type != recipe::OptionType::Boolean) {
      EXPECT_LE(o.min, o.max) << o.key;
    }
  }
}

TEST(Options, TablesAreConsistent) {
  expect_consistent(recipe::controller_options());
  expect_consistent(recipe::predictive_options());
  expect_consistent(recipe::motion_limit_options());
  expect_consistent(recipe::adaptation_options());
  expect_consistent(recipe::kanayama_options());
  expect_consistent(recipe::linear_mpc_options());
}

TEST(Options, EnumNamesRoundTrip) {
  for (auto k : {recipe::ControllerKind::Anpc, recipe::ControllerKind::Kanayama,
                 recipe::ControllerKind::LinearMpc}) {
    EXPECT_EQ(recipe::controller_kind_from_string(recipe::to_string(k)), k);
  }
  for (auto k : {recipe::PredictorKind::Neural, recipe::PredictorKind::Nominal}) {
    EXPECT_EQ(recipe::predictor_kind_from_string(recipe::to_string(k)), k);
  }
  for (auto k : {recipe::FeedforwardKind::Neural, recipe::FeedforwardKind::ModelInverse,
                 recipe::FeedforwardKind::None}) {
    EXPECT_EQ(recipe::feedforward_kind_from_string(recipe::to_string(k)), k);
  }
  for (auto o :
       {control::Optimizer::Paper, control::Optimizer::Gradient, control::Optimizer::GaussNewton,
        control::Optimizer::GaussNewtonReusedHessian, control::Optimizer::RealTimeIteration}) {
    EXPECT_EQ(control::optimizer_from_string(control::to_string(o)), o);
  }
  for (auto a : {control::ApplyRule::First, control::ApplyRule::Last}) {
    EXPECT_EQ(control::apply_rule_from_string(control::to_string(a)), a);
  }
  for (auto m : {control::MpcModel::Kinematic, control::MpcModel::VelocityAugmented}) {
    EXPECT_EQ(control::mpc_model_from_string(control::to_string(m)), m);
  }
  EXPECT_FALSE(recipe::controller_kind_from_string("Anpc"));
  EXPECT_FALSE(control::optimizer_from_string("gauss_newton"));
}

// The controller section written as YAML and read back over the defaults gives the same
// settings, for the presets and for a spec with every value changed.
TEST(Options, ControllerSectionReadsBack) {
  recipe::ControllerSpec changed = recipe::tuned_controller();
  changed.kind = recipe::ControllerKind::LinearMpc;
  changed.anpc.q = 0.1 + 0.2;  // a double that prints with 17 digits
  changed.context.motion.max_speed_mps = std::numeric_limits<double>::infinity();
  changed.anpc.warm_start = false;
  changed.linear_mpc = control::LinearMpcSettings::kinematic();
  changed.linear_mpc.pose_weight.z() = 1.0 / 3.0;
  changed.kanayama.k_y_per_m2 = 12.5;
  for (const recipe::ControllerSpec& spec :
       {recipe::tuned_controller(), recipe::paper_controller(), changed}) {
    const nlohmann::json written = io::controller_to_json(spec);
    const YAML::Node node = YAML::Load(io::to_yaml(written));
    recipe::ControllerSpec read;
    io::read_controller(io::YamlReader(node, "test.yaml", ""), read);
    EXPECT_EQ(io::controller_to_json(read), written) << io::to_yaml(written);
  }
}

// A library user who builds the controller's settings by default gets the tuned preset: every
// key of the table as the tuned spec resolved for the paper's sample time has it.
TEST(Options, TheLibrarysDefaultSettingsAreTheTunedPresets) {
  recipe::ControllerSpec tuned = recipe::tuned_controller();
  tuned.apply_scenario(sim::paper_lemniscate());
  recipe::ControllerSpec library = tuned;
  library.anpc = control::PredictiveSettings{};
  library.anpc.prediction_step_s = tuned.anpc.prediction_step_s;  // 0: the sample time, 0.5 s
  EXPECT_EQ(io::controller_to_json(library), io::controller_to_json(tuned));
  EXPECT_EQ(library.anpc.tail_steps, tuned.anpc.tail_steps);  // tail_s in the table
  EXPECT_EQ(tuned.anpc.horizon, 5);
  // And the paper's controller is a preset apart from it.
  const recipe::ControllerSpec paper = recipe::paper_controller();
  EXPECT_EQ(paper.anpc.optimizer, control::Optimizer::Paper);
  EXPECT_FALSE(paper.adaptation.enabled);
  EXPECT_FALSE(paper.context.motion.active());
}

// The values of a Number or Integer option that its range accepts: its ends (where they are in
// the range and finite) and a value inside.
template <typename S>
std::vector<double> accepted_values(const recipe::Option<S>& o) {
  std::vector<double> v;
  const bool bounded = std::isfinite(o.max) && o.max < recipe::kUnbounded;
  if (!o.above_min) v.push_back(o.min);
  if (bounded) v.push_back(o.max);
  v.push_back(bounded ? 0.5 * (o.min + o.max) : o.min + 1.0);
  if (o.type == recipe::OptionType::Integer) {
    for (double& x : v) x = std::round(x);
  }
  return v;
}

// Sets the Number or Integer option `o` to `v` on the part of `spec` its table reads.
template <typename S>
void set_in(recipe::ControllerSpec& spec, const recipe::Option<S>& o, double v) {
  recipe::for_each_controller_table(spec, [&](auto, auto& part) {
    if constexpr (std::is_same_v<std::decay_t<decltype(part)>, S>) {
      if (o.type == recipe::OptionType::Number) {
        o.number(part) = v;
      } else {
        o.integer(part) = static_cast<int>(v);
      }
    }
  });
}

// Every value a scenario file may give a setting, the library accepts: a run never refuses what
// the file's reader let through (the tables' ranges and the settings' validate() agree).
TEST(Options, EveryValueTheTablesAcceptTheControllersAccept) {
  const sim::Scenario scenario = sim::paper_lemniscate();
  // Each value of each table of the controller section, set on the tuned spec, which is then
  // resolved for the scenario and checked as a run checks it.
  recipe::ControllerSpec shape;
  recipe::for_each_controller_table(shape, [&](auto table, auto&) {
    for (const auto& o : table) {
      if (o.type != recipe::OptionType::Number && o.type != recipe::OptionType::Integer) continue;
      for (const double v : accepted_values(o)) {
        SCOPED_TRACE(std::string(o.key) + " = " + std::to_string(v));
        recipe::ControllerSpec spec = recipe::tuned_controller();
        set_in(spec, o, v);
        EXPECT_NO_THROW({
          spec.apply_scenario(scenario);
          spec.context.validate();
          spec.anpc.validate(spec.context.sample_time_s);
          spec.adaptation.validate();
        });
      }
    }
  });
  for (const auto& o : recipe::predictive_options()) {
    if (o.type != recipe::OptionType::Number && o.type != recipe::OptionType::Integer) continue;
    for (const double v : accepted_values(o)) {
      SCOPED_TRACE(std::string(o.key) + " = " + std::to_string(v));
      control::PredictiveSettings p;
      if (o.type == recipe::OptionType::Number) {
        o.number(p) = v;
      } else {
        o.integer(p) = static_cast<int>(v);
      }
      EXPECT_NO_THROW(p.validate(0.5));
    }
  }
  for (const auto& o : recipe::kanayama_options()) {
    for (const double v : accepted_values(o)) {
      SCOPED_TRACE(std::string(o.key) + " = " + std::to_string(v));
      control::KanayamaSettings k;
      o.number(k) = v;
      EXPECT_NO_THROW(k.validate());
    }
  }
  for (const auto& o : recipe::linear_mpc_options()) {
    if (o.type != recipe::OptionType::Number && o.type != recipe::OptionType::Integer) continue;
    for (const double v : accepted_values(o)) {
      SCOPED_TRACE(std::string(o.key) + " = " + std::to_string(v));
      control::LinearMpcSettings m;
      if (o.type == recipe::OptionType::Number) {
        o.number(m) = v;
      } else {
        o.integer(m) = static_cast<int>(v);
      }
      EXPECT_NO_THROW(m.validate());
    }
  }
}

// The values just outside a Number or Integer option's range: below its low end (at it when the
// end is excluded), above its high end when it has one, and NaN for a Number.
template <typename S>
std::vector<double> refused_values(const recipe::Option<S>& o) {
  const double step = o.type == recipe::OptionType::Integer ? 1.0 : std::max(1e-9, 1e-6 * o.min);
  std::vector<double> v{o.above_min ? o.min : o.min - step};
  if (std::isfinite(o.max)) v.push_back(o.max + std::max(step, 1e-6 * o.max));
  if (o.type == recipe::OptionType::Number) v.push_back(std::nan(""));
  return v;
}

// The settings' validate() is their table: each value outside a row's range is refused with a
// message that names the row's key, and each value inside is taken (above).
template <typename S, typename Validate>
void expect_refused_outside(std::span<const recipe::Option<S>> table, const S& valid,
                            Validate validate) {
  for (const auto& o : table) {
    if (o.type != recipe::OptionType::Number && o.type != recipe::OptionType::Integer) continue;
    for (const double v : refused_values(o)) {
      SCOPED_TRACE(std::string(o.key) + " = " + std::to_string(v));
      S s = valid;
      if (o.type == recipe::OptionType::Number) {
        o.number(s) = v;
      } else {
        o.integer(s) = static_cast<int>(v);
      }
      try {
        validate(s);
        ADD_FAILURE() << "accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(std::string(o.key) + " must be"), std::string::npos)
            << e.what();
      }
    }
  }
}

TEST(Options, TheControllersRefuseWhatTheirTablesRefuse) {
  expect_refused_outside(recipe::predictive_options(), control::PredictiveSettings{},
                         [](const control::PredictiveSettings& s) { s.validate(0.5); });
  expect_refused_outside(recipe::motion_limit_options(), control::MotionLimits{},
                         [](const control::MotionLimits& s) { s.validate(); });
  expect_refused_outside(recipe::adaptation_options(), ident::AdaptationSettings{},
                         [](const ident::AdaptationSettings& s) { s.validate(); });
  expect_refused_outside(recipe::kanayama_options(), control::KanayamaSettings{},
                         [](const control::KanayamaSettings& s) { s.validate(); });
  expect_refused_outside(recipe::linear_mpc_options(), control::LinearMpcSettings{},
                         [](const control::LinearMpcSettings& s) { s.validate(); });
}

// The two presets' figures, written out: the tuned one's (docs/control.md says how they were
// chosen) and the paper's (section III.C, fig. 10's best weights).
TEST(Options, ThePresetsHoldTheirFigures) {
  const nlohmann::json tuned = io::controller_to_json(recipe::tuned_controller());
  const nlohmann::json expected_tuned{{"kind", "anpc"},
                                      {"predictor", "neural"},
                                      {"feedforward", "neural"},
                                      {"horizon", 0},
                                      {"horizon_s", 2.5},
                                      {"prediction_step_s", 0.0},
                                      {"weight_step_s", 0.5},
                                      {"tail_s", 1.0},
                                      {"horizon_to_limits", true},
                                      {"q", 100.0},
                                      {"q_theta", 1.0},
                                      {"r", 0.1},
                                      {"r_rate", 1.0},
                                      {"q_v", 100.0},
                                      {"q_omega", 0.0},
                                      {"speed_weight_after_start", 0.1},
                                      {"start_radius_m", 0.02},
                                      {"optimizer", "gauss-newton"},
                                      {"max_iterations", 20},
                                      {"tolerance", 1e-9},
                                      {"max_speed_mps", 0.5},
                                      {"adapt", true},
                                      {"adapt_dead_zone_m", 0.003},
                                      {"adapt_hold_at_limits", true},
                                      {"adapt_hold_error_m", 0.05}};
  for (const auto& [key, value] : expected_tuned.items()) EXPECT_EQ(tuned.at(key), value) << key;
  const nlohmann::json paper = io::controller_to_json(recipe::paper_controller());
  const double inf = std::numeric_limits<double>::infinity();
  const nlohmann::json expected_paper{{"horizon", 0},
                                      {"horizon_s", 2.5},
                                      {"weight_step_s", 0.5},
                                      {"tail_s", 0.0},
                                      {"horizon_to_limits", false},
                                      {"q", 0.01},
                                      {"q_theta", 0.01},
                                      {"r", 1.0},
                                      {"r_rate", 0.0},
                                      {"q_v", 0.0},
                                      {"q_omega", 0.0},
                                      {"optimizer", "paper"},
                                      {"max_speed_mps", inf},
                                      {"max_angular_speed_radps", inf},
                                      {"adapt", false},
                                      {"adapt_dead_zone_m", 0.0},
                                      {"adapt_hold_at_limits", false},
                                      {"adapt_hold_error_m", inf}};
  for (const auto& [key, value] : expected_paper.items()) EXPECT_EQ(paper.at(key), value) << key;
}

TEST(Options, OutOfRangeValueNamesTheKeyAndTheRange) {
  const YAML::Node node = YAML::Load("horizon: 51\n");
  recipe::ControllerSpec spec;
  try {
    io::read_controller(io::YamlReader(node, "f.yaml", "controller"), spec);
    FAIL() << "accepted horizon 51";
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("controller.horizon"), std::string::npos) << what;
    EXPECT_NE(what.find("[0, 50]"), std::string::npos) << what;
  }
}

// The backquoted names in the first column of the table under `heading` in docs/scenarios.md.
std::set<std::string> documented_keys(const std::string& heading) {
  std::ifstream in(std::filesystem::path(ANPC_SOURCE_DIR) / "docs" / "scenarios.md");
  std::string line;
  bool inside = false;
  std::set<std::string> keys;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      inside = line == heading;
      continue;
    }
    if (!inside || line.rfind("| `", 0) != 0) continue;
    const std::string first = line.substr(1, line.find('|', 1) - 1);
    std::size_t at = 0;
    while ((at = first.find('`', at)) != std::string::npos) {
      const std::size_t end = first.find('`', at + 1);
      keys.insert(first.substr(at + 1, end - at - 1));
      at = end + 1;
    }
  }
  return keys;
}

template <typename S>
std::set<std::string> table_keys(std::span<const recipe::Option<S>> table) {
  std::set<std::string> keys;
  for (const auto& o : table) keys.emplace(o.key);
  return keys;
}

TEST(Options, KeysAreTheDocumentedOnes) {
  std::set<std::string> controller;
  recipe::ControllerSpec spec;
  recipe::for_each_controller_table(spec, [&](auto table, auto&) {
    for (const std::string& k : table_keys(table)) controller.insert(k);
  });
  controller.insert({"kanayama", "linear_mpc", "nominal_model"});
  EXPECT_EQ(documented_keys("## `controller`"), controller);
  EXPECT_EQ(documented_keys("### `controller.kanayama`"), table_keys(recipe::kanayama_options()));
  EXPECT_EQ(documented_keys("### `controller.linear_mpc`"),
            table_keys(recipe::linear_mpc_options()));
  EXPECT_EQ(documented_keys("### `controller.nominal_model`"),
            table_keys(recipe::nominal_model_options()));
}

TEST(Options, ScenarioKeysAreTheDocumentedOnes) {
  const std::map<std::string, std::string> heading{{"top level", "## Top level"},
                                                   {"plant", "## `plant`"},
                                                   {"disturbance term", "## `disturbance`"},
                                                   {"torque_limits", "## `torque_limits`"},
                                                   {"sensor", "## `sensor`"},
                                                   {"sensor.encoders", "### `sensor.encoders`"},
                                                   {"estimator", "## `estimator`"},
                                                   {"events", "## `events`"},
                                                   {"excitation", "## `excitation`"}};
  ASSERT_EQ(io::scenario_sections().size(), heading.size());
  for (const auto& section : io::scenario_sections()) {
    const std::set<std::string> keys(section.keys.begin(), section.keys.end());
    EXPECT_EQ(documented_keys(heading.at(section.name)), keys) << section.name;
  }
}

}  // namespace
