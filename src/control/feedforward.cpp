#include "anpc/control/feedforward.hpp"

#include <cmath>
#include <stdexcept>

namespace anpc::control {

Eigen::Vector2d reference_velocity(const Pose& from, const Pose& to, double ts_s) {
  const double dtheta = to.z() - from.z();
  const double mean_heading = from.z() + 0.5 * dtheta;
  const double along =
      (to.x() - from.x()) * std::cos(mean_heading) + (to.y() - from.y()) * std::sin(mean_heading);
  const double half = 0.5 * dtheta;
  const double arc_per_chord = std::abs(half) > 1e-9 ? half / std::sin(half) : 1.0;
  return {along * arc_per_chord / ts_s, dtheta / ts_s};
}

ModelInverseFeedforward::ModelInverseFeedforward(plant::Parameters parameters, double sample_time_s)
    : parameters_(parameters), ts_(sample_time_s) {
  parameters_.validate();
  if (!(sample_time_s > 0.0)) throw std::invalid_argument("sample_time_s must be positive");
}

void ModelInverseFeedforward::reference_torques(const ControlInput& input,
                                                std::span<Torques> out) noexcept {
  const auto& ref = input.reference;
  const double gv = parameters_.linear_gain();
  const double gw = parameters_.angular_gain();
  for (std::size_t n = 0; n < out.size(); ++n) {
    if (n + 2 >= ref.size()) {
      out[n] = n > 0 ? out[n - 1] : Torques::Zero();
      continue;
    }
    // Mean velocities over two consecutive samples; their difference is the acceleration
    // around t_{n+1}, which is what the torque over [t_n, t_{n+1}] should mostly produce.
    const Eigen::Vector2d v0 = reference_velocity(ref[n], ref[n + 1], ts_);
    const Eigen::Vector2d v1 = reference_velocity(ref[n + 1], ref[n + 2], ts_);
    const Eigen::Vector2d accel = (v1 - v0) / ts_;
    const double sum = accel.x() / gv;   // tau_R + tau_L
    const double diff = accel.y() / gw;  // tau_L - tau_R
    out[n] = Torques(0.5 * (sum - diff), 0.5 * (sum + diff));
    if (!out[n].allFinite()) out[n].setZero();
  }
}

}  // namespace anpc::control
