// The executor helpers of core/romopt/exec: run_job turns exceptions into failures, the wire
// form keeps doubles bit for bit, and an experiment's executor section (or its absence: the
// processes default) is created with errors named by JSON pointer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "romopt/common/error.h"
#include "romopt/exec/create_executor.h"
#include "romopt/exec/executor.h"
#include "romopt/experiment/experiment.h"

namespace {

using nlohmann::json;
namespace exec = romopt::exec;

TEST(Exec, RunJobTurnsExceptionsIntoFailures) {
  auto ok = exec::run_job([](const json& j) { return json(j.get<int>() + 1); }, 41);
  EXPECT_TRUE(ok.ok);
  EXPECT_EQ(ok.output, 42);
  auto bad = exec::run_job([](const json&) -> json { throw std::runtime_error("no luck"); }, 0);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.error.find("no luck"), std::string::npos);
  auto odd = exec::run_job([](const json&) -> json { throw 7; }, 0);
  EXPECT_FALSE(odd.ok);
  EXPECT_FALSE(odd.error.empty());
}

TEST(Exec, WireFormKeepsEveryBit) {
  const std::vector<double> v = {0.1 + 0.2, -0.0, 5e-324, std::numeric_limits<double>::max(),
                                 std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::quiet_NaN(), 1.0 / 3.0, 1e300 * 1e-301};
  const json back = exec::decode(exec::encode({{"v", v}, {"s", "text"}, {"n", nullptr}}));
  const auto w = back["v"].get<std::vector<double>>();
  ASSERT_EQ(w.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(std::memcmp(&v[i], &w[i], sizeof(double)), 0) << i;
  EXPECT_EQ(back["s"], "text");
  EXPECT_TRUE(back["n"].is_null());
  const exec::JobResult f = exec::result_from_json(exec::result_to_json({false, nullptr, "why"}));
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.error, "why");
  const exec::JobResult g = exec::result_from_json(exec::result_to_json({true, {{"a", 1}}, ""}));
  EXPECT_TRUE(g.ok);
  EXPECT_EQ(g.output["a"], 1);
}

json experiment(const json& executor) {
  json e = {{"study", "model_optimization"},
            {"robot", {{"plugin", "five_link"}}},
            {"solver", {{"plugin", "ipopt"}}},
            {"settings", json::object()}};
  if (!executor.is_null()) e["executor"] = executor;
  return e;
}

TEST(Exec, ExperimentExecutorSectionOrTheDefault) {
  auto none = romopt::experiment::parse_experiment(experiment(nullptr).dump(), "exp.json");
  auto d = exec::create_executor(none);
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(d->workers(), CPU_COUNT(&set));  // processes, one worker per core
  auto two = romopt::experiment::parse_experiment(
      experiment({{"plugin", "processes"}, {"options", {{"workers", 2}}}}).dump(), "exp.json");
  EXPECT_EQ(exec::create_executor(two)->workers(), 2);
  auto serial = romopt::experiment::parse_experiment(experiment({{"plugin", "serial"}}).dump(), "exp.json");
  EXPECT_EQ(exec::create_executor(serial)->workers(), 1);
}

TEST(Exec, BadExecutorSectionsAreNamed) {
  auto expect_error = [](const json& executor, const std::string& where) {
    try {
      romopt::experiment::parse_experiment(experiment(executor).dump(), "exp.json");
      ADD_FAILURE() << "no error for " << executor.dump();
    } catch (const romopt::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  };
  expect_error({{"plugin", "threads"}}, "exp.json:/executor/plugin");
  expect_error({{"plugin", "processes"}, {"options", {{"worker", 2}}}}, "exp.json:/executor/options/worker");
  expect_error({{"plugin", "processes"}, {"options", {{"workers", "two"}}}}, "exp.json:/executor/options/workers");
  expect_error({{"plugin", "processes"}, {"options", {{"workers", -2}}}}, "exp.json:/executor/options/workers");
}

}  // namespace
