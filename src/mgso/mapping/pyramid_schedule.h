#pragma once
// The resolution each use of a keyframe trains at: Photo-SLAM's Gaussian-pyramid training
// (GaussianKeyframe::getCurrentGausPyramidLevel). A keyframe's first uses fit the map to
// its coarsest pyramid level (cheap, and coarse structure first), the next ones to the
// finer levels, and every later one to the full image.
//
// Levels are numbered as the image pyramids (image/pyramid.h): 0 is full resolution,
// level l is 1/2^l. With sub_level_uses = [8, 8] (two sub-levels) the levels are 2, 2, …
// (8 times), 1, 1, … (8 times), then 0 for ever.

#include <vector>

namespace mgso::mapping {

class PyramidSchedule {
 public:
  PyramidSchedule() = default;
  // sub_level_uses: uses per sub-level, coarsest first (each ≥ 0).
  explicit PyramidSchedule(const std::vector<int>& sub_level_uses);

  // The level of the next use, which is counted.
  int NextLevel();
  // The level the next use will have (nothing counted).
  int PeekLevel() const;
  // Number of sub-levels L: the coarsest level is L.
  int num_sub_levels() const { return static_cast<int>(remaining_.size()); }

 private:
  // First entry with uses left, or -1: entry k is level L − k.
  int CurrentEntry() const;

  std::vector<int> remaining_;  // [L] uses left per sub-level, coarsest first
};

}  // namespace mgso::mapping
