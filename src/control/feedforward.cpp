#include "anpc/control/feedforward.hpp"

#include <stdexcept>

#include "anpc/plant/kinematics.hpp"

namespace anpc::control {

ModelInverseFeedforward::ModelInverseFeedforward(plant::Parameters parameters, double sample_time_s)
    : parameters_(parameters), ts_(sample_time_s) {
  parameters_.validate();
  if (!(sample_time_s > 0.0)) throw std::invalid_argument("sample_time_s must be positive");
}

void ModelInverseFeedforward::reference_torques(const ControlInput& input,
                                                std::span<Torques> out) noexcept {
  const auto& ref = input.reference;
  for (std::size_t n = 0; n < out.size(); ++n) {
    if (n + 2 >= ref.size()) {
      out[n] = n > 0 ? out[n - 1] : Torques::Zero();
      continue;
    }
    // Mean velocities over two consecutive samples; their difference is the acceleration
    // around t_{n+1}, which is what the torque over [t_n, t_{n+1}] should mostly produce.
    const Eigen::Vector2d v0 = plant::arc_velocity(ref[n], ref[n + 1], ts_);
    const Eigen::Vector2d v1 = plant::arc_velocity(ref[n + 1], ref[n + 2], ts_);
    out[n] = plant::torques_for_accelerations(parameters_, (v1 - v0) / ts_);
    if (!out[n].allFinite()) out[n].setZero();
  }
}

}  // namespace anpc::control
