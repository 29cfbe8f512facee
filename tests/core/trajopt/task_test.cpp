#include <gtest/gtest.h>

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

}  // namespace
