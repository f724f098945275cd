#include "mgso/mapping/pyramid_schedule.h"

#include "mgso/util/error.h"

namespace mgso::mapping {

PyramidSchedule::PyramidSchedule(const std::vector<int>& sub_level_uses)
    : remaining_(sub_level_uses) {
  for (const int uses : remaining_) MGSO_CHECK(uses >= 0, "negative uses " << uses);
}

int PyramidSchedule::CurrentEntry() const {
  for (int k = 0; k < num_sub_levels(); ++k) {
    if (remaining_[static_cast<std::size_t>(k)] > 0) return k;
  }
  return -1;
}

int PyramidSchedule::PeekLevel() const {
  const int entry = CurrentEntry();
  return entry < 0 ? 0 : num_sub_levels() - entry;
}

int PyramidSchedule::NextLevel() {
  const int entry = CurrentEntry();
  if (entry < 0) return 0;
  --remaining_[static_cast<std::size_t>(entry)];
  return num_sub_levels() - entry;
}

}  // namespace mgso::mapping
