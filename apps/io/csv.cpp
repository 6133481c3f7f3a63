#include "io/csv.hpp"

#include <csv.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <random>

#include "io/error.hpp"
#include "io/number_text.hpp"

namespace anpc::io {

namespace {

// What libcsv's callbacks fill while a file is parsed: the header's names, then the wanted
// columns as doubles. The first error stops the filling; the reader throws it after the parse.
struct ColumnReader {
  ColumnReader(const std::string& file, const char* documented, std::vector<std::string> names,
               unsigned required_columns)
      : path(file),
        layout(documented),
        wanted(std::move(names)),
        required(required_columns),
        columns(wanted.size()) {}

  const std::string& path;
  const char* layout;  // the documented columns, for messages ("t,x,y[,theta]")
  std::vector<std::string> wanted;
  unsigned required;

  std::size_t line = 0;  // the line being parsed, from 1
  std::size_t records = 0;
  std::size_t field = 0;  // the field of the record being parsed
  std::vector<std::string> header;
  std::vector<int> wanted_at;  // for each of the header's fields, its wanted column or -1
  std::vector<bool> present;
  std::vector<std::vector<double>> columns;
  std::optional<InputError> error;

  void fail(const std::string& expectation) {
    if (!error) error = input_error(path, "", expectation);
  }

  void on_field(const char* text, std::size_t size) {
    if (error) return;
    const std::size_t f = field++;
    if (records == 0) {
      header.emplace_back(text, size);
      return;
    }
    if (f >= header.size()) {
      fail("line " + std::to_string(line) + ": expected " + std::to_string(header.size()) +
           " fields as in the header, got more");
      return;
    }
    const int c = wanted_at[f];
    if (c < 0) return;
    double value = 0.0;
    const auto [end, ec] = std::from_chars(text, text + size, value);
    if (ec != std::errc() || end != text + size || !std::isfinite(value)) {
      fail("line " + std::to_string(line) + ", column '" + wanted[static_cast<std::size_t>(c)] +
           "': expected a finite number, got '" + std::string(text, size) + "'");
      return;
    }
    columns[static_cast<std::size_t>(c)].push_back(value);
  }

  void on_record_end() {
    if (error) return;
    if (records == 0) {
      resolve_header();
    } else if (field < header.size()) {
      fail("line " + std::to_string(line) + ": expected " + std::to_string(header.size()) +
           " fields as in the header, got " + std::to_string(field));
    }
    ++records;
    field = 0;
  }

