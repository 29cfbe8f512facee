#include "ipopt_timing.h"

#include <sys/resource.h>

#include <coin/IpUtils.hpp>
#include <ctime>

namespace romopt::plugins::ipopt {
namespace {
// Measuring is the default, so a solve that never opened a scope gets Ipopt's own behaviour.
thread_local bool t_measure = true;

double seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

double monotonic_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Ipopt's own definitions (IpUtils.cpp, 3.11): user and system time of the process.
double usage_seconds(bool user) {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return seconds(user ? u.ru_utime : u.ru_stime);
}
}  // namespace

bool needs_ipopt_times(const nlohmann::json& options) {
  if (!options.is_object()) return false;
  if (options.contains("max_cpu_time") || options.contains("output_file")) return true;
  if (options.value("print_timing_statistics", std::string("no")) == "yes") return true;
  const auto level = options.find("print_level");
  return level != options.end() && level->is_number_integer() && level->get<int>() > 0;
}

IpoptTimesScope::IpoptTimesScope(bool measure) : previous_(t_measure) { t_measure = measure; }
IpoptTimesScope::~IpoptTimesScope() { t_measure = previous_; }

}  // namespace romopt::plugins::ipopt

// Exported although the plugin hides its symbols: libipopt must bind to these.
#pragma GCC visibility push(default)
namespace Ipopt {
Number CpuTime() {
  using namespace romopt::plugins::ipopt;
  return t_measure ? usage_seconds(true) : monotonic_seconds();
}
Number SysTime() {
  using namespace romopt::plugins::ipopt;
  return t_measure ? usage_seconds(false) : 0.0;
}
}  // namespace Ipopt
#pragma GCC visibility pop
