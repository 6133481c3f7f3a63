#pragma once
// How well an identifier fits, predicts and linearises the plant (the metrics of
// docs/identification.md, "Measured figures"). Every figure is per pose component {x, y, theta},
// in m^2 and rad^2 for the MSEs (theta errors wrapped).

#include <Eigen/Core>
#include <vector>

#include "anpc/ident/data.hpp"
#include "anpc/ident/model.hpp"

namespace anpc::ident {

/// The paper reports its fit over its 125 training patterns.
inline constexpr int kPaperWindow = 125;

/// One-step predictions q_m(k+1), k = 0..T-1, of a set: from the measured state
/// (series-parallel) and free-running on the model's own outputs from q(0) (parallel).
struct Predictions {
  std::vector<Pose> series_parallel;
  std::vector<Pose> parallel;
};
[[nodiscard]] Predictions predict(const IdentifierModel& model, const IdentificationData& data);

/// MSE of the predictions over the first `samples` samples of the set (all when fewer).
[[nodiscard]] Eigen::Vector3d mse_series_parallel(const IdentifierModel& model,
                                                  const IdentificationData& data,
                                                  int samples = kPaperWindow);
[[nodiscard]] Eigen::Vector3d mse_parallel(const IdentifierModel& model,
                                           const IdentificationData& data,
                                           int samples = kPaperWindow);
/// MSE of the predictions `steps` samples ahead from every measured state along the set.
[[nodiscard]] Eigen::Vector3d mse_steps_ahead(const IdentifierModel& model,
                                              const IdentificationData& data, int steps = 5);

/// Whether a model is good enough to control with: its position error `steps` samples ahead
/// (the controller's horizon) from every state of a validation set, against the distance the
/// robot covers in those samples.
struct PredictionCheck {
  int steps = 5;
  double rms_position_error_m = 0.0;  ///< sqrt(MSE x + MSE y) of mse_steps_ahead
  double rms_displacement_m = 0.0;    ///< RMS of |p(k + steps) - p(k)| over the set
  /// rms_position_error_m / rms_displacement_m.
  [[nodiscard]] double relative_error() const {
    return rms_displacement_m > 0.0 ? rms_position_error_m / rms_displacement_m : 0.0;
  }
  /// Above this relative error the predictions are too poor to control with: a tenth of the
  /// distance covered over the horizon (a model trained on the ideal sensor is at about 1e-3,
  /// one that loses the robot at about 1; docs/robustness.md).
  static constexpr double kUsable = 0.1;
  [[nodiscard]] bool usable() const { return relative_error() <= kUsable; }
};
[[nodiscard]] PredictionCheck check_predictions(const IdentifierModel& model,
                                                const IdentificationData& validation,
                                                int steps = 5);

/// The plant's dq(k+1)/dtau(k) [3 x 2] from the true state of sample k, by central finite
/// differences on the simulator.
[[nodiscard]] Eigen::Matrix<double, 3, 2> plant_torque_jacobian(const IdentificationData& data,
                                                                int k, double step_Nm = 1e-5);
/// The same on `plant`, a plant of the data's robot and engine (it is reset twice).
[[nodiscard]] Eigen::Matrix<double, 3, 2> plant_torque_jacobian(const IdentificationData& data,
                                                                int k, plant::Plant& plant,
                                                                double step_Nm = 1e-5);

/// For each output row of dq(k+1)/dtau(k): RMS over the states of the set of (identifier row -
/// plant row), divided by the RMS of the plant row (the identifier from its series-parallel
/// state at each sample). NaN on a plant that resets only at rest (Plant::resets_in_motion).
[[nodiscard]] Eigen::Vector3d jacobian_error(const IdentifierModel& model,
                                             const IdentificationData& data);

struct IdentificationMetrics {
  Eigen::Vector3d train_mse_series_parallel, train_mse_parallel;
  Eigen::Vector3d validation_mse_series_parallel, validation_mse_parallel;
  Eigen::Vector3d validation_mse_5_steps_ahead;
  /// NaN when the data have no plant states to differentiate (data learnt from a log), or their
  /// plant resets only at rest.
  Eigen::Vector3d jacobian_error;
};
[[nodiscard]] IdentificationMetrics evaluate(const IdentifierModel& model,
                                             const IdentificationData& training,
                                             const IdentificationData& validation);

}  // namespace anpc::ident
