#pragma once

namespace anpc::cli {
/// Runs the `anpc` command line; returns the process exit code (0 ok, 2 bad input, 3 a run lost
/// the robot, 1 failure).
int run(int argc, char** argv);
}  // namespace anpc::cli
