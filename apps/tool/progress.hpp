#pragma once
// A terminal progress bar for long commands: on a TTY one line redrawn in place with a bar, the
// phase, the epoch and the loss; without a TTY (a log, a pipe) plain lines now and then.

#include <chrono>
#include <iosfwd>
#include <string>

namespace anpc::tool {

class ProgressBar {
 public:
  /// Draws on `out`; `tty` says whether it is a terminal (see stderr_is_tty()).
  ProgressBar(std::ostream& out, bool tty);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Progress of `phase`: `done` of `total` steps, with a short `detail` (e.g. the loss).
  void update(const std::string& phase, int done, int total, const std::string& detail);
  /// Ends the line on a TTY.
  void finish();

 private:
  std::ostream& out_;
  bool tty_;
  bool open_line_ = false;
  std::string phase_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point last_draw_{};
};

[[nodiscard]] bool stderr_is_tty();

}  // namespace anpc::tool
