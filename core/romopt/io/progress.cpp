#include "romopt/io/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace romopt::io {

Progress::Progress(std::string label, long total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), tty_(isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()) {}

std::string Progress::format_duration(double s) {
  char buf[32];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.1fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), (int(s) % 3600) / 60);
  return buf;
}

void Progress::update(long done, const std::string& detail) {
  if (quiet_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // (appends rather than "lit" + str: gcc 12 gives a bogus -Wrestrict on the latter, PR105329)
  std::string line;
  line.append("[").append(label_).append(" ").append(std::to_string(done));
  if (total_ > 0) line.append("/").append(std::to_string(total_));
  line.append("]");
  if (!detail.empty()) line.append(" ").append(detail);
  line.append(" | elapsed ").append(format_duration(elapsed));
  if (total_ > 0 && done > 0)
    line.append(" | ETA ").append(format_duration(elapsed / double(done) * double(total_ - done)));
  if (tty_) std::fprintf(stderr, "\r\033[K%s", line.c_str());
  else std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
}

void Progress::keep() {
  if (!quiet_ && tty_) std::fprintf(stderr, "\n");
}

void Progress::finish(const std::string& detail) {
  if (quiet_) return;
  if (!detail.empty()) update(total_, detail);
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace romopt::io
