#include "io/feedforward_json.hpp"

#include <stdexcept>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/json_reader.hpp"
#include "io/network_json.hpp"

namespace anpc::io {

using nlohmann::json;

json feedforward_to_json(const control::FeedforwardModel& m) {
  const nn::Mlp& net = m.network;
  return {
      {"format", "anpc-feedforward"},
      {"format_version", kFeedforwardFormatVersion},
      {"inputs", std::string(control::to_string(m.inputs))},
      {"sample_time_s", m.sample_time_s},
      {"sizes", sizes_json(net)},
      {"weights_layout", "V, Vb, W, Wb, D; each column-major"},
      {"weights", to_vector(net.parameters())},
      {"scaling", scaling_json(m.scaling)},
  };
}

control::FeedforwardModel feedforward_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw input_error(file, "", "expected a JSON object (a feedforward model)");
  const JsonReader r(j, file);
  check_format(r, "anpc-feedforward", kFeedforwardFormatVersion);
  control::FeedforwardModel m;
  const std::string inputs = r.string("inputs");
  if (inputs == control::to_string(control::FeedforwardInputs::Increment)) {
    m.inputs = control::FeedforwardInputs::Increment;
  } else if (inputs == control::to_string(control::FeedforwardInputs::Paper)) {
    m.inputs = control::FeedforwardInputs::Paper;
  } else {
    throw r.error("inputs", "expected 'increment' or 'paper', got '" + inputs + "'");
  }
  m.sample_time_s = r.number("sample_time_s");
  if (!(m.sample_time_s > 0.0)) throw r.error("sample_time_s", "expected a number > 0");

  const JsonReader sizes = r.child("sizes");
  const auto topology = read_topology<nn::MlpTopology>(sizes);
  if (topology.inputs != control::kFeedforwardInputs) {
    throw sizes.error("inputs", "expected " + std::to_string(control::kFeedforwardInputs));
  }
  if (topology.outputs != 2) throw sizes.error("outputs", "expected 2 (tau_ref_R, tau_ref_L)");
  const nn::MlpLayout layout(topology);
  check_parameter_count(sizes, topology, layout.size);
  m.network = nn::Mlp(topology);
  m.network.set_parameters(r.numbers("weights", layout.size));

  const JsonReader scaling = r.child("scaling");
  read_scaling(scaling, topology.inputs, 2, m.scaling);
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    throw input_error(file, "", e.what());
  }
  return m;
}

void save_feedforward(const std::filesystem::path& path, const control::FeedforwardModel& model) {
  write_file_atomically(path, feedforward_to_json(model).dump(2) + "\n");
}

control::FeedforwardModel load_feedforward(const std::string& path) {
  return feedforward_from_json(read_json_file(path), path);
}

}  // namespace anpc::io
