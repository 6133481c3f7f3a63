#include "neural_step.hpp"

#include <stdexcept>
#include <string>

namespace anpc::peers {

NeuralModel NeuralModel::of(const ident::IdentifierModel& model) {
  model.validate();
  if (model.form != ident::ModelForm::Increment ||
      model.coordinates != ident::IncrementCoordinates::Arc) {
    throw std::invalid_argument(
        "peers: the neural step supports the increment form in arc coordinates only, not " +
        std::string(ident::to_string(model.form)) + " / " +
        std::string(ident::to_string(model.coordinates)));
  }
  if (model.network.hidden() > kMaxHidden) {
    throw std::invalid_argument("peers: the neural step holds at most " +
                                std::to_string(kMaxHidden) + " hidden units, not " +
                                std::to_string(model.network.hidden()));
  }
  if (model.form == ident::ModelForm::Increment && model.torque_history != 1) {
    throw std::invalid_argument("peers: the neural step takes one torque back, not " +
                                std::to_string(model.torque_history));
  }
  NeuralModel m;
  m.model = &model;
  m.layout = ident::StateLayout::of(model);
  m.direct = model.network.topology().direct_input_output;
  return m;
}

}  // namespace anpc::peers
