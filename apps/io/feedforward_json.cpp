#include "io/feedforward_json.hpp"

#include <stdexcept>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/json_reader.hpp"

namespace anpc::io {

using nlohmann::json;

json feedforward_to_json(const control::FeedforwardModel& m) {
  const nn::Mlp& net = m.network;
  return {
      {"format", "anpc-feedforward"},
      {"format_version", kFeedforwardFormatVersion},
      {"inputs", std::string(control::to_string(m.inputs))},
      {"sample_time_s", m.sample_time_s},
      {"sizes",
       {{"inputs", net.inputs()},
        {"hidden", net.hidden()},
        {"outputs", net.outputs()},
        {"direct_input_output", net.topology().direct_input_output},
        {"parameters", net.parameter_count()}}},
      {"weights_layout", "V, Vb, W, Wb, D; each column-major"},
      {"weights", to_vector(net.parameters())},
      {"scaling",
       {{"input_offset", to_vector(m.scaling.input_offset)},
        {"input_scale", to_vector(m.scaling.input_scale)},
        {"output_offset", to_vector(m.scaling.output_offset)},
        {"output_scale", to_vector(m.scaling.output_scale)}}},
  };
}

control::FeedforwardModel feedforward_from_json(const json& j, const std::string& file) {
  if (!j.is_object()) throw input_error(file, "", "expected a JSON object (a feedforward model)");
  const JsonReader r(j, file);
  if (r.string("format") != "anpc-feedforward") {
    throw r.error("format", "expected 'anpc-feedforward'");
  }
  const std::int64_t version = r.integer("format_version", 0);
  if (version != kFeedforwardFormatVersion) {
    throw r.error("format_version", "expected " + std::to_string(kFeedforwardFormatVersion) +
                                        ", got " + std::to_string(version));
  }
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
  nn::MlpTopology topology;
  topology.inputs = sizes.integer("inputs", 1);
  topology.hidden = sizes.integer("hidden", 1);
  topology.outputs = sizes.integer("outputs", 1);
  topology.direct_input_output = sizes.boolean("direct_input_output");
  if (topology.inputs != control::kFeedforwardInputs) {
    throw sizes.error("inputs", "expected " + std::to_string(control::kFeedforwardInputs));
  }
  if (topology.outputs != 2) throw sizes.error("outputs", "expected 2 (tau_ref_R, tau_ref_L)");
  const nn::MlpLayout layout(topology);
  if (sizes.integer("parameters", 1) != layout.size) {
    throw sizes.error("parameters", "expected " + std::to_string(layout.size) + " for an " +
                                        std::to_string(topology.inputs) + "-" +
                                        std::to_string(topology.hidden) + "-" +
                                        std::to_string(topology.outputs) + " network");
  }
  m.network = nn::Mlp(topology);
  m.network.set_parameters(r.numbers("weights", layout.size));

  const JsonReader scaling = r.child("scaling");
  m.scaling.input_offset = scaling.numbers("input_offset", topology.inputs);
  m.scaling.input_scale = scaling.positive_numbers("input_scale", topology.inputs);
  m.scaling.output_offset = scaling.numbers("output_offset", 2);
  m.scaling.output_scale = scaling.positive_numbers("output_scale", 2);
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
