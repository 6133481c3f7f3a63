#pragma once
// Small models and data sets for the identifier's tests.

#include <random>

#include "anpc/ident/data.hpp"
#include "anpc/ident/model.hpp"

namespace anpc_test {

/// A model with every block of weights non-zero and a non-trivial scaling, so that no
/// derivative hides behind a zero.
inline anpc::ident::IdentifierModel random_model(anpc::ident::ModelForm form,
                                                 anpc::ident::IncrementCoordinates coordinates,
                                                 unsigned seed, Eigen::Index hidden = 4,
                                                 int torque_history = 1) {
  auto m = anpc::ident::IdentifierModel::untrained(form, coordinates, hidden, true, 0.5, seed,
                                                   torque_history);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 0.5);
  std::uniform_real_distribution<double> positive(0.5, 2.0);
  for (Eigen::Index i = 0; i < m.network.parameter_count(); ++i) {
    m.network.mutable_parameters()[i] = normal(rng);
  }
  for (Eigen::Index i = 0; i < m.scaling.input_scale.size(); ++i) {
    m.scaling.input_scale[i] = 0.1 * positive(rng);
    m.scaling.input_offset[i] = 0.01 * normal(rng);
  }
  for (Eigen::Index i = 0; i < 3; ++i) {
    m.scaling.output_scale[i] = 0.1 * positive(rng);
    m.scaling.output_offset[i] = 0.01 * normal(rng);
  }
  return m;
}

inline anpc::ident::IdentificationData small_data(int samples, std::uint64_t seed = 3) {
  anpc::ident::DataSettings s;
  s.samples = samples;
  s.seed = seed;
  return anpc::ident::generate_data(s);
}

}  // namespace anpc_test
