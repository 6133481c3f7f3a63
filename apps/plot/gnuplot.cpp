#include "plot/gnuplot.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "io/error.hpp"

namespace anpc::plot {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void append_number(std::string& s, double v) {
  if (!std::isfinite(v)) {
    s += "NaN";
    return;
  }
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  s.append(buffer, r.ptr);
}

std::string script(const Figure& f, const std::string& terminal, const std::string& output) {
  std::string s;
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    s += "$d" + std::to_string(i) + " << EOD\n";
    const Series& series = f.series[i];
    for (std::size_t k = 0; k < series.x.size() && k < series.y.size(); ++k) {
      append_number(s, series.x[k]);
      s += ' ';
      append_number(s, series.y[k]);
      s += '\n';
    }
    s += "EOD\n";
  }
  s += terminal + "\nset output " + quoted(output) + "\n";
  s += "set title " + quoted(f.title) + "\nset xlabel " + quoted(f.x_label) + "\nset ylabel " +
       quoted(f.y_label) + "\n";
  s += "set grid\nset key outside right top box\nset border lw 1.2\n";
  if (f.equal_axes) s += "set size ratio -1\n";
  s += "plot ";
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    const Series& series = f.series[i];
    if (i) s += ", ";
    s += "$d" + std::to_string(i) + " using 1:2 with " + series.style + " lw 2";
    if (!series.dash.empty()) s += " dt " + series.dash;
    s += " title " + quoted(series.title);
  }
  s += "\nunset output\n";
  return s;
}

void run_gnuplot(const std::string& text, const std::string& what) {
  FILE* pipe = ::popen("gnuplot 2>/dev/null", "w");
  if (pipe == nullptr) throw io::InputError("cannot start gnuplot for " + what);
  std::fwrite(text.data(), 1, text.size(), pipe);
  const int status = ::pclose(pipe);
  if (status != 0) {
    throw io::InputError("gnuplot failed drawing " + what +
                         " (is gnuplot with the svg and pngcairo terminals installed?)");
  }
}

}  // namespace

bool gnuplot_available() {
  return std::system("gnuplot -e 'set terminal pngcairo; set terminal svg' >/dev/null 2>&1") == 0;
}

void render(const Figure& figure, const std::filesystem::path& dir) {
  const std::string tag = ".tmp" + std::to_string(::getpid());
  for (const auto& [extension, terminal] :
       {std::pair<std::string, std::string>{
            "svg",
            "set terminal svg size 900,600 dynamic enhanced font 'Sans,12' background rgb 'white'"},
        std::pair<std::string, std::string>{"png",
                                            "set terminal pngcairo size 1200,800 enhanced font "
                                            "'Sans,13' background rgb 'white'"}}) {
    const auto final_path = dir / (figure.name + "." + extension);
    const auto tmp = dir / ("." + figure.name + tag + "." + extension);
    run_gnuplot(script(figure, terminal, tmp.string()), final_path.string());
    std::error_code ec;
    std::filesystem::rename(tmp, final_path, ec);
    if (ec) {
      std::filesystem::remove(tmp, ec);
      throw io::InputError("cannot write " + final_path.string());
    }
  }
}

}  // namespace anpc::plot
