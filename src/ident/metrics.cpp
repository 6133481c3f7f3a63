#include "anpc/ident/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "anpc/ident/identifier.hpp"
#include "anpc/plant/plants.hpp"

namespace anpc::ident {

namespace {
Eigen::Vector3d squared(const Pose& reference, const Pose& actual) {
  return pose_error(reference, actual).array().square();
}
std::size_t at(int k) { return static_cast<std::size_t>(k); }
}  // namespace

Predictions predict(const IdentifierModel& model, const IdentificationData& data) {
  PostureIdentifier id(model);
  const int n = data.samples();
  Predictions p;
  p.series_parallel.reserve(at(n));
  p.parallel.reserve(at(n));
  Eigen::VectorXd z(id.state_size()), z_free(id.state_size());
  id.reset(data.measured[0]);
  id.current_state(z_free);
  for (int k = 0; k < n; ++k) {
    id.current_state(z);
    id.step(z, data.torque[at(k)], z, nullptr, nullptr);
    p.series_parallel.push_back(z.head<3>());
    id.step(z_free, data.torque[at(k)], z_free, nullptr, nullptr);
    p.parallel.push_back(z_free.head<3>());
    id.observe(data.measured[at(k + 1)], data.torque[at(k)]);
  }
  return p;
}

namespace {
Eigen::Vector3d mse_of(const std::vector<Pose>& predicted, const IdentificationData& data,
                       int samples) {
  const int n = std::min(samples, data.samples());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) sum += squared(data.measured[at(k + 1)], predicted[at(k)]);
  return sum / std::max(1, n);
}
}  // namespace

Eigen::Vector3d mse_series_parallel(const IdentifierModel& model, const IdentificationData& data,
                                    int samples) {
  return mse_of(predict(model, data.head(std::min(samples, data.samples()))).series_parallel, data,
                samples);
}

Eigen::Vector3d mse_parallel(const IdentifierModel& model, const IdentificationData& data,
                             int samples) {
  return mse_of(predict(model, data.head(std::min(samples, data.samples()))).parallel, data,
                samples);
}

Eigen::Vector3d mse_steps_ahead(const IdentifierModel& model, const IdentificationData& data,
                                int steps) {
  PostureIdentifier id(model);
  const int n = data.samples();
  Eigen::VectorXd z(id.state_size());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  id.reset(data.measured[0]);
  for (int k = 0; k + steps <= n; ++k) {
    id.current_state(z);
    for (int j = 0; j < steps; ++j) id.step(z, data.torque[at(k + j)], z, nullptr, nullptr);
    sum += squared(data.measured[at(k + steps)], z.head<3>());
    ++count;
    id.observe(data.measured[at(k + 1)], data.torque[at(k)]);
  }
  return sum / std::max(1, count);
}

PredictionCheck check_predictions(const IdentifierModel& model,
                                  const IdentificationData& validation, int steps) {
  PredictionCheck c;
  c.steps = steps;
  const Eigen::Vector3d mse = mse_steps_ahead(model, validation, steps);
  c.rms_position_error_m = std::sqrt(mse.x() + mse.y());
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k + steps <= validation.samples(); ++k) {
    sum +=
        (validation.measured[at(k + steps)] - validation.measured[at(k)]).head<2>().squaredNorm();
    ++count;
  }
  c.rms_displacement_m = std::sqrt(sum / std::max(1, count));
  return c;
}

Eigen::Matrix<double, 3, 2> plant_torque_jacobian(const IdentificationData& data, int k,
                                                  double step_Nm) {
  const std::unique_ptr<plant::Plant> plant = plant::make_plant(data.robot, data.engine);
  return plant_torque_jacobian(data, k, *plant, step_Nm);
}

Eigen::Matrix<double, 3, 2> plant_torque_jacobian(const IdentificationData& data, int k,
                                                  plant::Plant& robot, double step_Nm) {
  Eigen::Matrix<double, 3, 2> j;
  for (int c = 0; c < 2; ++c) {
    Torques plus = data.torque[at(k)], minus = data.torque[at(k)];
    plus[c] += step_Nm;
    minus[c] -= step_Nm;
    robot.reset(data.state[at(k)], data.time_s[at(k)]);
    robot.step(plus, data.sample_time_s);
    const Pose p = robot.state().pose();
    robot.reset(data.state[at(k)], data.time_s[at(k)]);
    robot.step(minus, data.sample_time_s);
    j.col(c) = (p - robot.state().pose()) / (2.0 * step_Nm);
  }
  return j;
}

Eigen::Vector3d jacobian_error(const IdentifierModel& model, const IdentificationData& data) {
  PostureIdentifier id(model);
  const int n = data.samples();
  Eigen::VectorXd z(id.state_size()), z_next(id.state_size());
  Eigen::MatrixXd d_state(id.state_size(), id.state_size()), d_tau(id.state_size(), 2);
  Eigen::Vector3d error = Eigen::Vector3d::Zero(), reference = Eigen::Vector3d::Zero();
  const std::unique_ptr<plant::Plant> robot = plant::make_plant(data.robot, data.engine);
  if (!robot->resets_in_motion()) return Eigen::Vector3d::Constant(std::nan(""));
  id.reset(data.measured[0]);
  for (int k = 0; k < n; ++k) {
    id.current_state(z);
    id.step(z, data.torque[at(k)], z_next, &d_state, &d_tau);
    const Eigen::Matrix<double, 3, 2> plant = plant_torque_jacobian(data, k, *robot);
    error += (d_tau.topRows<3>() - plant).rowwise().squaredNorm();
    reference += plant.rowwise().squaredNorm();
    id.observe(data.measured[at(k + 1)], data.torque[at(k)]);
  }
  return (error.array() / reference.array().max(1e-300)).sqrt();
}

IdentificationMetrics evaluate(const IdentifierModel& model, const IdentificationData& training,
                               const IdentificationData& validation) {
  IdentificationMetrics m;
  m.train_mse_series_parallel = mse_series_parallel(model, training);
  m.train_mse_parallel = mse_parallel(model, training);
  m.validation_mse_series_parallel = mse_series_parallel(model, validation);
  m.validation_mse_parallel = mse_parallel(model, validation);
  m.validation_mse_5_steps_ahead = mse_steps_ahead(model, validation, 5);
  m.jacobian_error = validation.state.empty()
                         ? Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN())
                         : jacobian_error(model, validation);
  return m;
}

}  // namespace anpc::ident
