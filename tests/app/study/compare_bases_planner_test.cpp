// The plant of compare_bases' planner timing: control::walk_rom (the planner's own ROM walks,
// RK4 between re-plans, mirrored in right support) equals control::walk_lip (the LIP walks,
// exact integration) when the ROM is the LIP, over both stance sides and a turn.
#include <gtest/gtest.h>

#include <memory>

#include "romopt/control/lip_walk.h"
#include "romopt/control/rom_planner.h"
#include "romopt/rom/bases.h"
#include "romopt/rom/rom.h"

using namespace romopt;

namespace {

/// The LIP with embedding (1, x, y, z) of the CoM relative to the stance foot and dynamics
/// [g y1/y3, g y2/y3] + monomials of (y, ẏ) of order 1 (zero weights), from core classes.
rom::Rom lip() {
  auto emb = std::make_shared<rom::MonomialBasis>(3, 1);
  std::vector<rom::CompositeBasis::Part> parts;
  parts.push_back({std::make_shared<rom::LipDynamicsBasis>(3), "lip_dynamics", {{"dimension", 3}}});
  parts.push_back({std::make_shared<rom::MonomialBasis>(6, 1), "monomial", {{"input_size", 6}, {"order", 1}}});
  auto dyn = std::make_shared<rom::CompositeBasis>(parts);
  rom::Rom r(3, 0, rom::BasisRef{"monomial", {{"input_size", 3}, {"order", 1}}, emb}, rom::BasisRef{"composite", {}, dyn});
  Eigen::MatrixXd Te = Eigen::MatrixXd::Zero(3, 4);
  for (int i = 0; i < 3; ++i) Te(i, 1 + i) = 1.0;
  Eigen::MatrixXd Td = Eigen::MatrixXd::Zero(3, r.n_phi_d());
  Td(0, 0) = 1.0;
  Td(1, 1) = 1.0;
  r.set_theta_e(Te);
  r.set_theta_d(Td);
  r.embedding_signals = {"com_rel_stance_foot"};
  return r;
}

}  // namespace

TEST(CompareBasesPlanner, WalkRomOfTheLipIsWalkLip) {
  const rom::Rom r = lip();
  control::PlannerCommand cmd;
  cmd.vx = 0.4;
  cmd.turning_rate = 0.3;
  control::RomPlanner a(r), b(r);
  const auto wl = control::walk_lip(a, cmd, 1.0, 0.05);
  const auto wr = control::walk_rom(b, cmd, 1.0, 0.05);
  ASSERT_EQ(wl.size(), wr.size());
  ASSERT_EQ(wl.size(), 20u);
  bool right = false;
  for (std::size_t i = 0; i < wl.size(); ++i) {
    EXPECT_TRUE(wr[i].result.ok()) << i;
    EXPECT_LT((wl[i].com - wr[i].com).norm(), 1e-4) << "tick " << i;
    EXPECT_NEAR(wl[i].heading, wr[i].heading, 1e-4) << "tick " << i;
    right = right || wr[i].t > 0.41;  // the FSM's stride 0.4 s: the second stride is right support
  }
  EXPECT_TRUE(right);
  EXPECT_GT((wr.back().com - wr.front().com).head<2>().norm(), 0.15);  // it walked
}
