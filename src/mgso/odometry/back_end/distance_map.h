#pragma once
// The activation distance map (DSO's CoarseDistanceMap::makeDistanceMap / growDistBFS /
// addIntoDistFinal): the window's active points, projected into the newest keyframe, mark
// cells of a half-resolution grid (pyramid level 1), and a breadth-first search gives every
// cell its distance in level-1 pixels to the nearest marked cell. A candidate is activated
// only far enough from existing points (FarEnoughToActivate), and each activation marks its
// cell and updates the distances around it, so the points of one keyframe spread out.
//
// Distance, as DSO's BFS: step k of the search moves to the 8 neighbours when k is odd and to
// the 4 neighbours when k is even, so a cell at offset (a, b) from a seed is at the smallest k
// with k ≥ max(a, b) and k + ⌈k/2⌉ ≥ a + b (an octagon, closer to Euclidean than either
// connectivity alone: (3, 3) is at 4, (5, 5) at 7); cells further than max_distance keep
// kUnreached. The map holds the minimum of this distance over the seeds exactly (the search
// reaches a cell first along a path that uses the steps 1..k in order, and a cell that is
// already at k or less covers every cell a later path through it would reach), so
// AddPointAndUpdate gives the same map as adding the point and recomputing.
//
// Deviations from DSO: cells on the grid's border are expanded like any other (DSO skips
// them, so the distances near the border depend on the order of the search), and points in
// column or row 0 count (DSO requires u > 0, v > 0).
//
// Not thread-safe; owned by the back-end thread.

#include <span>
#include <vector>

#include <Eigen/Core>

namespace mgso::odometry {

class DistanceMap {
 public:
  // Value of cells further than max_distance from every point (DSO initializes to 1000).
  static constexpr int kUnreached = 1000;

  // DSO grows the search for 39 steps (k = 1..39).
  explicit DistanceMap(int max_distance = 39);

  // Clears the map for a level-0 image of width × height (the grid is width/2 × height/2).
  void Reset(int width, int height);
  // Marks the cells of level-0 pixel positions as distance 0 (positions outside the grid are
  // ignored). Distances elsewhere are valid after Compute.
  void AddPoints(std::span<const Eigen::Vector2f> points);
  // The search from every point added since Reset.
  void Compute();
  // Marks one more point and lowers the distances around it (after Compute).
  void AddPointAndUpdate(float u, float v);

  // Distance in level-1 pixels at the cell of a level-0 position; kUnreached outside the grid.
  int Distance(float u, float v) const;
  int DistanceAtCell(int x, int y) const { return distance_[y * grid_width_ + x]; }

  // The level-1 cell of a level-0 position: level-1 pixel x has its centre at level-0
  // coordinate 2x + 0.5 (docs/conventions.md), so the nearest cell is ⌊(u + 0.5) / 2⌋.
  // False outside the grid.
  bool CellOf(float u, float v, int* x, int* y) const;

  int grid_width() const { return grid_width_; }
  int grid_height() const { return grid_height_; }
  int max_distance() const { return max_distance_; }
  const std::vector<int>& distances() const { return distance_; }  // [grid_height, grid_width]

 private:
  struct Cell {
    int x;
    int y;
  };
  // Grows the distances from the cells in front_ (all at distance 0).
  void Grow();

  int max_distance_;
  int grid_width_ = 0;
  int grid_height_ = 0;
  std::vector<int> distance_;
  std::vector<Cell> front_;  // reused: no allocation after the first searches
  std::vector<Cell> next_;
};

// DSO's activation test: a candidate of selector type 1, 2 or 4 is activated when its
// distance is at least min_distance·type (DSO's currentMinActDist, kept in [0, 4] by the
// window's point count). DSO adds a pseudo-random fraction in [0, 1) to the integer
// distance so that ties break differently from point to point.
inline bool FarEnoughToActivate(float distance, float min_distance, int type) {
  return distance >= min_distance * static_cast<float>(type);
}

}  // namespace mgso::odometry
