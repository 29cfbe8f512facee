#pragma once
// Ipopt 3.11 times every step of its algorithm: each TimedTask's Start and End call Ipopt::CpuTime
// and Ipopt::SysTime, each of them a getrusage system call (about 300 call sites in libipopt).
// Those figures are read only by max_cpu_time and by Ipopt's printed statistics, and under a
// hypervisor the system calls are a large part of a small solve (the general-ROM planner's). The
// plugin defines both functions (ipopt_timing.cpp): libipopt is loaded with the plugin, in its
// dlopen group, whose definitions come before libipopt's own, so Ipopt calls these. Within a
// solve that needs Ipopt's times (below) they measure them as Ipopt does; otherwise they return
// the monotonic clock (a vDSO read, no system call) and 0.
#include <nlohmann/json.hpp>

namespace romopt::plugins::ipopt {

/// Whether a solve with these validated plugin options reads Ipopt's CPU or system times:
/// max_cpu_time set, print_timing_statistics "yes", print_level above 0 or an output_file.
bool needs_ipopt_times(const nlohmann::json& options);

/// For its lifetime, Ipopt::CpuTime and Ipopt::SysTime on this thread measure (`measure`) or
/// return the cheap stand-ins; restores the previous mode.
class IpoptTimesScope {
 public:
  explicit IpoptTimesScope(bool measure);
  ~IpoptTimesScope();
  IpoptTimesScope(const IpoptTimesScope&) = delete;
  IpoptTimesScope& operator=(const IpoptTimesScope&) = delete;

 private:
  bool previous_;
};

}  // namespace romopt::plugins::ipopt
