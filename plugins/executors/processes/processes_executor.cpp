// `processes` executor (the default): fork()ed worker processes, never threads (Ipopt's MUMPS is
// not thread-safe, coin-or/Ipopt issue 733). Each map() forks min(workers, jobs) children from the
// current process — so a job sees exactly the state the caller captured — and hands them jobs one
// at a time over a Unix socket pair per worker (length-prefixed CBOR, doubles bit for bit). A job
// that throws, or a worker that dies (a crash, SIGKILL, an OOM kill), becomes a failed result for
// the job it was running; a new worker is forked for the jobs left. The children end with the
// map() call.
#include <poll.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>

#include "romopt/exec/executor.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace {

using romopt::exec::Job;
using romopt::exec::JobResult;

int cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

bool write_all(int fd, const void* data, std::size_t n) {
  const auto* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool read_all(int fd, void* data, std::size_t n) {
  auto* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (r == 0) return false;  // end of file: the other side closed or died
    p += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

bool send_frame(int fd, const std::vector<std::uint8_t>& bytes) {
  const std::uint64_t n = bytes.size();
  return write_all(fd, &n, sizeof n) && write_all(fd, bytes.data(), bytes.size());
}

bool recv_frame(int fd, std::vector<std::uint8_t>& bytes) {
  std::uint64_t n = 0;
  if (!read_all(fd, &n, sizeof n)) return false;
  bytes.resize(n);
  return read_all(fd, bytes.data(), n);
}

/// The worker's loop: a job per frame until the parent closes the socket.
[[noreturn]] void serve(int fd, const Job& job) {
  std::vector<std::uint8_t> in;
  while (recv_frame(fd, in)) {
    JobResult r;
    try {
      r = romopt::exec::run_job(job, romopt::exec::decode(in));
    } catch (const std::exception& e) {  // a malformed frame (a bug)
      r.ok = false;
      r.error = std::string("worker: cannot decode the job: ") + e.what();
    }
    std::vector<std::uint8_t> out;
    try {
      out = romopt::exec::encode(romopt::exec::result_to_json(r));
    } catch (const std::exception& e) {
      out = romopt::exec::encode(romopt::exec::result_to_json(
          {false, nullptr, std::string("worker: cannot encode the job's output: ") + e.what()}));
    }
    if (!send_frame(fd, out)) break;
  }
  std::fflush(nullptr);
  _exit(0);  // no atexit handlers or static destructors of the parent's copy
}

std::string describe_status(int status) {
  std::string s;
  if (WIFSIGNALED(status)) {
    s = "killed by signal ";
    s += std::to_string(WTERMSIG(status));
    s += " (";
    s += strsignal(WTERMSIG(status));
    s += ")";
  } else if (WIFEXITED(status)) {
    s = "exited with code ";
    s += std::to_string(WEXITSTATUS(status));
  } else {
    s = "ended";
  }
  return s;
}

class ProcessesExecutor final : public romopt::exec::Executor {
 public:
  explicit ProcessesExecutor(int workers) : workers_(workers > 0 ? workers : cores()) {}
  int workers() const override { return workers_; }

  std::vector<JobResult> map(const std::vector<nlohmann::json>& inputs, const Job& job) override {
    const std::size_t n = inputs.size();
    std::vector<JobResult> results(n);
    if (n == 0) return results;
    struct Worker {
      pid_t pid = -1;
      int fd = -1;
      long job = -1;  ///< the job it runs, -1 idle
    };
    std::vector<Worker> ws;
    std::fflush(nullptr);  // nothing buffered may be written twice by the children
    std::cout.flush();
    std::cerr.flush();

    auto spawn = [&]() -> Worker {
      int sv[2];
      if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
        std::string m = "processes executor: socketpair failed: ";
        m += std::strerror(errno);
        throw std::runtime_error(m);
      }
      const pid_t parent = getpid();
      const pid_t pid = fork();
      if (pid < 0) {
        ::close(sv[0]);
        ::close(sv[1]);
        std::string m = "processes executor: fork failed: ";
        m += std::strerror(errno);
        throw std::runtime_error(m);
      }
      if (pid == 0) {
        ::close(sv[0]);
        for (const auto& w : ws)
          if (w.fd >= 0) ::close(w.fd);
        prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the parent
        if (getppid() != parent) _exit(1);
        serve(sv[1], job);
      }
      ::close(sv[1]);
      return {pid, sv[0], -1};
    };
    auto reap = [](Worker& w) -> std::string {
      if (w.fd >= 0) ::close(w.fd);
      w.fd = -1;
      int status = 0;
      std::string why = "ended";
      while (waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
      }
      why = describe_status(status);
      w.pid = -1;
      return why;
    };

    std::size_t next = 0, done = 0;
    const std::size_t w_count = std::min<std::size_t>(static_cast<std::size_t>(workers_), n);
    try {
      for (std::size_t i = 0; i < w_count; ++i) ws.push_back(spawn());
      auto fail = [&](std::size_t job_index, Worker& w, const std::string& what) {
        const pid_t pid = w.pid;
        const std::string why = reap(w);
        std::string m = "worker process ";
        m += std::to_string(pid);
        m += " ";
        m += why;
        m += " ";
        m += what;
        results[job_index] = {false, nullptr, m};
        ++done;
        if (next < n) w = spawn();  // a fresh worker for the jobs left
      };
      auto assign = [&]() {
        for (auto& w : ws) {
          while (w.pid > 0 && w.job < 0 && next < n) {
            const std::size_t i = next++;
            w.job = static_cast<long>(i);
            if (!send_frame(w.fd, romopt::exec::encode(inputs[i]))) {
              w.job = -1;
              fail(i, w, "before it received the job");
            }
          }
        }
      };
      assign();
      std::vector<pollfd> fds;
      std::vector<std::size_t> which;
      std::vector<std::uint8_t> bytes;
      while (done < n) {
        fds.clear();
        which.clear();
        for (std::size_t k = 0; k < ws.size(); ++k)
          if (ws[k].pid > 0 && ws[k].job >= 0) {
            fds.push_back({ws[k].fd, POLLIN, 0});
            which.push_back(k);
          }
        if (fds.empty()) break;  // cannot happen: every job not done is running
        const int r = ::poll(fds.data(), fds.size(), -1);
        if (r < 0) {
          if (errno == EINTR) continue;
          std::string m = "processes executor: poll failed: ";
          m += std::strerror(errno);
          throw std::runtime_error(m);
        }
        for (std::size_t f = 0; f < fds.size(); ++f) {
          if (!fds[f].revents) continue;
          Worker& w = ws[which[f]];
          const auto i = static_cast<std::size_t>(w.job);
          w.job = -1;
          if (!recv_frame(w.fd, bytes)) {
            fail(i, w, "while running the job (it crashed or was killed)");
            continue;
          }
          try {
            results[i] = romopt::exec::result_from_json(romopt::exec::decode(bytes));
          } catch (const std::exception& e) {
            results[i] = {false, nullptr, std::string("cannot decode the worker's result: ") + e.what()};
          }
          ++done;
        }
        assign();
      }
    } catch (...) {
      for (auto& w : ws)
        if (w.pid > 0) {
          kill(w.pid, SIGKILL);
          reap(w);
        }
      throw;
    }
    for (auto& w : ws)  // end of file ends each worker's loop
      if (w.fd >= 0) {
        ::close(w.fd);
        w.fd = -1;
      }
    for (auto& w : ws)
      if (w.pid > 0) reap(w);
    return results;
  }

 private:
  int workers_;
};

void register_processes(romopt::plugin::Registrar& r) {
  using romopt::plugin::at_least;
  using romopt::plugin::OptionType;
  r.add<romopt::exec::Executor>(
      {.description = "fork()ed worker processes on this machine, JSON jobs over socket pairs (the default)",
       .options = {{"workers", OptionType::kInt, 0, "worker processes (0: one per core of this process's CPU set)",
                    at_least(0).note("0: one per core")}},
       .open_options = false,
       .check_options = {},
       .create = [](const romopt::plugin::Options& o) {
         return std::make_unique<ProcessesExecutor>(o.get<int>("workers"));
       }});
}

}  // namespace

ROMOPT_PLUGIN("processes", "executor", "1.0.0", register_processes)
