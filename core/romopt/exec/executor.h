#pragma once
// Executor plugin interface (kind "executor"): runs independent jobs (the inner trajectory
// optimizations of one outer iteration) across workers — processes or MPI ranks, never threads
// of one process, because Ipopt's MUMPS is not thread-safe. Minimal for now; the
// model-optimization issue fills it in.
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

namespace romopt::exec {

class Executor {
 public:
  static constexpr const char* kKind = "executor";
  virtual ~Executor() = default;
  /// Number of workers.
  virtual int workers() const = 0;
  /// Runs job(input) for every input and returns the outputs in input order. `job` must be
  /// deterministic and must not depend on which worker runs it.
  virtual std::vector<nlohmann::json> map(const std::vector<nlohmann::json>& inputs,
                                          const std::function<nlohmann::json(const nlohmann::json&)>& job) = 0;
};

}  // namespace romopt::exec
