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
  const StepRule rule{.h = 1e-3, .momentum = 0.8, .normalize = true, .shrink = 0.5, .on_rise = "shrink"};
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

TEST(StepRule, BacktrackRedoesTheIterationWithAShorterStep) {
  StepRule rule{.h = 1e-3, .momentum = 0.8, .normalize = true, .shrink = 0.5};
  rule.on_rise = "backtrack";
  rule.max_backtracks = 2;
  rule.window = 1;  // against the last accepted cost
  StepState st;
  const Eigen::Vector2d g(3, 4);
  Eigen::Vector2d theta(0, 0);
  Step s = take_step(rule, st, g, 1.0);
  theta += s.delta;
  const Eigen::Vector2d before = theta - s.delta, first = s.delta;
  const Eigen::VectorXd dir = st.direction;
  // the cost rose: rejected, θ goes back to θ_prev + Δ/2; direction and last cost unchanged
  s = take_step(rule, st, g, 1.5);
  theta += s.delta;
  EXPECT_TRUE(s.rejected);
  EXPECT_TRUE(theta.isApprox(before + 0.5 * first));
  EXPECT_EQ(st.direction, dir);
  EXPECT_EQ(st.last_cost, 1.0);
  // again: Δ/4
  s = take_step(rule, st, g, 1.2);
  theta += s.delta;
  EXPECT_TRUE(s.rejected);
  EXPECT_TRUE(theta.isApprox(before + 0.25 * first));
  // max_backtracks reached: accepted anyway, with the full h (never shrunk for good)
  s = take_step(rule, st, g, 1.3);
  EXPECT_FALSE(s.rejected);
  EXPECT_NEAR(s.delta.norm(), 1e-3, 1e-15);
  EXPECT_EQ(st.rejections, 0);
  EXPECT_EQ(st.h, 1e-3);
  // a fall is accepted at once
  s = take_step(rule, st, g, 1.0);
  EXPECT_FALSE(s.rejected);
  // the state (with the last step) round-trips; old checkpoints without it still load
  const StepState back = StepState::from_json(nlohmann::json::parse(st.to_json().dump()));
  EXPECT_EQ(back.last_delta, st.last_delta);
  EXPECT_EQ(back.rejections, st.rejections);
  nlohmann::json old = st.to_json();
  old.erase("last_delta");
  old.erase("rejections");
  EXPECT_EQ(StepState::from_json(old).last_delta.size(), 0);
  EXPECT_THROW(StepRule::from_json({{"on_rise", "retry"}}, "/settings/step"), romopt::InputError);
  EXPECT_THROW(StepRule::from_json({{"max_backtracks", 0}}, "/settings/step"), romopt::InputError);
  EXPECT_EQ(StepRule::from_json({{"on_rise", "backtrack"}}, "x").on_rise, "backtrack");
}

// With `window` 3 a rise is judged against the mean of the last three accepted costs: a cost
// above the last one but below that mean is accepted (with window 1 it is rejected), one above
// the mean is rejected; the costs kept round-trip through the state (exact resume), and an old
// checkpoint without them starts from its last cost.
TEST(StepRule, AWindowJudgesARiseAgainstTheMeanOfTheLastAcceptedCosts) {
  StepRule rule{.h = 1e-3, .momentum = 0.8, .normalize = true, .shrink = 0.5};
  rule.on_rise = "backtrack";
  rule.window = 3;
  StepRule last = rule;
  last.window = 1;
  StepState st, st1;
  const Eigen::Vector2d g(3, 4);
  for (double c : {3.0, 2.0, 1.0}) {  // accepted by both: the cost falls
    EXPECT_FALSE(take_step(rule, st, g, c).rejected);
    EXPECT_FALSE(take_step(last, st1, g, c).rejected);
  }
  EXPECT_EQ(st.recent_costs, (std::vector<double>{3.0, 2.0, 1.0}));
  // 1.5: above the last cost (1), below the mean of 3, 2, 1 (2)
  EXPECT_FALSE(take_step(rule, st, g, 1.5).rejected);
  EXPECT_TRUE(take_step(last, st1, g, 1.5).rejected);
  EXPECT_EQ(st.recent_costs, (std::vector<double>{2.0, 1.0, 1.5}));  // the oldest dropped
  // 1.6: above the mean of 2, 1, 1.5 (1.5): rejected, the kept costs unchanged
  EXPECT_TRUE(take_step(rule, st, g, 1.6).rejected);
  EXPECT_EQ(st.recent_costs, (std::vector<double>{2.0, 1.0, 1.5}));
  const StepState back = StepState::from_json(nlohmann::json::parse(st.to_json().dump()));
  EXPECT_EQ(back.recent_costs, st.recent_costs);
  nlohmann::json old = st.to_json();
  old.erase("recent_costs");
  EXPECT_EQ(StepState::from_json(old).recent_costs, (std::vector<double>{1.5}));
  EXPECT_EQ(StepRule::from_json({{"on_rise", "backtrack"}, {"window", 5}}, "x").window, 5);
  EXPECT_THROW(StepRule::from_json({{"window", 0}}, "/settings/step"), romopt::InputError);
  EXPECT_EQ(rule.to_json().at("window"), 3);
}

}  // namespace
