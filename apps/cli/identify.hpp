#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace anpc::cli {
/// `anpc identify`: learns the posture identifier from excitation data; writes model.json,
/// identification.csv and metrics.json. Registers the subcommand; the returned function runs it.
std::function<void(const std::vector<std::string>&)> add_identify(CLI::App& app);
}  // namespace anpc::cli
