#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "romopt/common/error.h"
#include "romopt/trajopt/task.h"

namespace {

using namespace romopt::trajopt;

TEST(Task, ParsesAndRejectsBadInput) {
  const Task t = Task::from_json({{"stride_length", 0.2}, {"pelvis_height", 0.9}}, "exp.json:/task");
  EXPECT_EQ(t.stride_length, 0.2);
  EXPECT_EQ(t.pelvis_height, 0.9);
  EXPECT_EQ(t.duration, 0.35);
  EXPECT_THROW(Task::from_json({{"strid", 0.2}}, "x"), romopt::InputError);
  EXPECT_THROW(Task::from_json({{"duration", -1}}, "x"), romopt::InputError);
  try {
    Task::from_json({{"stride_length", "a"}}, "exp.json:/task");
    FAIL();
  } catch (const romopt::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exp.json:/task/stride_length"), std::string::npos) << e.what();
  }
}

/// The message of the InputError that `f` throws ("" if none).
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const romopt::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Task, PhysicallyAbsurdValuesAreRefusedWithTheirRange) {
  // a 3 m stride is beyond most legs but a task (its solve fails); 1e308 m is a typo
  EXPECT_NO_THROW(Task::from_json({{"stride_length", 3.0}}, "x"));
  const std::string stride = input_error([] { Task::from_json({{"stride_length", 1e308}}, "exp.json:/task"); });
  EXPECT_NE(stride.find("exp.json:/task/stride_length"), std::string::npos) << stride;
  EXPECT_NE(stride.find("[-5, 5] m"), std::string::npos) << stride;
  for (const auto& [key, value] : std::vector<std::pair<std::string, double>>{
           {"pelvis_height", 40.0}, {"pelvis_height", -0.1}, {"ground_incline", 1.3}, {"turning_rate", 7.0},
           {"duration", 11.0}, {"duration", 0.0}})
    EXPECT_NE(input_error([&] { Task::from_json({{key, value}}, "t"); }).find("t/" + key), std::string::npos)
        << key << " = " << value;
  // a distribution's bounds and grid values, not only its centre
  const std::string lo = input_error(
      [] { TaskDistribution::from_json({{"stride_length", {{"uniform", {-1e9, 1e9}}}}}, "d", Task{}); });
  EXPECT_NE(lo.find("d/stride_length/uniform/0"), std::string::npos) << lo;
  const std::string grid = input_error(
      [] { TaskDistribution::from_json({{"turning_rate", {{"grid", {0.0, 100.0, 0.5}}}}}, "d", Task{}); });
  EXPECT_NE(grid.find("d/turning_rate/grid/1"), std::string::npos) << grid;
  EXPECT_NE(grid.find("rad/s"), std::string::npos) << grid;
}

TEST(TaskDistribution, SamplesAreSeededAndInRange) {
  const auto d = TaskDistribution::from_json(
      {{"stride_length", {{"uniform", {-0.4, 0.4}}}}, {"pelvis_height", {{"grid", {0.9, 0.95, 1.0}}}}}, "d", Task{});
  std::mt19937_64 a(3), b(3);
  for (int i = 0; i < 100; ++i) {
    const Task ta = d.sample(a), tb = d.sample(b);
    EXPECT_EQ(ta.stride_length, tb.stride_length);
    EXPECT_GE(ta.stride_length, -0.4);
    EXPECT_LE(ta.stride_length, 0.4);
    EXPECT_TRUE(ta.pelvis_height == 0.9 || ta.pelvis_height == 0.95 || ta.pelvis_height == 1.0);
  }
  EXPECT_EQ(d.center().stride_length, 0.0);
  EXPECT_EQ(d.center().pelvis_height, 0.95);
  EXPECT_EQ(d.grid().size(), 3u);
  EXPECT_THROW(TaskDistribution::from_json({{"stride_length", {{"uniform", {1, 0}}}}}, "d", Task{}), romopt::InputError);
}

TEST(TaskDistribution, StratifiedSamplesFallInTheirCells) {
  const auto d = TaskDistribution::from_json({{"stride_length", {{"uniform", {-0.4, 0.4}}, {"cells", 4}}},
                                              {"pelvis_height", {{"uniform", {0.87, 1.03}}, {"cells", 2}}}},
                                             "d", Task{});
  ASSERT_EQ(d.strata(), 8);
  std::mt19937_64 rng(5);
  for (int rep = 0; rep < 50; ++rep)
    for (int s = 0; s < 8; ++s) {
      const Task t = d.sample(rng, s);
      const int cx = s % 4, cz = s / 4;  // first parameter fastest
      EXPECT_GE(t.stride_length, -0.4 + 0.2 * cx - 1e-12);
      EXPECT_LE(t.stride_length, -0.4 + 0.2 * (cx + 1) + 1e-12);
      EXPECT_GE(t.pelvis_height, 0.87 + 0.08 * cz - 1e-12);
      EXPECT_LE(t.pelvis_height, 0.87 + 0.08 * (cz + 1) + 1e-12);
    }
  EXPECT_THROW(d.sample(rng, 8), std::out_of_range);
  // The JSON round trip keeps the cells; without cells the draw is the unstratified one, bit for bit.
  EXPECT_EQ(TaskDistribution::from_json(d.to_json(), "d", Task{}).strata(), 8);
  const auto plain = TaskDistribution::from_json({{"stride_length", {{"uniform", {-0.4, 0.4}}}}}, "d", Task{});
  const auto one = TaskDistribution::from_json({{"stride_length", {{"uniform", {-0.4, 0.4}}, {"cells", 1}}}}, "d", Task{});
  std::mt19937_64 a(9), b(9);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(plain.sample(a).stride_length, one.sample(b, 0).stride_length);
  for (const nlohmann::json& bad : {nlohmann::json(0), nlohmann::json(2.5), nlohmann::json("4")}) {
    try {
      TaskDistribution::from_json({{"stride_length", {{"uniform", {-0.4, 0.4}}, {"cells", bad}}}}, "exp.json:/tasks", Task{});
      FAIL() << bad;
    } catch (const romopt::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("exp.json:/tasks/stride_length/cells"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
