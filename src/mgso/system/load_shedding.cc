#include "mgso/system/load_shedding.h"

#include "mgso/util/options.h"

namespace mgso::system {

void LoadSheddingOptions::Validate() const {
  Require(mapper_backlog >= 1, "run.shedding.mapper_backlog", "must be at least 1");
  Require(densify_backlog >= mapper_backlog, "run.shedding.densify_backlog",
          "must be at least run.shedding.mapper_backlog");
  Require(points_backlog >= densify_backlog, "run.shedding.points_backlog",
          "must be at least run.shedding.densify_backlog");
}

LoadShedding::LoadShedding(const LoadSheddingOptions& options) : options_(options) {
  options_.Validate();
}

int LoadShedding::Threshold(int level) const {
  switch (level) {
    case kShedMapper:
      return options_.mapper_backlog;
    case kShedDensification:
      return options_.densify_backlog;
    default:
      return options_.points_backlog;
  }
}

odometry::BackEndBudget BackEndBudgetAt(int level) {
  odometry::BackEndBudget budget;
  budget.densify = level < kShedDensification;
  if (level >= kShedPointBudget) budget.point_scale = 0.5;
  return budget;
}

int LoadShedding::Update(int backlog) {
  int level = level_;
  // Up: every level whose backlog is reached.
  while (level + 1 < kNumShedLevels && backlog >= Threshold(level + 1)) ++level;
  // Down: level by level, while the backlog is at most half of the level's start.
  while (level > 0 && 2 * backlog <= Threshold(level)) --level;
  if (level != level_) ++stats_.level_changes;
  level_ = level;
  ++stats_.frames_at_level[static_cast<std::size_t>(level)];
  if (level > stats_.max_level) stats_.max_level = level;
  return level;
}

}  // namespace mgso::system
