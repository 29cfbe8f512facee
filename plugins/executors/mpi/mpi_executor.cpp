// `mpi` executor: the ranks of `mpirun -n K romopt run exp.json`. Every rank runs the whole
// caller (the study) with the same inputs; map() runs job i on rank i mod K (static round-robin)
// and all-gathers the results, so every rank continues with every result and the state stays the
// same on all ranks. Only rank 0 is_root(): it alone writes files and prints.
//
// MPI is initialized when the first mpi executor is created, and only in a process started by an
// MPI launcher (mpirun/mpiexec/srun: OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_RANK/PMI_SIZE in the
// environment); otherwise the executor is one rank and runs the jobs in process. MPI_Finalize runs
// at exit, unless the process is ending on an exception (then it exits without finalizing, so the
// launcher aborts the job instead of the other ranks waiting forever for this one).
#include <dlfcn.h>
// The C API only (OpenMPI's and MPICH's mpi.h pull in the deprecated C++ bindings otherwise).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <cstdint>
#include <cstdlib>
#include <exception>
#include <memory>
#include <stdexcept>

#include "romopt/exec/executor.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace {

using romopt::exec::Job;
using romopt::exec::JobResult;

struct MpiState {
  bool tried = false;
  bool active = false;  ///< this module called MPI_Init
  bool clean = true;    ///< false once an executor was destroyed by an exception
  int rank = 0, size = 1;
};

MpiState& state() {
  static MpiState s;
  return s;
}

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

void finalize_at_exit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized || !state().clean) return;
  MPI_Finalize();
}

void init_once() {
  MpiState& s = state();
  if (s.tried) return;
  s.tried = true;
  if (!launched_by_mpi()) return;
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    // The host dlopen()s plugins RTLD_LOCAL, and with them libmpi. OpenMPI dlopen()s its own
    // components, which expect libmpi's (and libopen-pal's) symbols in the global scope:
    // promote the already loaded library (and its dependencies) to RTLD_GLOBAL first.
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&MPI_Init), &info) && info.dli_fname)
      dlopen(info.dli_fname, RTLD_NOW | RTLD_GLOBAL | RTLD_NOLOAD);
    if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) throw std::runtime_error("MPI_Init failed");
    std::atexit(finalize_at_exit);
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &s.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &s.size);
  s.active = true;
}

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("mpi executor: ") + what + " failed");
}

class MpiExecutor final : public romopt::exec::Executor {
 public:
  MpiExecutor() { init_once(); }
  ~MpiExecutor() override {
    if (std::uncaught_exceptions() > 0) state().clean = false;
  }
  int workers() const override { return state().size; }
  bool is_root() const override { return state().rank == 0; }

  std::vector<JobResult> map(const std::vector<nlohmann::json>& inputs, const Job& job) override {
    const MpiState& s = state();
    const std::size_t n = inputs.size();
    std::vector<JobResult> results(n);
    if (!s.active || s.size == 1) {
      for (std::size_t i = 0; i < n; ++i) results[i] = romopt::exec::run_job(job, inputs[i]);
      return results;
    }
    nlohmann::json mine = nlohmann::json::array();
    for (std::size_t i = static_cast<std::size_t>(s.rank); i < n; i += static_cast<std::size_t>(s.size))
      mine.push_back({{"index", i}, {"result", romopt::exec::result_to_json(romopt::exec::run_job(job, inputs[i]))}});
    const std::vector<std::uint8_t> bytes = romopt::exec::encode(mine);
    // every rank's byte count and job count (a check that all ranks map the same inputs)
    const int local[2] = {static_cast<int>(bytes.size()), static_cast<int>(n)};
    std::vector<int> counts(2 * static_cast<std::size_t>(s.size));
    check(MPI_Allgather(local, 2, MPI_INT, counts.data(), 2, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
    std::vector<int> sizes(s.size), displs(s.size);
    long total = 0;
    for (int r = 0; r < s.size; ++r) {
      if (counts[2 * r + 1] != static_cast<int>(n))
        throw std::logic_error("mpi executor: the ranks mapped different numbers of jobs (a bug of the caller)");
      sizes[r] = counts[2 * r];
      displs[r] = static_cast<int>(total);
      total += sizes[r];
    }
    std::vector<std::uint8_t> all(static_cast<std::size_t>(total));
    check(MPI_Allgatherv(bytes.data(), local[0], MPI_BYTE, all.data(), sizes.data(), displs.data(), MPI_BYTE,
                         MPI_COMM_WORLD),
          "MPI_Allgatherv");
    std::vector<bool> seen(n, false);
    for (int r = 0; r < s.size; ++r) {
      const std::vector<std::uint8_t> part(all.begin() + displs[r], all.begin() + displs[r] + sizes[r]);
      for (const auto& e : romopt::exec::decode(part)) {
        const auto i = e.at("index").get<std::size_t>();
        results.at(i) = romopt::exec::result_from_json(e.at("result"));
        seen[i] = true;
      }
    }
    for (std::size_t i = 0; i < n; ++i)
      if (!seen[i]) results[i] = {false, nullptr, "mpi executor: no rank returned this job (a bug)"};
    return results;
  }
};

void register_mpi(romopt::plugin::Registrar& r) {
  r.add<romopt::exec::Executor>(
      {.description = "the ranks of an mpirun/srun launch (round-robin jobs, all-gathered results; rank 0 writes); "
                      "one rank without a launcher",
       .options = {},
       .open_options = false,
       .check_options = {},
       .create = [](const romopt::plugin::Options&) { return std::make_unique<MpiExecutor>(); }});
}

}  // namespace

ROMOPT_PLUGIN("mpi", "executor", "1.0.0", register_mpi)
