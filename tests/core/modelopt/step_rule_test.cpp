// The outer step rules: plain, momentum, normalized step length, shrinking on a cost rise.
#include <gtest/gtest.h>

#include "romopt/common/error.h"
#include "romopt/modelopt/step_rule.h"

namespace {

using namespace romopt::modelopt;

TEST(StepRule, PlainIsGradientDescent) {
  const StepRule rule{.h = 0.1, .momentum = 0, .normalize = false, .shrink = 1};
  StepState st;
  const Eigen::Vector2d g(3, 4);
  const Step s = take_step(rule, st, g, 1.0);
  EXPECT_TRUE(s.delta.isApprox(-0.1 * g));
  const Step s2 = take_step(rule, st, g, 2.0);  // no shrink with shrink = 1
  EXPECT_TRUE(s2.delta.isApprox(-0.1 * g));
}

TEST(StepRule, MomentumNormalizationAndShrink) {
  const StepRule rule{.h = 1e-3, .momentum = 0.8, .normalize = true, .shrink = 0.5};
  StepState st;
  const Eigen::Vector2d g(3, 4);  // ‖d‖ = 5 > 1: α = h/5
  Step s = take_step(rule, st, g, 1.0);
  EXPECT_NEAR(s.delta.norm(), 1e-3, 1e-15);
  EXPECT_FALSE(s.shrunk);
  s = take_step(rule, st, g, 0.9);  // d = −g − 0.8 g = −1.8 g, still unit h
  EXPECT_TRUE(s.delta.isApprox(-1e-3 * g.normalized()));
  EXPECT_NEAR(st.direction.norm(), 9.0, 1e-12);
  s = take_step(rule, st, g, 1.1);  // cost rose: h halves
  EXPECT_TRUE(s.shrunk);
  EXPECT_NEAR(s.delta.norm(), 5e-4, 1e-15);
  // small directions are not scaled up
  StepState st2;
  const Eigen::Vector2d small(0.3, 0.4);
  s = take_step(rule, st2, small, 1.0);
  EXPECT_TRUE(s.delta.isApprox(-1e-3 * small));
}

TEST(StepRule, StateRoundTripsAndBadInputIsNamed) {
  StepState st;
  take_step(StepRule{}, st, Eigen::Vector2d(0.1, 1.0 / 3), 2.0);
  const StepState back = StepState::from_json(nlohmann::json::parse(st.to_json().dump()));
  EXPECT_EQ(back.direction, st.direction);
  EXPECT_EQ(back.h, st.h);
  EXPECT_EQ(back.last_cost, st.last_cost);
  EXPECT_THROW(StepRule::from_json({{"momentum", 1.5}}, "/settings/step"), romopt::InputError);
  EXPECT_THROW(StepRule::from_json({{"hh", 1}}, "/settings/step"), romopt::InputError);
  EXPECT_EQ(StepRule::from_json(nullptr, "x").momentum, 0.8);
}

}  // namespace
