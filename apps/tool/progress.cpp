#include "tool/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <ostream>

namespace anpc::tool {

bool stderr_is_tty() { return ::isatty(STDERR_FILENO) == 1; }

ProgressBar::ProgressBar(std::ostream& out, bool tty) : out_(out), tty_(tty) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(const std::string& phase, int done, int total, const std::string& detail) {
  total = std::max(total, 1);
  done = std::clamp(done, 0, total);
  const double fraction = static_cast<double>(done) / static_cast<double>(total);
  const bool new_phase = phase != phase_;
  if (new_phase && open_line_) finish();
  phase_ = phase;
  if (tty_) {
    // Redraw at most 20 times a second, and always at the end of a phase.
    const auto now = std::chrono::steady_clock::now();
    if (!new_phase && done < total && now - last_draw_ < std::chrono::milliseconds(50)) return;
    last_draw_ = now;
    constexpr int width = 30;
    const int filled = static_cast<int>(fraction * width + 0.5);
    out_ << "\r" << phase << " [" << std::string(static_cast<std::size_t>(filled), '#')
         << std::string(static_cast<std::size_t>(width - filled), '-') << "] " << done << "/"
         << total << "  " << detail << "\x1b[K" << std::flush;
    open_line_ = true;
    return;
  }
  // Without a terminal: a line at the start of a phase and every tenth of it.
  const int decile = static_cast<int>(fraction * 10.0);
  if (!new_phase && decile == last_decile_) return;
  last_decile_ = decile;
  out_ << phase << ": " << done << "/" << total << "  " << detail << "\n" << std::flush;
}

void ProgressBar::finish() {
  if (open_line_) out_ << "\n" << std::flush;
  open_line_ = false;
  last_decile_ = -1;
}

}  // namespace anpc::tool
