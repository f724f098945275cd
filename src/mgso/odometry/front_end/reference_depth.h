#pragma once
// The tracking reference's inverse-depth map, built from the window's points as DSO's
// CoarseTracker::makeCoarseDepthL0 does: every point projected into the newest keyframe is
// splatted to its nearest pixel with a confidence weight, the weighted sums are summed up the
// pyramid (2×2), dilated once (diagonal neighbours on levels 0–1, 4-neighbours above, so
// coarse levels fill in faster) and normalized. Each level's filled pixels become the points
// the coarse tracker aligns.

#include <vector>

#include "mgso/odometry/front_end/frame.h"

namespace mgso::odometry {

// A point of the window seen in the reference keyframe.
struct ReferencePoint {
  float u = 0.0f;  // level-0 pixel coordinates in the reference keyframe
  float v = 0.0f;
  float idepth = 0.0f;  // inverse depth in the reference keyframe
  float weight = 1.0f;  // DSO: sqrt(1e-3 / (H_idepth⁻¹ + 1e-12)); 1 when unknown
};

// One level's tracking points, structure of arrays (the tracker's hot loops read them).
struct ReferenceLevel {
  std::vector<float> u;  // pixel coordinates at this level (integers)
  std::vector<float> v;
  std::vector<float> idepth;  // normalized inverse depth
  std::vector<float> color;   // reference intensity at the pixel
  int size() const { return static_cast<int>(u.size()); }
};

// robust: coarse levels take the weighted median of the points in each pixel's footprint
// instead of DSO's weighted mean (see the .cc). Pixels within `border` of the image edge
// are left out (DSO: 2).
std::vector<ReferenceLevel> BuildReferenceDepth(const FramePyramid& reference,
                                                const std::vector<ReferencePoint>& points,
                                                bool robust = true, int border = 2);

}  // namespace mgso::odometry
