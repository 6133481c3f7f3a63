#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace anpc::cli {
/// `anpc compare`: every controller on each scenario; writes compare.csv and compare.md.
std::function<void(const std::vector<std::string>&)> add_compare(CLI::App& app);
}  // namespace anpc::cli
