// `serial` executor: every job in this process, one after another, in input order. The reference
// the other executors are compared with.
#include <memory>

#include "romopt/exec/executor.h"
#include "romopt/plugin/abi.h"
#include "romopt/plugin/registrar.h"

namespace {

class SerialExecutor final : public romopt::exec::Executor {
 public:
  int workers() const override { return 1; }
  std::vector<romopt::exec::JobResult> map(const std::vector<nlohmann::json>& inputs,
                                           const romopt::exec::Job& job) override {
    std::vector<romopt::exec::JobResult> out;
    out.reserve(inputs.size());
    for (const auto& in : inputs) out.push_back(romopt::exec::run_job(job, in));
    return out;
  }
};

void register_serial(romopt::plugin::Registrar& r) {
  r.add<romopt::exec::Executor>({.description = "runs the jobs one after another in this process (the reference)",
                                 .options = {},
                                 .open_options = false,
                                 .check_options = {},
                                 .create = [](const romopt::plugin::Options&) {
                                   return std::make_unique<SerialExecutor>();
                                 }});
}

}  // namespace

ROMOPT_PLUGIN("serial", "executor", "1.0.0", register_serial)
