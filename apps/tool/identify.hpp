#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "anpc/ident/data.hpp"
#include "anpc/ident/metrics.hpp"
#include "anpc/ident/training.hpp"
#include "anpc/sim/scenario.hpp"
#include "io/csv.hpp"

namespace anpc::tool {

/// The bounds of --samples and --validation-samples.
inline constexpr int kMinIdentifySamples = 10;
inline constexpr int kMaxIdentifySamples = 1000000;

/// The flags of `anpc identify` other than the scenario, its seed and the output folder.
struct IdentifySettings {
  std::string form = "increment";   ///< increment | paper
  std::string optimizer = "lm";     ///< lm | adam | gd
  std::string coordinates = "arc";  ///< arc | robot_frame
  int samples = 1000;
  int validation_samples = 1000;
  std::optional<std::string> disturbance;  ///< none (unset) | paper
  int torque_history = 0;  ///< previous torques in the increment form's input; 0: from the data
};

/// What `anpc identify` computes: the data, the trained identifier and its figures.
struct Identification {
  sim::Scenario scenario;  ///< with the disturbance the data was generated with
  ident::TrainingSettings settings;
  ident::IdentificationData training, validation;
  ident::TrainingResult result;
  ident::IdentificationMetrics metrics;
  ident::PredictionCheck check;
};

/// Generates the excitation data of `scenario` (its seed) and trains the identifier as `anpc
/// identify` does (`anpc.identify` in Python); throws io::InputError on a bad setting.
[[nodiscard]] Identification run_identify(sim::Scenario scenario, const IdentifySettings& settings,
                                          const ident::ProgressCallback& progress = {});

/// The identifier trained on `training` (with `validation` deciding when to stop), with its
/// figures and check: what run_identify and run_identify_log do after they have their data.
/// The scenario gives the seed and the records; the data's sample time is the model's.
[[nodiscard]] Identification run_identify_data(sim::Scenario scenario,
                                               const IdentifySettings& settings,
                                               ident::IdentificationData training,
                                               ident::IdentificationData validation,
                                               const ident::ProgressCallback& progress = {});

/// The share of a log's samples kept for validation (its end), and the fewest validation
/// samples a log must leave.
inline constexpr double kLogValidationShare = 0.25;
inline constexpr int kFewestLogValidationSamples = 50;

/// The identifier learnt from a log of a robot's run (`anpc identify --log`): the first 3/4 of
/// its samples train, the last 1/4 validate; the model's sample time is the log's. The scenario
/// gives the nominal robot; the log's pose is taken as measured (no sensor is applied). Throws
/// io::InputError naming `file` when the log has too few samples.
[[nodiscard]] Identification run_identify_log(sim::Scenario scenario,
                                              const IdentifySettings& settings,
                                              const io::PoseLog& log, const std::string& file,
                                              const ident::ProgressCallback& progress = {});

/// metrics.json of `anpc identify`.
[[nodiscard]] nlohmann::json identify_metrics_json(const Identification& r,
                                                   const IdentifySettings& settings);
/// identification.csv of `anpc identify`: a text column `set`, then the numbers of
/// identification_row.
[[nodiscard]] std::string identification_csv(const Identification& r);
[[nodiscard]] const std::vector<std::string>& identification_columns();
/// Row k of a set: the pose at t(k+1), the torques held over the sample that ended there and the
/// predictions of it (identification_columns()[1..]).
[[nodiscard]] std::array<double, 14> identification_row(const ident::IdentificationData& d,
                                                        const ident::Predictions& p, int k);
}  // namespace anpc::tool
