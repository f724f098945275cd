#include "mgso/odometry/back_end/distance_map.h"

#include <cmath>

#include "mgso/util/error.h"

namespace mgso::odometry {

DistanceMap::DistanceMap(int max_distance) : max_distance_(max_distance) {
  MGSO_CHECK(max_distance >= 0 && max_distance < kUnreached,
             "bad distance map range " << max_distance);
}

void DistanceMap::Reset(int width, int height) {
  MGSO_CHECK(width >= 0 && height >= 0, "bad image size " << width << "x" << height);
  grid_width_ = width / 2;
  grid_height_ = height / 2;
  distance_.assign(static_cast<std::size_t>(grid_width_) * grid_height_, kUnreached);
  front_.clear();
}

bool DistanceMap::CellOf(float u, float v, int* x, int* y) const {
  const float cx = std::floor(0.5f * (u + 0.5f));
  const float cy = std::floor(0.5f * (v + 0.5f));
  // Compared as floats first, so that huge or non-finite positions are rejected safely.
  if (!(cx >= 0.0f && cy >= 0.0f && cx < static_cast<float>(grid_width_) &&
        cy < static_cast<float>(grid_height_))) {
    return false;
  }
  *x = static_cast<int>(cx);
  *y = static_cast<int>(cy);
  return true;
}

void DistanceMap::AddPoints(std::span<const Eigen::Vector2f> points) {
  for (const Eigen::Vector2f& p : points) {
    int x;
    int y;
    if (!CellOf(p.x(), p.y(), &x, &y)) continue;
    int& d = distance_[y * grid_width_ + x];
    if (d == 0) continue;  // one seed per cell
    d = 0;
    front_.push_back({x, y});
  }
}

void DistanceMap::Compute() { Grow(); }

void DistanceMap::AddPointAndUpdate(float u, float v) {
  int x;
  int y;
  if (!CellOf(u, v, &x, &y)) return;
  distance_[y * grid_width_ + x] = 0;
  front_.clear();
  front_.push_back({x, y});
  Grow();
}

int DistanceMap::Distance(float u, float v) const {
  int x;
  int y;
  if (!CellOf(u, v, &x, &y)) return kUnreached;
  return DistanceAtCell(x, y);
}

void DistanceMap::Grow() {
  static constexpr int kOffsets[8][2] = {{1, 0}, {-1, 0}, {0, 1},  {0, -1},
                                         {1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  const int w = grid_width_;
  const int h = grid_height_;
  // Cells are only lowered, never raised: a cell already at k or less stops the search
  // there, which is exact because the map is a minimum over seeds of a distance whose balls
  // grow by the same neighbourhoods at the same steps (see the header).
  for (int k = 1; k <= max_distance_ && !front_.empty(); ++k) {
    next_.clear();
    const int num_neighbours = (k % 2 == 1) ? 8 : 4;
    for (const Cell& c : front_) {
      for (int n = 0; n < num_neighbours; ++n) {
        const int x = c.x + kOffsets[n][0];
        const int y = c.y + kOffsets[n][1];
        if (x < 0 || y < 0 || x >= w || y >= h) continue;
        int& d = distance_[y * w + x];
        if (d > k) {
          d = k;
          next_.push_back({x, y});
        }
      }
    }
    front_.swap(next_);
  }
  front_.clear();
}

}  // namespace mgso::odometry
