#pragma once
// Executor plugin interface (kind "executor"): runs independent jobs (the inner trajectory
// optimizations of one outer iteration) across workers — processes or MPI ranks, never threads
// of one process, because Ipopt's MUMPS is not thread-safe (coin-or/Ipopt issue 733).
//
// A job is a function from a JSON input to a JSON output. It must be deterministic and must not
// depend on which worker runs it (it sees only its input and what the caller captured before
// map()); the caller keeps all state. Plugins: `serial` (in-process, the reference), `processes`
// (fork()ed workers, JSON over Unix socket pairs), `mpi` (ranks of an `mpirun`). See
// docs/modelopt.md, "Executors".
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace romopt::exec {

/// One job's outcome. A job that throws, or whose worker dies, is `ok == false` with a message;
/// it never takes the caller down.
struct JobResult {
  bool ok = false;
  nlohmann::json output;  ///< what the job returned (when ok)
  std::string error;      ///< why it failed (when !ok)
};

using Job = std::function<nlohmann::json(const nlohmann::json&)>;

class Executor {
 public:
  /// Plugins built against another version of this class are refused: bump "executor"'s version in
  /// romopt::plugin::kInterfaces (romopt/plugin/abi.h) on any incompatible change to it.
  static constexpr const char* kKind = "executor";
  virtual ~Executor() = default;
  /// Number of workers (processes, or MPI ranks).
  virtual int workers() const = 0;
  /// False on the MPI ranks other than 0: they compute like rank 0 (every rank runs the whole
  /// caller and gets every result) but must not write files or print.
  virtual bool is_root() const { return true; }
  /// Runs job(input) for every input and returns the results in input order. Every MPI rank must
  /// call map() with the same inputs and an equivalent job.
  virtual std::vector<JobResult> map(const std::vector<nlohmann::json>& inputs, const Job& job) = 0;
};

/// Runs one job in this process, turning an exception into a failed result.
JobResult run_job(const Job& job, const nlohmann::json& input);

/// The wire form of inputs and results (CBOR: doubles travel bit for bit, NaN and ±inf included).
std::vector<std::uint8_t> encode(const nlohmann::json& j);
nlohmann::json decode(const std::vector<std::uint8_t>& bytes);
nlohmann::json result_to_json(const JobResult& r);
JobResult result_from_json(const nlohmann::json& j);

}  // namespace romopt::exec
