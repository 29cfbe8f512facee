// The model_optimization study gives the same θ, bit for bit, with the serial executor and with
// the processes executor with 1 and 2 workers (the quick five-link experiment at 4 knots, 2 iterations).
#include <gtest/gtest.h>

#include "../study_runner.h"

namespace {

using nlohmann::json;

TEST(ProcessesExecutorStudy, SameThetaAsSerialWithOneAndTwoWorkers) {
  json serial, p1, p2;
  auto r = romopt::test::run_quick("serial", 2, {{"plugin", "serial"}}, serial);
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(serial["iterations_done"], 2);
  EXPECT_EQ(serial["executor"]["plugin"], "serial");
  r = romopt::test::run_quick("processes_1", 2, {{"plugin", "processes"}, {"options", {{"workers", 1}}}}, p1);
  ASSERT_EQ(r.code, 0) << r.out;
  r = romopt::test::run_quick("processes_2", 2, {{"plugin", "processes"}, {"options", {{"workers", 2}}}}, p2);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(p2["executor"]["workers"], 2);
  EXPECT_EQ(p1["theta"], serial["theta"]);
  EXPECT_EQ(p2["theta"], serial["theta"]);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(p1["history"][k]["costs"], serial["history"][k]["costs"]);
    EXPECT_EQ(p2["history"][k]["costs"], serial["history"][k]["costs"]);
  }
}

TEST(ProcessesExecutorStudy, AnUnknownExecutorOptionIsNamed) {
  json ignored;
  auto r = romopt::test::run_quick("bad_option", 1, {{"plugin", "processes"}, {"options", {{"threads", 2}}}}, ignored);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/executor/options/threads"), std::string::npos) << r.out;
  r = romopt::test::run_quick("bad_plugin", 1, {{"plugin", "threads"}}, ignored);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("/executor/plugin"), std::string::npos) << r.out;
}

}  // namespace
