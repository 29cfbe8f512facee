// The `processes` executor: separate worker processes, a worker killed inside a job (SIGKILL) or
// ending itself is a failed result for that job while the parent lives on, no child is left.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <set>
#include <thread>

#include "romopt/exec/executor.h"
#include "romopt/plugin/registry.h"

namespace {

using nlohmann::json;
using romopt::exec::Executor;

std::shared_ptr<Executor> processes(int workers) {
  return romopt::plugin::Registry::global().create<Executor>("processes", {{"workers", workers}});
}

std::vector<json> range(int n) {
  std::vector<json> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

void expect_no_children() {
  errno = 0;
  EXPECT_EQ(waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
}

TEST(ProcessesExecutor, AKilledWorkerIsAFailedResultAndTheParentLivesOn) {
  for (int workers : {1, 2}) {
    auto e = processes(workers);
    const pid_t parent = getpid();
    const auto r = e->map(range(6), [parent](const json& in) -> json {
      const int i = in.get<int>();
      if (getpid() == parent) throw std::runtime_error("ran in the parent");
      if (i == 2) raise(SIGKILL);
      if (i == 4) _exit(3);
      return i * 10;
    });
    ASSERT_EQ(r.size(), 6u);
    for (int i = 0; i < 6; ++i) {
      if (i == 2) {
        EXPECT_FALSE(r[i].ok);
        EXPECT_NE(r[i].error.find("killed by signal 9"), std::string::npos) << r[i].error;
      } else if (i == 4) {
        EXPECT_FALSE(r[i].ok);
        EXPECT_NE(r[i].error.find("exited with code 3"), std::string::npos) << r[i].error;
      } else {
        ASSERT_TRUE(r[i].ok) << "workers " << workers << " job " << i << ": " << r[i].error;
        EXPECT_EQ(r[i].output, i * 10);
      }
    }
    expect_no_children();
    const auto again = e->map(range(3), [](const json& in) { return in; });  // still usable
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(again[i].ok && again[i].output == i);
    expect_no_children();
  }
}

TEST(ProcessesExecutor, JobsRunSideBySideInSeparateProcesses) {
  auto e = processes(2);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = e->map(range(4), [](const json&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    return json(getpid());
  });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::set<int> pids;
  for (const auto& x : r) {
    ASSERT_TRUE(x.ok) << x.error;
    pids.insert(x.output.get<int>());
  }
  EXPECT_EQ(pids.size(), 2u);
  EXPECT_EQ(pids.count(getpid()), 0u);
  EXPECT_LT(s, 1.1);  // 2 × 300 ms, not 4 × 300 ms
  expect_no_children();
}

TEST(ProcessesExecutor, DefaultIsOneWorkerPerCore) {
  auto e = romopt::plugin::Registry::global().create<Executor>("processes");
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(e->workers(), CPU_COUNT(&set));
}

}  // namespace
