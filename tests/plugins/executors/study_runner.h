#pragma once
// Runs the `romopt` CLI on the quick five-link model_optimization experiment with a given
// executor, for the executor tests: exit code, output, θ.
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.h"

namespace romopt::test {

/// <tmp>/romopt_exec_test_<pid>, created.
inline std::filesystem::path temp_dir() { return temp_dir("romopt_exec_test_"); }

/// Knots of the tests' runs: the quick experiment has 6; 4 take a third of the time and exercise
/// the same code.
constexpr int kTestKnots = 4;

/// The quick experiment with `iterations`, kTestKnots knots and `executor` (null: no executor
/// section), written to <tmp>/<name>.json.
inline std::string quick_experiment(const std::string& name, int iterations, const nlohmann::json& executor) {
  nlohmann::json e = nlohmann::json::parse(
      std::ifstream(std::string(ROMOPT_SOURCE_DIR) + "/experiments/model_optimization_five_link_quick.json"));
  e["settings"]["iterations"] = iterations;
  e["settings"]["trajopt"]["knots"] = kTestKnots;
  if (!executor.is_null()) e["executor"] = executor;
  const std::filesystem::path p = temp_dir() / (name + ".json");
  std::ofstream(p) << e.dump(2);
  return p.string();
}

/// Runs it (through `launcher`, e.g. "mpirun -n 2", or directly) into <tmp>/<name>; returns the
/// run and fills `result` with result.json when it exists.
inline CliRun run_quick(const std::string& name, int iterations, const nlohmann::json& executor,
                        nlohmann::json& result, const std::string& launcher = "", bool quiet = true) {
  const std::filesystem::path out = temp_dir() / name;
  std::filesystem::remove_all(out);
  const std::string exp = quick_experiment(name, iterations, executor);
  std::string cmd = launcher.empty() ? "" : launcher + " ";
  cmd += std::string(ROMOPT_CLI) + " run " + exp + (quiet ? " --quiet" : "") + " --out " + out.string();
  CliRun r = shell(cmd);
  if (std::filesystem::exists(out / "result.json")) result = nlohmann::json::parse(std::ifstream(out / "result.json"));
  return r;
}

}  // namespace romopt::test
