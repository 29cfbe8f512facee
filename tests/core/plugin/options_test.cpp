// Declared options: types, defaults, choices, ranges, unknown keys.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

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

// ---------------------------------------------------------------------------------------------
// Declared ranges.
namespace {
// The issues of validating {key: value} against one spec, as "where: what" lines.
std::vector<std::string> range_issues(const OptionSpec& spec, const nlohmann::json& value) {
  std::vector<romopt::Issue> issues;
  validate_options({spec}, {{spec.name, value}}, "/settings", false, issues);
  std::vector<std::string> out;
  for (const auto& i : issues) out.push_back(i.str());
  return out;
}
bool accepted(const OptionSpec& spec, const nlohmann::json& value) { return range_issues(spec, value).empty(); }
}  // namespace

TEST(OptionRange, InclusiveAndExclusiveLowerBounds) {
  const OptionSpec ge{"x", OptionType::kNumber, 1.0, "h", at_least(0)};
  const OptionSpec gt{"x", OptionType::kNumber, 1.0, "h", above(0)};
  EXPECT_TRUE(accepted(ge, 0.0));
  EXPECT_TRUE(accepted(ge, 1e-300));
  EXPECT_FALSE(accepted(ge, -1e-300));
  EXPECT_FALSE(accepted(gt, 0.0));
  EXPECT_FALSE(accepted(gt, -0.0));
  EXPECT_TRUE(accepted(gt, 1e-300));
  EXPECT_TRUE(accepted(gt, 1e300));  // one-sided: no upper bound
}

TEST(OptionRange, InclusiveAndExclusiveUpperBounds) {
  const OptionSpec le{"x", OptionType::kNumber, 0.0, "h", at_most(1)};
  const OptionSpec lt{"x", OptionType::kNumber, 0.0, "h", below(1)};
  EXPECT_TRUE(accepted(le, 1.0));
  EXPECT_FALSE(accepted(le, 1.0000000000000002));
  EXPECT_FALSE(accepted(lt, 1.0));
  EXPECT_TRUE(accepted(lt, 0.9999999999999999));
  EXPECT_TRUE(accepted(lt, -1e300));
}

TEST(OptionRange, BothBounds) {
  const OptionSpec half_open{"x", OptionType::kNumber, 0.5, "h", above(0).at_most(1)};
  EXPECT_FALSE(accepted(half_open, 0.0));
  EXPECT_TRUE(accepted(half_open, 1.0));
  EXPECT_FALSE(accepted(half_open, 1.5));
  const OptionSpec closed{"x", OptionType::kNumber, 0.5, "h", within(0, 1)};
  EXPECT_TRUE(accepted(closed, 0.0));
  EXPECT_TRUE(accepted(closed, 1.0));
  EXPECT_FALSE(accepted(closed, -0.1));
  // the order of the chain does not matter
  EXPECT_EQ(at_most(1).above(0).str(), above(0).at_most(1).str());
}

TEST(OptionRange, Integers) {
  const OptionSpec workers{"n", OptionType::kInt, 1, "h", at_least(1)};
  EXPECT_TRUE(accepted(workers, 1));
  EXPECT_TRUE(accepted(workers, 1.0));  // an integral float is an int, and in range
  EXPECT_FALSE(accepted(workers, 0));
  EXPECT_EQ(range_issues(workers, 0), std::vector<std::string>{"/settings/n: must be >= 1, got 0"});
  EXPECT_EQ(range_issues(workers, -3.0), std::vector<std::string>{"/settings/n: must be >= 1, got -3.0"});
  const OptionSpec order{"order", OptionType::kInt, 2, "h", within(0, 12)};
  EXPECT_TRUE(accepted(order, 12));
  EXPECT_EQ(range_issues(order, 13), std::vector<std::string>{"/settings/order: must be within [0, 12], got 13"});
  const OptionSpec neg{"k", OptionType::kInt, -5, "h", below(0)};
  EXPECT_TRUE(accepted(neg, -1));
  EXPECT_FALSE(accepted(neg, 0));
}

