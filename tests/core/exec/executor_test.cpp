// The executor helpers of core/romopt/exec: run_job turns exceptions into failures, and the wire
// form keeps doubles bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "romopt/common/error.h"
#include "romopt/exec/executor.h"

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

}  // namespace
