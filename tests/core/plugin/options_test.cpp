// Declared options: types, defaults, choices, unknown keys.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "romopt/plugin/options.h"

using namespace romopt::plugin;
using ::testing::HasSubstr;

namespace {
OptionSpecs specs() {
  return {{"tol", OptionType::kNumber, 1e-8, "tolerance"},
          {"iters", OptionType::kInt, 100, "iterations"},
          {"method", OptionType::kString, "a", "method", {"a", "b"}},
          {"verbose", OptionType::kBool, false, "print"},
          {"needed", OptionType::kString, nullptr, "a required one"}};
}
}  // namespace

TEST(Options, FillsDefaults) {
  std::vector<romopt::Issue> issues;
  auto j = validate_options(specs(), {{"needed", "x"}}, "/s/options", false, issues);
  ASSERT_TRUE(issues.empty());
  EXPECT_DOUBLE_EQ(j["tol"].get<double>(), 1e-8);
  EXPECT_EQ(j["iters"].get<int>(), 100);
  EXPECT_EQ(j["method"], "a");
}

TEST(Options, ReportsEveryProblemWithItsPointer) {
  std::vector<romopt::Issue> issues;
  validate_options(specs(), {{"tol", "x"}, {"iters", 1.5}, {"method", "c"}, {"verbose", 1}, {"extra", 2}},
                   "/s/options", false, issues);
  std::string all;
  for (auto& i : issues) all += i.str() + "\n";
  EXPECT_EQ(issues.size(), 6u) << all;
  EXPECT_THAT(all, HasSubstr("/s/options/tol: expected a number, got \"x\""));
  EXPECT_THAT(all, HasSubstr("/s/options/iters: expected an integer, got 1.5"));
  EXPECT_THAT(all, HasSubstr("/s/options/method: unknown value \"c\" (one of: a, b)"));
  EXPECT_THAT(all, HasSubstr("/s/options/verbose: expected a boolean, got 1"));
  EXPECT_THAT(all, HasSubstr("/s/options/extra: unknown option"));
  EXPECT_THAT(all, HasSubstr("/s/options/needed: required option missing"));
}

TEST(Options, IntegralFloatIsAnInt) {
  std::vector<romopt::Issue> issues;
  auto j = validate_options(specs(), {{"iters", 5.0}, {"needed", "x"}}, "", false, issues);
  ASSERT_TRUE(issues.empty());
  EXPECT_TRUE(j["iters"].is_number_integer());
  EXPECT_EQ(j["iters"].get<int>(), 5);
}

TEST(Options, OpenOptionsPassUnknownKeysThrough) {
  std::vector<romopt::Issue> issues;
  auto j = validate_options(specs(), {{"needed", "x"}, {"mu_init", 0.1}}, "", true, issues);
  ASSERT_TRUE(issues.empty());
  EXPECT_DOUBLE_EQ(j["mu_init"].get<double>(), 0.1);
}

TEST(Options, NonObjectIsRejected) {
  std::vector<romopt::Issue> issues;
  validate_options(specs(), nlohmann::json::array(), "/x/options", false, issues);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_THAT(issues[0].str(), HasSubstr("/x/options: expected an object"));
}
