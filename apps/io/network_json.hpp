#pragma once
// What the two network model files (the identifier's, io/model_json, and the feedforward's,
// io/feedforward_json) share: the format header, the "sizes" object and the "scaling" object.
// Templates, because the Elman network and the MLP (and their scalings) are different types
// with the same fields.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "io/json_reader.hpp"

namespace anpc::io {

/// Checks "format" (the file's kind) and "format_version".
inline void check_format(const JsonReader& r, const std::string& format, std::int64_t version) {
  if (r.string("format") != format) throw r.error("format", "expected '" + format + "'");
  const std::int64_t v = r.integer("format_version", 0);
  if (v != version) {
    throw r.error("format_version",
                  "expected " + std::to_string(version) + ", got " + std::to_string(v));
  }
}

/// The "sizes" object: inputs, hidden, outputs, direct_input_output, parameters.
template <typename Network>
[[nodiscard]] nlohmann::json sizes_json(const Network& net) {
  return {{"inputs", net.inputs()},
          {"hidden", net.hidden()},
          {"outputs", net.outputs()},
          {"direct_input_output", net.topology().direct_input_output},
          {"parameters", net.parameter_count()}};
}

/// The largest size read: the layout's products of sizes then stay far from overflowing.
inline constexpr std::int64_t kMaxNetworkSize = 100000;

/// The topology in "sizes" (each size in [1, kMaxNetworkSize]); the caller checks what its
/// network needs, then check_parameter_count.
template <typename Topology>
[[nodiscard]] Topology read_topology(const JsonReader& sizes) {
  Topology t;
  t.inputs = sizes.integer("inputs", 1, kMaxNetworkSize);
  t.hidden = sizes.integer("hidden", 1, kMaxNetworkSize);
  t.outputs = sizes.integer("outputs", 1, kMaxNetworkSize);
  t.direct_input_output = sizes.boolean("direct_input_output");
  return t;
}

/// "sizes.parameters" must be the layout's count for the topology.
template <typename Topology>
void check_parameter_count(const JsonReader& sizes, const Topology& t, Eigen::Index count) {
  if (sizes.integer("parameters", 1) != count) {
    throw sizes.error("parameters", "expected " + std::to_string(count) + " for a " +
                                        std::to_string(t.inputs) + "-" + std::to_string(t.hidden) +
                                        "-" + std::to_string(t.outputs) + " network");
  }
}

/// The "scaling" object: input_offset, input_scale, output_offset, output_scale.
template <typename Scaling>
[[nodiscard]] nlohmann::json scaling_json(const Scaling& s) {
  return {{"input_offset", to_vector(s.input_offset)},
          {"input_scale", to_vector(s.input_scale)},
          {"output_offset", to_vector(s.output_offset)},
          {"output_scale", to_vector(s.output_scale)}};
}

/// Reads "scaling" for `inputs` inputs and `outputs` outputs; the scales must be > 0.
template <typename Scaling>
void read_scaling(const JsonReader& scaling, Eigen::Index inputs, Eigen::Index outputs,
                  Scaling& s) {
  s.input_offset = scaling.numbers("input_offset", inputs);
  s.input_scale = scaling.positive_numbers("input_scale", inputs);
  s.output_offset = scaling.numbers("output_offset", outputs);
  s.output_scale = scaling.positive_numbers("output_scale", outputs);
}

}  // namespace anpc::io
