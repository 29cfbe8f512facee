// The gait library's task grid (trajopt/gait_library.h): the continuation's neighbours. The
// library solved over a grid is tested through the gait_library study (tests/app/study) and the
// planner that uses it (hybrid_planner_test.cpp).
#include <gtest/gtest.h>

#include <vector>

#include "romopt/trajopt/gait_library.h"

namespace {

// The continuation's neighbours: one step down then up along each axis, where the axis has one;
// flat indices row-major with the last axis fastest, as GaitGrid::tasks() orders them.
TEST(GaitLibraryGrid, GridNeighboursAreOneStepAlongEachAxis) {
  using romopt::trajopt::grid_neighbours;
  const std::vector<size_t> dims = {3, 2, 4};  // index = 8 a + 4 b + c
  EXPECT_EQ(grid_neighbours(dims, 0), (std::vector<size_t>{8, 4, 1}));
  EXPECT_EQ(grid_neighbours(dims, 8 + 4 + 2), (std::vector<size_t>{6, 22, 10, 13, 15}));
  EXPECT_EQ(grid_neighbours(dims, 23), (std::vector<size_t>{15, 19, 22}));
  EXPECT_EQ(grid_neighbours({5}, 4), (std::vector<size_t>{3}));
  EXPECT_TRUE(grid_neighbours({1}, 0).empty());
}

}  // namespace