TEST(OptionRange, MessageNamesThePointerTheBoundAndTheValue) {
  EXPECT_EQ(range_issues({"foo", OptionType::kNumber, 1.0, "h", above(0)}, -1),
            std::vector<std::string>{"/settings/foo: must be > 0, got -1"});
  EXPECT_EQ(range_issues({"foo", OptionType::kNumber, 0.5, "h", above(0).below(1)}, 1.25),
            std::vector<std::string>{"/settings/foo: must be within (0, 1), got 1.25"});
  EXPECT_EQ(range_issues({"foo", OptionType::kNumber, 0.0, "h", at_most(0.05)}, 0.5),
            std::vector<std::string>{"/settings/foo: must be <= 0.05, got 0.5"});
  EXPECT_EQ(range_issues({"p", OptionType::kNumber, 1e-3, "h", within(1e-4, 0.05).note("s")}, 1e-5),
            std::vector<std::string>{"/settings/p: must be within [1e-4, 0.05], got 1e-05 (s)"});
  EXPECT_EQ(range_issues({"w", OptionType::kInt, 0, "h", at_least(0).note("0: one per core")}, -2),
            std::vector<std::string>{"/settings/w: must be >= 0, got -2 (0: one per core)"});
}

TEST(OptionRange, NonFiniteNumbersAreRejectedWhereARangeIsDeclared) {
  const OptionSpec ge{"x", OptionType::kNumber, 1.0, "h", at_least(0)};
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(range_issues(ge, std::nan("")), std::vector<std::string>{"/settings/x: must be finite and >= 0, got NaN"});
  EXPECT_EQ(range_issues(ge, inf), std::vector<std::string>{"/settings/x: must be finite and >= 0, got inf"});
  EXPECT_EQ(range_issues({"x", OptionType::kNumber, 0.0, "h", at_most(0)}, -inf),
            std::vector<std::string>{"/settings/x: must be finite and <= 0, got -inf"});
  // without a range a number is only type-checked
  EXPECT_TRUE(accepted({"x", OptionType::kNumber, 1.0, "h"}, inf));
  // JSON text cannot carry them: its parser refuses an overflowing literal
  EXPECT_THROW({ const auto j = nlohmann::json::parse("1e400"); }, nlohmann::json::exception);
}

TEST(OptionRange, IntegersBeyond64BitsAreRejected) {
  // 1e300 is an integral float; read as a long long it would be undefined behaviour
  const OptionSpec n{"n", OptionType::kInt, 1, "h"};
  EXPECT_EQ(range_issues(n, 1e300), std::vector<std::string>{"/settings/n: expected a 64-bit integer, got 1e+300"});
  EXPECT_EQ(range_issues(n, 18446744073709551615ull),
            std::vector<std::string>{"/settings/n: expected a 64-bit integer, got 18446744073709551615"});
  EXPECT_TRUE(accepted(n, 9223372036854775807ll));
  EXPECT_TRUE(accepted(n, -9.223372036854775808e18));
  EXPECT_FALSE(accepted(n, 9.223372036854775808e18));
}

TEST(OptionRange, TypeErrorsComeBeforeRangeErrors) {
  EXPECT_EQ(range_issues({"x", OptionType::kNumber, 1.0, "h", above(0)}, "big"),
            std::vector<std::string>{"/settings/x: expected a number, got \"big\""});
}

TEST(OptionRange, EachElementOfANumericArray) {
  const OptionSpec hs{"heights", OptionType::kArray, nlohmann::json::array({0.9}), "h", above(0).at_most(5)};
  EXPECT_TRUE(accepted(hs, nlohmann::json::array({0.1, 5.0})));
  EXPECT_TRUE(accepted(hs, nlohmann::json::array()));
  EXPECT_EQ(range_issues(hs, nlohmann::json::array({1.0, -1.0, "x", 6})),
            (std::vector<std::string>{"/settings/heights/1: must be within (0, 5], got -1.0",
                                      "/settings/heights/2: expected a number, got \"x\"",
                                      "/settings/heights/3: must be within (0, 5], got 6"}));
}

