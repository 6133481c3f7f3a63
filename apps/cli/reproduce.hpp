#pragma once
// `anpc reproduce --out DIR`: the paper's study of section IV in one command: identification,
// feedforward training, the lemniscate and the square at N = 1 and N = 5 with the disturbance,
// the Q/R sweep; every figure, DIR/results.json and DIR/report.html.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace anpc::cli {

std::function<void(const std::vector<std::string>&)> add_reproduce(CLI::App& app);

}  // namespace anpc::cli
