#include "io/model_json.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/json_reader.hpp"
#include "io/network_json.hpp"

namespace anpc::io {

using nlohmann::json;
using Reader = JsonReader;

json model_to_json(const ident::IdentifierModel& m) {
  const nn::ElmanNetwork& net = m.network;
  const ident::TrainingRecord& t = m.training;
  return {
      {"format", "anpc-identifier"},
      {"format_version", kModelFormatVersion},
      {"form", std::string(ident::to_string(m.form))},
      {"coordinates", std::string(ident::to_string(m.coordinates))},
      {"sample_time_s", m.sample_time_s},
      {"torque_history", m.torque_history},
      {"sizes", sizes_json(net)},
      {"alpha", to_vector(net.alpha())},
      {"beta", to_vector(net.beta())},
      {"weights_layout", "VH, VC, Vb, W, Wb, D; each column-major"},
      {"weights", to_vector(net.parameters())},
      {"scaling", scaling_json(m.scaling)},
      {"training",
       {{"optimizer", t.optimizer},
        {"seed", t.seed},
        {"training_samples", t.training_samples},
        {"validation_samples", t.validation_samples},
        {"series_parallel_epochs", t.series_parallel_epochs},
        {"parallel_epochs", t.parallel_epochs},
        {"series_parallel_loss", t.series_parallel_loss},
        {"parallel_loss", t.parallel_loss},
        {"validation_loss", t.validation_loss},
        {"training_seconds", t.training_seconds}}},
  };
}

ident::IdentifierModel model_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw input_error(file, "", "expected a JSON object (an identifier model)");
  const Reader r(j, file);
  check_format(r, "anpc-identifier", kModelFormatVersion);
  const std::string form_name = r.string("form");
  const auto form = ident::model_form_from_string(form_name);
  if (!form) throw r.error("form", "expected 'paper' or 'increment', got '" + form_name + "'");
  const std::string coordinates_name = r.string("coordinates");
  const auto coordinates = ident::increment_coordinates_from_string(coordinates_name);
  if (!coordinates) {
    throw r.error("coordinates", "expected 'arc' or 'robot_frame', got '" + coordinates_name + "'");
  }
  const double ts = r.number("sample_time_s");
  if (!(ts > 0.0)) throw r.error("sample_time_s", "expected a number > 0");

  // A model file without the key takes one torque back (the increment form's default).
  const int torque_history =
      j.contains("torque_history")
          ? static_cast<int>(r.integer("torque_history", 1, ident::kMaxTorqueHistory))
          : 1;
  const Reader sizes = r.child("sizes");
  const auto topology = read_topology<nn::ElmanTopology>(sizes);
  const Eigen::Index inputs = ident::input_count(*form, torque_history);
  if (topology.inputs != inputs) {
    throw sizes.error("inputs", "expected " + std::to_string(inputs) + " for the " + form_name +
                                    " form with torque_history " + std::to_string(torque_history));
  }
  if (topology.outputs != ident::kOutputs) throw sizes.error("outputs", "expected 3");
  const nn::ElmanLayout layout(topology);
  check_parameter_count(sizes, topology, layout.size);
  const Eigen::VectorXd alpha = r.numbers("alpha", topology.hidden);
  const Eigen::VectorXd beta = r.numbers("beta", topology.hidden);
  for (const char* key : {"alpha", "beta"}) {
    const Eigen::VectorXd& g = std::string(key) == "alpha" ? alpha : beta;
    if ((g.array() <= 0.0).any() || (g.array() >= 1.0).any()) {
      throw r.error(key, "expected every entry in (0, 1) (eq. 12)");
    }
  }
  const Eigen::VectorXd weights = r.numbers("weights", layout.size);

  const Reader scaling = r.child("scaling");
  ident::IdentifierModel m;
  m.form = *form;
  m.coordinates = *coordinates;
  m.sample_time_s = ts;
  m.torque_history = torque_history;
  m.network = nn::ElmanNetwork(topology, alpha, beta);
  m.network.set_parameters(weights);
  read_scaling(scaling, topology.inputs, ident::kOutputs, m.scaling);

  const Reader t = r.child("training");
  constexpr std::int64_t kMaxCount = std::numeric_limits<int>::max();  // the record's ints
  m.training.optimizer = t.string("optimizer");
  m.training.seed = t.unsigned_integer("seed");
  m.training.training_samples = static_cast<int>(t.integer("training_samples", 0, kMaxCount));
  m.training.validation_samples = static_cast<int>(t.integer("validation_samples", 0, kMaxCount));
  m.training.series_parallel_epochs =
      static_cast<int>(t.integer("series_parallel_epochs", 0, kMaxCount));
  m.training.parallel_epochs = static_cast<int>(t.integer("parallel_epochs", 0, kMaxCount));
  m.training.series_parallel_loss = t.number("series_parallel_loss");
  m.training.parallel_loss = t.number("parallel_loss");
  m.training.validation_loss = t.number("validation_loss");
  m.training.training_seconds = t.number("training_seconds");
  return m;
}

void save_model(const std::filesystem::path& path, const ident::IdentifierModel& model) {
  write_file_atomically(path, model_to_json(model).dump(2) + "\n");
}

ident::IdentifierModel load_model(const std::string& path) {
  return model_from_json(read_json_file(path), path);
}

}  // namespace anpc::io
