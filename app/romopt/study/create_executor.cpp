#include "romopt/study/create_executor.h"

namespace romopt::study {

std::shared_ptr<exec::Executor> create_executor(const experiment::Experiment& exp, plugin::Registry& registry) {
  if (exp.has("executor")) return exp.create<exec::Executor>("executor", registry);
  return registry.create<exec::Executor>(kDefaultExecutor, nlohmann::json::object(), exp.file + ":/executor");
}

}  // namespace romopt::study
