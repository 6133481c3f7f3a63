#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace anpc::cli {
/// `anpc simulate`: the plant open loop under a PRBS or a torque file.
/// Registers the subcommand; the returned function runs it.
std::function<void(const std::vector<std::string>&)> add_simulate(CLI::App& app);
}  // namespace anpc::cli
