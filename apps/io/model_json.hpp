#pragma once
// The identifier's model file (JSON): format version, form, sizes, alpha and beta, the flat
// weights (laid out as nn::ElmanLayout: VH, VC, Vb, W, Wb, then D, each column-major), the
// scaling and how the model was trained. Numbers are written in the shortest form that reads
// back exactly, so a save-load round trip is bit-exact.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "anpc/ident/model.hpp"

namespace anpc::io {

inline constexpr int kModelFormatVersion = 1;

[[nodiscard]] nlohmann::json model_to_json(const ident::IdentifierModel& model);

/// Checks everything: a missing field, a wrong type or size, a non-finite number, a context gain
/// outside (0, 1), a non-positive scale or another format version throws InputError naming
/// `file` and the field.
[[nodiscard]] ident::IdentifierModel model_from_json(const nlohmann::json& j,
                                                     const std::string& file);

/// Writes the model file atomically.
void save_model(const std::filesystem::path& path, const ident::IdentifierModel& model);
/// Reads and checks a model file; throws InputError.
[[nodiscard]] ident::IdentifierModel load_model(const std::string& path);

}  // namespace anpc::io
