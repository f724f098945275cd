#pragma once

#include <cstddef>

namespace mgso::odometry {

// DSO's catch-up rule for the back-end thread, decided per tracked frame it pops with
// `behind` frames still waiting behind it:
// - with more than kTraceBacklog frames waiting, non-keyframes are not traced (DSO:
//   needToKetchupMapping);
// - real time only: a keyframe is made of the newest frame only: one the tracker asked for
//   while later frames wait is processed as a non-keyframe, and the keyframe goes to the
//   next frame popped with the queue empty (DSO: needNewKFAfter, made in the mapping loop's
//   else branch). Offline every keyframe the tracker asks for is made.
// A segment's initialization is always processed and clears a wanted keyframe.
class CatchUpRule {
 public:
  static constexpr std::size_t kTraceBacklog = 3;  // DSO: unmappedTrackedFrames.size() > 3

  struct Step {
    bool keyframe = false;  // make this frame a keyframe
    bool process = true;    // hand it to the window at all (false: its traces are skipped)
    bool demoted = false;   // the tracker asked for a keyframe here; a newer frame gets it
  };

  explicit CatchUpRule(bool realtime) : realtime_(realtime) {}

  Step Next(bool requested_keyframe, bool initialization, std::size_t behind);
  void EndSegment() { keyframe_wanted_ = false; }
  bool keyframe_wanted() const { return keyframe_wanted_; }

 private:
  bool realtime_;
  bool keyframe_wanted_ = false;
};

}  // namespace mgso::odometry
