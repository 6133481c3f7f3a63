#include "io/table.hpp"

#include <charconv>
#include <cmath>
#include <fstream>

#include "io/error.hpp"

namespace anpc::io {

namespace {
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}
}  // namespace

Table Table::read(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw input_error(path.string(), "", "cannot read the file");
  Table t;
  t.file_ = path.string();
  std::string line;
  if (!std::getline(in, line)) throw input_error(t.file_, "", "expected a header line");
  const auto header = split(line);
  for (std::size_t i = 0; i < header.size(); ++i) t.index_[header[i]] = i;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    auto fields = split(line);
    if (fields.size() != header.size()) {
      throw input_error(t.file_, "",
                        "line " + std::to_string(number) + ": expected " +
                            std::to_string(header.size()) + " fields, got " +
                            std::to_string(fields.size()));
    }
    t.rows_.push_back(std::move(fields));
  }
  return t;
}

std::size_t Table::column_index(const std::string& column) const {
  const auto it = index_.find(column);
  if (it == index_.end()) throw input_error(file_, "", "missing column '" + column + "'");
  return it->second;
}

std::vector<double> Table::numbers(const std::string& column) const {
  const std::size_t c = column_index(column);
  std::vector<double> out;
  out.reserve(rows_.size());
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    const std::string& f = rows_[r][c];
    double v = 0.0;
    const auto result = std::from_chars(f.data(), f.data() + f.size(), v);
    if (result.ec != std::errc() || result.ptr != f.data() + f.size()) {
      throw input_error(file_, "",
                        "line " + std::to_string(r + 2) + ", column '" + column +
                            "': expected a number, got '" + f + "'");
    }
    out.push_back(v);
  }
  return out;
}

std::vector<std::string> Table::text(const std::string& column) const {
  const std::size_t c = column_index(column);
  std::vector<std::string> out;
  out.reserve(rows_.size());
  for (const auto& row : rows_) out.push_back(row[c]);
  return out;
}

}  // namespace anpc::io