TEST(OptionRange, AbsentOptionsTakeTheirDefaultAndRequiredOnesAreReportedMissing) {
  // a default is checked once, when the spec is declared (below); an absent option takes it
  std::vector<romopt::Issue> issues;
  const OptionSpecs s{{"x", OptionType::kNumber, 0.0, "h", at_least(0)},
                      {"req", OptionType::kNumber, nullptr, "required", above(0)}};
  auto j = validate_options(s, {{"req", 2.0}}, "/settings", false, issues);
  EXPECT_TRUE(issues.empty());
  EXPECT_DOUBLE_EQ(j["x"].get<double>(), 0.0);
  // a required option with a range: missing is reported as missing, not as out of range
  validate_options(s, nlohmann::json::object(), "/settings", false, issues);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_THAT(issues[0].str(), HasSubstr("/settings/req: required option missing"));
}

TEST(OptionRange, ADefaultOutsideItsRangeIsAProgrammingError) {
  EXPECT_THROW((OptionSpec{"x", OptionType::kNumber, -1.0, "h", above(0)}), std::logic_error);
  EXPECT_THROW((OptionSpec{"x", OptionType::kNumber, 0.0, "h", above(0)}), std::logic_error);
  EXPECT_THROW((OptionSpec{"x", OptionType::kInt, 13, "h", within(0, 12)}), std::logic_error);
  EXPECT_THROW((OptionSpec{"x", OptionType::kInt, 1.5, "h", within(0, 12)}), std::logic_error);
  EXPECT_THROW((OptionSpec{"x", OptionType::kArray, nlohmann::json::array({1, -1}), "h", above(0)}),
               std::logic_error);
  try {
    OptionSpec{"gain", OptionType::kNumber, -1.0, "h", above(0)};
    ADD_FAILURE() << "no throw";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "option gain: the declared default is invalid: must be > 0, got -1.0");
  }
  EXPECT_NO_THROW((OptionSpec{"x", OptionType::kNumber, 0.0, "h", at_least(0)}));
  EXPECT_NO_THROW((OptionSpec{"x", OptionType::kNumber, nullptr, "required", above(0)}));
}

TEST(OptionRange, BadDeclarationsAreProgrammingErrors) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(at_least(std::nan("")), std::logic_error);
  EXPECT_THROW(at_most(inf), std::logic_error);
  EXPECT_THROW(above(1).below(1), std::logic_error);  // empty
  EXPECT_THROW(at_least(2).at_most(1), std::logic_error);
  EXPECT_NO_THROW(within(1, 1));
  EXPECT_THROW((OptionSpec{"s", OptionType::kString, "a", "h", above(0)}), std::logic_error);
  EXPECT_THROW((OptionSpec{"b", OptionType::kBool, true, "h", above(0)}), std::logic_error);
}

TEST(OptionRange, Describes) {
  EXPECT_EQ(at_least(0).str(), ">= 0");
  EXPECT_EQ(above(0).str(), "> 0");
  EXPECT_EQ(at_most(1e-12).str(), "<= 1e-12");
  EXPECT_EQ(below(-0.5).str(), "< -0.5");
  EXPECT_EQ(within(0.6, 0.99).str(), "within [0.6, 0.99]");
  EXPECT_EQ(above(0).below(1).str(), "within (0, 1)");
  EXPECT_EQ(at_least(1).below(1000000).str(), "within [1, 1000000)");
  EXPECT_TRUE(at_least(0).contains(0));
  EXPECT_FALSE(at_least(0).contains(std::nan("")));
  const OptionSpec plain{"x", OptionType::kNumber, 1.0, "h"};
  EXPECT_TRUE(plain.range.empty());
}
