#pragma once
// Reads back the CSV files the commands write (trajectory.csv, identification.csv, sweep.csv):
// a header line, then rows of the same number of comma-separated fields, numbers or plain text.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace anpc::io {

class Table {
 public:
  /// Throws InputError naming the file (and line) when it cannot be read or a row is short.
  static Table read(const std::filesystem::path& path);

  [[nodiscard]] std::size_t rows() const { return rows_.size(); }
  [[nodiscard]] bool has(const std::string& column) const { return index_.count(column) > 0; }
  /// The column as numbers; throws InputError naming the file and column when it is missing or
  /// a field is not a number.
  [[nodiscard]] std::vector<double> numbers(const std::string& column) const;
  [[nodiscard]] std::vector<std::string> text(const std::string& column) const;

 private:
  [[nodiscard]] std::size_t column_index(const std::string& column) const;
  std::string file_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace anpc::io
