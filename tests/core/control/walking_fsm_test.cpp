#include <gtest/gtest.h>

#include <cmath>

#include "romopt/common/error.h"
#include "romopt/control/walking_fsm.h"

using romopt::control::Side;
using romopt::control::WalkingFsm;

TEST(WalkingFsm, AlternatesStrides) {
  WalkingFsm fsm(0.4, Side::kLeft, 1.0);
  EXPECT_EQ(fsm.state(0.5).stride, 0);  // before t0: stride 0
  EXPECT_EQ(fsm.stance(1.1), Side::kLeft);
  EXPECT_EQ(fsm.stance(1.5), Side::kRight);
  EXPECT_EQ(fsm.stance(1.9), Side::kLeft);
  EXPECT_NEAR(fsm.time_in_stride(1.5), 0.1, 1e-12);
  EXPECT_NEAR(fsm.state(1.5).remaining, 0.3, 1e-12);
  EXPECT_NEAR(fsm.next_touchdown(1.5), 1.8, 1e-12);
  // A time accumulated from a 20 ms period lands on the touchdown exactly.
  double t = 1.0;
  for (int i = 0; i < 20; ++i) t += 0.02;
  EXPECT_EQ(fsm.state(t).stride, 1);
  EXPECT_NEAR(fsm.state(t).time_in_stride, 0.0, 1e-9);
  EXPECT_EQ(fsm.state(std::nan("")).stride, 0);
}

TEST(WalkingFsm, RefusesBadDuration) {
  EXPECT_THROW(WalkingFsm(0.0), romopt::InputError);
  EXPECT_THROW(WalkingFsm(std::nan("")), romopt::InputError);
}