  void resolve_header() {
    wanted_at.assign(header.size(), -1);
    present.assign(wanted.size(), false);
    for (std::size_t f = 0; f < header.size(); ++f) {
      for (std::size_t c = 0; c < wanted.size(); ++c) {
        if (header[f] != wanted[c]) continue;
        if (present[c]) {
          fail("column '" + wanted[c] + "' named twice in the header");
          return;
        }
        present[c] = true;
        wanted_at[f] = static_cast<int>(c);
      }
    }
    for (std::size_t c = 0; c < required; ++c) {
      if (!present[c]) {
        fail("missing column '" + wanted[c] + "' in the header (expected " + layout +
             " as documented)");
        return;
      }
    }
  }
};

extern "C" void on_csv_field(void* text, std::size_t size, void* reader) {
  static_cast<ColumnReader*>(reader)->on_field(static_cast<const char*>(text), size);
}

extern "C" void on_csv_record(int /*terminator*/, void* reader) {
  static_cast<ColumnReader*>(reader)->on_record_end();
}

// Reads the named columns of a CSV file (RFC 4180, through libcsv) as doubles; the first
// `required` of them must be in the header, the others are optional (`present` says which were)
// and any other column is ignored. Blank lines are skipped; spaces and tabs around a field are
// trimmed. `layout` names the documented columns for the messages.
std::vector<std::vector<double>> read_columns(const std::string& path, const char* layout,
                                              std::vector<std::string> names, unsigned required,
                                              std::vector<bool>& present) {
  if (!std::filesystem::is_regular_file(path)) throw input_error(path, "", "cannot read the file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw input_error(path, "", "cannot read the file");
  ColumnReader reader(path, layout, std::move(names), required);
  csv_parser parser;
  if (csv_init(&parser, CSV_STRICT | CSV_STRICT_FINI) != 0) {
    throw input_error(path, "", "cannot start the CSV parser");
  }
  // Fed a line at a time, so that a message can name the line it is on.
  std::string text;
  bool parsed = true;
  while (parsed && !reader.error && std::getline(in, text)) {
    ++reader.line;
    text += '\n';
    parsed = csv_parse(&parser, text.data(), text.size(), on_csv_field, on_csv_record, &reader) ==
             text.size();
  }
  if (parsed && !reader.error) {
    parsed = csv_fini(&parser, on_csv_field, on_csv_record, &reader) == 0;
  }
  const std::string parse_error = parsed ? "" : csv_strerror(csv_error(&parser));
  csv_free(&parser);
  if (!parsed) {
    throw input_error(
        path, "",
        "line " + std::to_string(reader.line) + ": not a valid CSV file (" + parse_error + ")");
  }
  if (reader.error) throw *reader.error;
  if (reader.records == 0) {
    throw input_error(
        path, "",
        std::string("expected a header naming the columns (") + layout + "), got an empty file");
  }
  present = reader.present;
  return std::move(reader.columns);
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
                            number_text(t[i]) + " after " + number_text(t[i - 1]));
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
  auto c = read_columns(path, "t,tau_r,tau_l", {"t", "tau_r", "tau_l"}, 3, present);
  require_rows(path, c[0], 1, "t,tau_r,tau_l");
  TorqueSchedule s;
  s.t_s = c[0];
  for (std::size_t i = 0; i < c[0].size(); ++i) s.torque.emplace_back(c[1][i], c[2][i]);
  return s;
}

trajectory::Sampled read_trajectory_file(const std::string& path) {
  std::vector<bool> present;
  auto c = read_columns(path, "t,x,y[,theta]", {"t", "x", "y", "theta"}, 3, present);
  require_rows(path, c[0], 2, "t,x,y[,theta]");
  return trajectory::Sampled(c[0], c[1], c[2], present[3] ? c[3] : std::vector<double>{},
                             std::filesystem::path(path).stem().string());
}

PoseLog read_log_file(const std::string& path) {
  std::vector<bool> present;
  const char* layout = "t,tau_r,tau_l,x,y,theta[,wheel_speed_r,wheel_speed_l]";
  auto c = read_columns(path, layout,
                        {"t", "tau_r", "tau_l", "x", "y", "theta", "wheel_speed_r", "wheel_speed_l",
                         "x_measured", "y_measured", "theta_measured"},
                        6, present);
  require_rows(path, c[0], 2, layout);
  if (present[6] != present[7]) {
    throw input_error(path, "",
                      "expected both wheel_speed_r and wheel_speed_l, or neither, got one");
  }
  PoseLog log;
  log.t_s = c[0];
  const std::size_t n = log.t_s.size();
  log.sample_time_s = (log.t_s.back() - log.t_s.front()) / static_cast<double>(n - 1);
  for (std::size_t i = 1; i < n; ++i) {
    const double dt = log.t_s[i] - log.t_s[i - 1];
    if (std::abs(dt - log.sample_time_s) > kLogSampleTimeTolerance * log.sample_time_s) {
      throw input_error(path, "",
                        "line " + std::to_string(i + 2) + ": expected rows " +
                            number_text(log.sample_time_s) +
                            " s apart (their mean) within 1 %, got " + number_text(dt) +
                            " s: resample the log to a constant sample time");
    }
  }
  const bool measured = present[8] && present[9] && present[10];
  const auto& x = measured ? c[8] : c[3];
  const auto& y = measured ? c[9] : c[4];
  const auto& theta = measured ? c[10] : c[5];
  for (std::size_t i = 0; i < n; ++i) {
    log.torque.emplace_back(c[1][i], c[2][i]);
    // Continuous: the branch nearest the previous heading.
    const double heading =
        i == 0 ? theta[i] : log.pose.back().z() + wrap_angle(theta[i] - log.pose.back().z());
    log.pose.emplace_back(x[i], y[i], heading);
    if (present[6]) log.wheel_speeds.emplace_back(c[6][i], c[7][i]);
  }
  return log;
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
