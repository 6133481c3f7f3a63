#include "io/csv.hpp"

// fast-cpp-csv-parser reads in this thread: otherwise it starts a thread per block of a file,
// for files of a few kilobytes. It trips GCC's string-operation warnings inside its own code
// (a warning clang does not have).
#define CSV_IO_NO_THREAD
#pragma GCC diagnostic push
#if !defined(__clang__)
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#endif
#include <libfccp/csv.h>
#pragma GCC diagnostic pop
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <random>

#include "io/error.hpp"

namespace anpc::io {

namespace {

// Reads the named columns of a CSV file as doubles; the first `required` of them must exist.
template <unsigned N, typename... Names>
std::vector<std::vector<double>> read_columns(const std::string& path, unsigned required,
                                              std::vector<bool>& present, Names... names) {
  if (!std::filesystem::is_regular_file(path)) throw input_error(path, "", "cannot read the file");
  std::vector<std::vector<double>> columns(N);
  try {
    ::io::CSVReader<N, ::io::trim_chars<' ', '\t'>, ::io::no_quote_escape<','>,
                    ::io::throw_on_overflow, ::io::no_comment>
        reader(path);
    reader.read_header(::io::ignore_missing_column | ::io::ignore_extra_column, names...);
    const char* column_names[] = {names...};
    present.assign(N, false);
    for (unsigned c = 0; c < N; ++c) {
      present[c] = reader.has_column(column_names[c]);
      if (c < required && !present[c]) {
        throw input_error(path, "",
                          std::string("missing column '") + column_names[c] +
                              "' in the header (expected t,... as documented)");
      }
    }
    // Read every field as text and convert it ourselves, so that NaN and infinities are caught
    // with the line they are on.
    std::array<char*, N> fields{};
    auto read_row = [&](auto&... f) { return reader.read_row(f...); };
    while (std::apply(read_row, fields)) {
      for (unsigned c = 0; c < N; ++c) {
        if (!present[c]) continue;
        const char* text = fields[c];
        double value = 0.0;
        const char* end = text + std::char_traits<char>::length(text);
        const auto [ptr, ec] = std::from_chars(text, end, value);
        if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
          throw input_error(path, "",
                            "line " + std::to_string(reader.get_file_line()) + ", column '" +
                                column_names[c] + "': expected a finite number, got '" + text +
                                "'");
        }
        columns[c].push_back(value);
      }
    }
  } catch (const ::io::error::base& e) {
    throw input_error(path, "", std::string("not a valid CSV file: ") + e.what());
  }
  return columns;
}

// At least `rows` data rows, with strictly increasing times. `columns` names them for the
// message ("t,x,y[,theta]").
void require_rows(const std::string& path, const std::vector<double>& t, std::size_t rows,
                  const char* columns) {
  if (t.size() < rows) {
    throw input_error(path, "",
                      "expected at least " +
                          std::string(rows == 1 ? "one data row" : "two data rows") + " of " +
                          columns + " after the header, got " + std::to_string(t.size()));
  }
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      throw input_error(path, "",
                        "line " + std::to_string(i + 2) + ": expected strictly increasing t, got " +
                            std::to_string(t[i]) + " after " + std::to_string(t[i - 1]));
    }
  }
}

}  // namespace

Torques TorqueSchedule::at(double t) const {
  const auto it = std::upper_bound(t_s.begin(), t_s.end(), t + 1e-12);
  const std::size_t i = it == t_s.begin() ? 0 : static_cast<std::size_t>(it - t_s.begin()) - 1;
  return torque[i];
}

TorqueSchedule read_torque_file(const std::string& path) {
  std::vector<bool> present;
  auto c = read_columns<3>(path, 3, present, "t", "tau_r", "tau_l");
  require_rows(path, c[0], 1, "t,tau_r,tau_l");
  TorqueSchedule s;
  s.t_s = c[0];
  for (std::size_t i = 0; i < c[0].size(); ++i) s.torque.emplace_back(c[1][i], c[2][i]);
  return s;
}

trajectory::Sampled read_trajectory_file(const std::string& path) {
  std::vector<bool> present;
  auto c = read_columns<4>(path, 3, present, "t", "x", "y", "theta");
  require_rows(path, c[0], 2, "t,x,y[,theta]");
  return trajectory::Sampled(c[0], c[1], c[2], present[3] ? c[3] : std::vector<double>{},
                             std::filesystem::path(path).stem().string());
}

void make_output_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw input_error(dir.string(), "", "cannot create the output folder: " + ec.message());
  }
}

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  std::random_device rd;
  std::string tmp_name = ".";
  tmp_name += path.filename().string();
  tmp_name += ".tmp";
  tmp_name += std::to_string(::getpid());
  tmp_name += '_';
  tmp_name += std::to_string(rd());
  const auto tmp = path.parent_path() / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw input_error(path.string(), "", "cannot write the file");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw input_error(path.string(), "", "cannot write the file");
  }
}

std::vector<std::string> pose_columns(const std::string& prefix) {
  return {prefix + "_x", prefix + "_y", prefix + "_theta"};
}

CsvText::CsvText(const std::vector<std::string>& columns) : columns_(columns.size()) {
  for (std::size_t i = 0; i < columns.size(); ++i) text_ += (i ? "," : "") + columns[i];
  text_ += '\n';
}

CsvText& CsvText::row(std::initializer_list<double> values) {
  return row(std::vector<double>(values));
}

CsvText& CsvText::row(const std::vector<double>& values) { return row({}, values); }

CsvText& CsvText::row(const std::vector<std::string>& text, const std::vector<double>& values) {
  if (text.size() + values.size() != columns_) {
    throw std::logic_error("CSV row has the wrong number of values");
  }
  bool first = true;
  auto separate = [&] {
    if (!first) text_ += ',';
    first = false;
  };
  for (const auto& t : text) {
    separate();
    text_ += t;
  }
  char buffer[32];
  for (double v : values) {
    separate();
    // The shortest text that reads back to the same double.
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    text_.append(buffer, r.ptr);
  }
  text_ += '\n';
  return *this;
}

}  // namespace anpc::io
