#include "mgso/mapping/pyramid_schedule.h"

#include <vector>

#include <gtest/gtest.h>

namespace mgso::mapping {
namespace {

std::vector<int> Levels(PyramidSchedule& schedule, int n) {
  std::vector<int> levels;
  for (int i = 0; i < n; ++i) levels.push_back(schedule.NextLevel());
  return levels;
}

TEST(PyramidSchedule, PhotoSlamDefaultIsEightQuarterThenEightHalfThenFull) {
  PyramidSchedule schedule({8, 8});
  EXPECT_EQ(schedule.num_sub_levels(), 2);
  std::vector<int> expected(8, 2);
  expected.insert(expected.end(), 8, 1);
  expected.insert(expected.end(), 10, 0);
  EXPECT_EQ(Levels(schedule, 26), expected);
}

TEST(PyramidSchedule, PeekDoesNotCount) {
  PyramidSchedule schedule({1, 2});
  EXPECT_EQ(schedule.PeekLevel(), 2);
  EXPECT_EQ(schedule.PeekLevel(), 2);
  EXPECT_EQ(schedule.NextLevel(), 2);
  EXPECT_EQ(schedule.PeekLevel(), 1);
  EXPECT_EQ(Levels(schedule, 3), (std::vector<int>{1, 1, 0}));
}

TEST(PyramidSchedule, ZeroUsesSkipALevelAndEmptyIsAlwaysFull) {
  PyramidSchedule skip({0, 3, 0});  // levels 3, 2, 1: only level 2 is used
  EXPECT_EQ(Levels(skip, 5), (std::vector<int>{2, 2, 2, 0, 0}));
  PyramidSchedule none(std::vector<int>{});
  EXPECT_EQ(Levels(none, 3), (std::vector<int>{0, 0, 0}));
  PyramidSchedule fresh;
  EXPECT_EQ(fresh.NextLevel(), 0);
}

}  // namespace
}  // namespace mgso::mapping
