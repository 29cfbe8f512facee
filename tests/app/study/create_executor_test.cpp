// An experiment's executor section (or its absence: the processes default) is created, with
// errors named by JSON pointer.
#include <gtest/gtest.h>

#include <sched.h>

#include <nlohmann/json.hpp>
#include <string>

#include "romopt/common/error.h"
#include "romopt/exec/executor.h"
#include "romopt/study/create_executor.h"
#include "romopt/study/study.h"

namespace {

using nlohmann::json;
using romopt::study::create_executor;
using romopt::study::parse_experiment;

json experiment(const json& executor) {
  json e = {{"study", "model_optimization"},
            {"robot", {{"plugin", "five_link"}}},
            {"solver", {{"plugin", "ipopt"}}},
            {"settings", json::object()}};
  if (!executor.is_null()) e["executor"] = executor;
  return e;
}

TEST(CreateExecutor, TheExperimentsExecutorSectionOrTheDefault) {
  auto none = parse_experiment(experiment(nullptr).dump(), "exp.json");
  auto d = create_executor(none);
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(d->workers(), CPU_COUNT(&set));  // processes, one worker per core
  auto two = parse_experiment(experiment({{"plugin", "processes"}, {"options", {{"workers", 2}}}}).dump(), "exp.json");
  EXPECT_EQ(create_executor(two)->workers(), 2);
  auto serial = parse_experiment(experiment({{"plugin", "serial"}}).dump(), "exp.json");
  EXPECT_EQ(create_executor(serial)->workers(), 1);
}

TEST(CreateExecutor, BadExecutorSectionsAreNamed) {
  auto expect_error = [](const json& executor, const std::string& where) {
    try {
      parse_experiment(experiment(executor).dump(), "exp.json");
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
