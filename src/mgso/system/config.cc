#include "mgso/system/config.h"

namespace mgso::system {

void SystemConfig::Validate() const {
  Require(first_frame >= 0, "first_frame", "must be non-negative");
  Require(last_frame < 0 || last_frame > first_frame, "last_frame", "must exceed first_frame");
  Require(frame_step >= 1, "frame_step", "must be at least 1");
  dataset.Validate();
  odometry.Validate();
  points.Validate();
}

}  // namespace mgso::system
