#pragma once
// Progress of long work on a terminal: "[iter 12/300] cost 1.234 | failures 0 | 3.1 s/it | ETA 15m".
// On a TTY the line is redrawn in place; otherwise one line per update (for logs and CI).
#include <chrono>
#include <string>

namespace romopt::io {

class Progress {
 public:
  /// `total` 0 means unknown (no ETA). `label` prefixes every line.
  Progress(std::string label, long total, bool quiet = false);
  /// Reports that `done` units are complete; `detail` is appended (e.g. "cost 1.23").
  void update(long done, const std::string& detail = "");
  /// Keeps the last update's line on screen (on a terminal, the next update starts a new line).
  void keep();
  /// Ends the line.
  void finish(const std::string& detail = "");

  static std::string format_duration(double seconds);

 private:
  std::string label_;
  long total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace romopt::io
