#include "romopt/exec/create_executor.h"

namespace romopt::exec {

std::shared_ptr<Executor> create_executor(const experiment::Experiment& exp, plugin::Registry& registry) {
  if (exp.has("executor")) return exp.create<Executor>("executor", registry);
  return registry.create<Executor>(kDefaultExecutor, nlohmann::json::object(), exp.file + ":/executor");
}

}  // namespace romopt::exec
