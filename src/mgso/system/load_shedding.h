#pragma once
// Load shedding in `mgso run` (threaded): when the tracker falls behind a real-time stream,
// the system gives up work in a stated order before any frame has to be dropped:
//   level 1  the 3DGS mapper pauses (it trains again as soon as the tracker has caught up);
//   level 2  also the MGSO densification is throttled (no extra-point tracing, window
//            updates re-send earlier interpolations; odometry::BackEndBudget::densify);
//   level 3  also the window keeps half of DSO's point budget (point_scale 0.5).
// "Behind" is the number of frames waiting for the tracker (the reader's queue; a frame
// that finds it full is dropped). The back end's own backlog is handled by DSO's catch-up
// rule inside the odometry. A level is entered at its backlog and left once the backlog
// is at most half of it (hysteresis, so that a level does not flicker frame to frame).
//
// Owned by the tracking thread, which sets the level before each frame, publishes it (an
// atomic) to the mapping thread and hands the back end its budget (BackEndBudgetAt).

#include <array>

#include "mgso/odometry/back_end/window_back_end.h"

namespace mgso::system {

struct LoadSheddingOptions {
  // Frames waiting for the tracker at which each level starts (increasing).
  int mapper_backlog = 2;
  int densify_backlog = 4;
  int points_backlog = 8;

  template <class V>
  void VisitFields(V&& v) {
    v("mapper_backlog", mapper_backlog);
    v("densify_backlog", densify_backlog);
    v("points_backlog", points_backlog);
  }
  // InputError naming "run.shedding.<field>".
  void Validate() const;
};

inline constexpr int kShedMapper = 1;
inline constexpr int kShedDensification = 2;
inline constexpr int kShedPointBudget = 3;
inline constexpr int kNumShedLevels = 4;  // 0 (none) to 3

// What the odometry's back end may still do at a level (densification from level 2, half
// of DSO's point budget at level 3).
odometry::BackEndBudget BackEndBudgetAt(int level);

struct LoadSheddingStats {
  std::array<int, kNumShedLevels> frames_at_level{};  // frames tracked at each level
  int max_level = 0;
  int level_changes = 0;
};

class LoadShedding {
 public:
  explicit LoadShedding(const LoadSheddingOptions& options);  // validates

  // The level for the next frame, given the frames now waiting for the tracker.
  int Update(int backlog);
  int level() const { return level_; }
  const LoadSheddingStats& stats() const { return stats_; }

 private:
  int Threshold(int level) const;  // backlog at which `level` starts (level >= 1)

  LoadSheddingOptions options_;
  int level_ = 0;
  LoadSheddingStats stats_;
};

}  // namespace mgso::system
