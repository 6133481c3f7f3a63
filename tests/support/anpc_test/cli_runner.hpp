#pragma once
// Runs the real `anpc` binary as a user would, capturing its exit code, stdout and stderr.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace anpc_test {

struct CliResult {
  int exit_code = -1;
  bool signaled = false;  ///< killed by a signal (a crash)
  std::string out, err;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A JSON file the CLI wrote, parsed.
/// A CSV file of numbers: its header and its rows by column name.
struct Table {
  std::vector<std::string> header;
  std::vector<std::map<std::string, double>> rows;
};

inline Table read_csv(const std::filesystem::path& p) {
  std::istringstream in(anpc_test::read_text(p));
  Table t;
  std::string line, cell;
  std::getline(in, line);
  std::istringstream h(line);
  while (std::getline(h, cell, ',')) t.header.push_back(cell);
  while (std::getline(in, line)) {
    std::istringstream r(line);
    std::map<std::string, double> row;
    for (const auto& name : t.header) {
      std::getline(r, cell, ',');
      row[name] = std::stod(cell);
    }
    t.rows.push_back(row);
  }
  return t;
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
  return nlohmann::json::parse(read_text(p));
}

/// A fresh empty folder under the system temp dir, removed at destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("anpc_test_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const {
    return path_ / name;
  }
  void write(const std::string& name, const std::string& content) const {
    std::ofstream(path_ / name) << content;
  }

 private:
  std::filesystem::path path_;
};

/// Runs `PROGRAM ARGS` (ARGS already shell-quoted as needed) from the folder `from` (by default
/// the source directory).
inline CliResult run_program(const std::string& program, const std::string& args,
                             const TempDir& scratch, const std::string& from = ANPC_SOURCE_DIR) {
  const auto out = scratch / ".stdout";
  const auto err = scratch / ".stderr";
  const std::string command = "cd '" + from + "' && '" + program + "' " + args + " >'" +
                              out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliResult r;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  // A shell reports a child killed by a signal as 128 + signal.
  r.signaled = WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) > 128);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

/// Runs `anpc ARGS` (ARGS already shell-quoted as needed) from the source directory.
inline CliResult run_cli(const std::string& args, const TempDir& scratch) {
  return run_program(ANPC_CLI, args, scratch);
}

/// A trajectory.csv without its wall-clock column (compute_us), line by line: what two runs of
/// the same scenario share bit for bit.
inline std::vector<std::string> trajectory_without_timing(const std::filesystem::path& p) {
  std::istringstream in(read_text(p));
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line.substr(0, line.rfind(',')));
  return lines;
}

}  // namespace anpc_test
