#include "mgso/odometry/back_end/catch_up.h"

namespace mgso::odometry {

CatchUpRule::Step CatchUpRule::Next(bool requested_keyframe, bool initialization,
                                    std::size_t behind) {
  Step step;
  if (initialization) {
    keyframe_wanted_ = false;
    step.keyframe = requested_keyframe;
    return step;
  }
  if (realtime_ && requested_keyframe && behind > 0) {
    keyframe_wanted_ = true;
    step.demoted = true;
  } else if (requested_keyframe || (keyframe_wanted_ && behind == 0)) {
    step.keyframe = true;
    keyframe_wanted_ = false;
  }
  step.process = step.keyframe || behind <= kTraceBacklog;
  return step;
}

}  // namespace mgso::odometry
