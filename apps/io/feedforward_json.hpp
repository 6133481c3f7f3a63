#pragma once
// The feedforward controller's model file (JSON): format version, input form, sizes, the flat
// MLP weights (nn::MlpLayout: V, Vb, W, Wb, then D, each column-major) and the scaling. Numbers
// are written in the shortest form that reads back exactly (a round trip is bit-exact).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "anpc/control/neural_feedforward.hpp"

namespace anpc::io {

inline constexpr int kFeedforwardFormatVersion = 1;

[[nodiscard]] nlohmann::json feedforward_to_json(const control::FeedforwardModel& model);

/// Checks every field; throws InputError naming `file` and the field.
[[nodiscard]] control::FeedforwardModel feedforward_from_json(const nlohmann::json& j,
                                                              const std::string& file);

/// Writes the model file atomically.
void save_feedforward(const std::filesystem::path& path, const control::FeedforwardModel& model);
/// Reads and checks a model file; throws InputError.
[[nodiscard]] control::FeedforwardModel load_feedforward(const std::string& path);

}  // namespace anpc::io
