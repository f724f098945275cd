#include "mgso/system/load_shedding.h"

#include <gtest/gtest.h>

#include "mgso/testing/expect_error.h"

namespace mgso::system {
namespace {

TEST(LoadShedding, EntersLevelsInOrderAtTheirBacklog) {
  LoadShedding shedding(LoadSheddingOptions{});  // 2, 4, 8
  EXPECT_EQ(shedding.Update(0), 0);
  EXPECT_EQ(shedding.Update(1), 0);
  EXPECT_EQ(shedding.Update(2), kShedMapper);
  EXPECT_EQ(shedding.Update(3), kShedMapper);
  EXPECT_EQ(shedding.Update(4), kShedDensification);
  EXPECT_EQ(shedding.Update(7), kShedDensification);
  EXPECT_EQ(shedding.Update(8), kShedPointBudget);
  EXPECT_EQ(shedding.Update(30), kShedPointBudget);
}

TEST(LoadShedding, JumpsStraightToTheLevelOfALargeBacklog) {
  LoadShedding shedding(LoadSheddingOptions{});
  EXPECT_EQ(shedding.Update(9), kShedPointBudget);
  EXPECT_EQ(shedding.stats().max_level, kShedPointBudget);
}

TEST(LoadShedding, LeavesALevelOnlyAtHalfItsBacklog) {
  LoadShedding shedding(LoadSheddingOptions{});
  ASSERT_EQ(shedding.Update(8), kShedPointBudget);
  EXPECT_EQ(shedding.Update(5), kShedPointBudget);  // 5 > 8 / 2: stays
  EXPECT_EQ(shedding.Update(4), kShedDensification);
  EXPECT_EQ(shedding.Update(3), kShedDensification);  // 3 > 4 / 2
  EXPECT_EQ(shedding.Update(2), kShedMapper);
  EXPECT_EQ(shedding.Update(1), 0);
}

TEST(LoadShedding, CountsFramesPerLevelAndChanges) {
  LoadShedding shedding(LoadSheddingOptions{});
  for (int backlog : {0, 0, 2, 2, 4, 0}) shedding.Update(backlog);
  const LoadSheddingStats& s = shedding.stats();
  EXPECT_EQ(s.frames_at_level[0], 3);
  EXPECT_EQ(s.frames_at_level[kShedMapper], 2);
  EXPECT_EQ(s.frames_at_level[kShedDensification], 1);
  EXPECT_EQ(s.frames_at_level[kShedPointBudget], 0);
  EXPECT_EQ(s.level_changes, 3);
  EXPECT_EQ(s.max_level, kShedDensification);
}

TEST(LoadShedding, BackEndBudgetShedsDensificationThenPoints) {
  EXPECT_TRUE(BackEndBudgetAt(0).densify);
  EXPECT_TRUE(BackEndBudgetAt(kShedMapper).densify);
  EXPECT_EQ(BackEndBudgetAt(kShedMapper).point_scale, 1.0);
  EXPECT_FALSE(BackEndBudgetAt(kShedDensification).densify);
  EXPECT_EQ(BackEndBudgetAt(kShedDensification).point_scale, 1.0);
  EXPECT_FALSE(BackEndBudgetAt(kShedPointBudget).densify);
  EXPECT_EQ(BackEndBudgetAt(kShedPointBudget).point_scale, 0.5);
}

TEST(LoadShedding, RejectsThresholdsOutOfOrder) {
  LoadSheddingOptions options;
  options.densify_backlog = 1;
  testing::ExpectInputError([&] { LoadShedding shedding(options); },
                            {"run.shedding.densify_backlog"});
  options = LoadSheddingOptions{};
  options.mapper_backlog = 0;
  testing::ExpectInputError([&] { options.Validate(); }, {"run.shedding.mapper_backlog"});
}

}  // namespace
}  // namespace mgso::system
