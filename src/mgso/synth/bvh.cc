#include "mgso/synth/bvh.h"

#include <algorithm>
#include <limits>

#include "mgso/util/error.h"

namespace mgso::synth {
namespace {

constexpr int kMaxLeafItems = 2;

double HalfArea(const Eigen::AlignedBox3d& box) {
  if (box.isEmpty()) return 0.0;
  const Eigen::Vector3d e = box.sizes();
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

}  // namespace

Bvh::Bvh(const std::vector<Eigen::AlignedBox3d>& bounds) {
  if (bounds.empty()) return;
  items_.reserve(bounds.size());
  for (int i = 0; i < static_cast<int>(bounds.size()); ++i) items_.push_back(i);
  nodes_.reserve(2 * bounds.size());
  Build(items_, 0, static_cast<int>(items_.size()), bounds, 0);
  // Traversal keeps at most one pending sibling per level.
  MGSO_CHECK(max_depth_ + 2 < kStackSize, "BVH too deep: " << max_depth_);
}

int Bvh::Build(std::vector<int>& items, int begin, int end,
               const std::vector<Eigen::AlignedBox3d>& bounds, int depth) {
  max_depth_ = std::max(max_depth_, depth);
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box;
  for (int i = begin; i < end; ++i) box.extend(bounds[items[i]]);
  nodes_[index].lo = box.min();
  nodes_[index].hi = box.max();
  const int n = end - begin;
  auto make_leaf = [&] {
    nodes_[index].first = begin;
    nodes_[index].count = n;
    return index;
  };
  if (n <= kMaxLeafItems) return make_leaf();

  // Surface area heuristic (MacDonald and Booth 1990): split where the expected number of
  // primitive tests, area(child) / area(parent) · items(child), summed over both children,
  // is smallest. Scenes are small, so every split position of every axis is evaluated.
  double best_cost = std::numeric_limits<double>::infinity();
  int best_axis = -1;
  int best_split = 0;
  std::vector<double> right_area(static_cast<std::size_t>(n));
  for (int axis = 0; axis < 3; ++axis) {
    std::sort(items.begin() + begin, items.begin() + end, [&](int a, int b) {
      const double ca = bounds[a].center()[axis];
      const double cb = bounds[b].center()[axis];
      return ca != cb ? ca < cb : a < b;
    });
    Eigen::AlignedBox3d right;
    for (int i = n - 1; i >= 1; --i) {
      right.extend(bounds[items[begin + i]]);
      right_area[i] = HalfArea(right);
    }
    Eigen::AlignedBox3d left;
    for (int i = 1; i < n; ++i) {
      left.extend(bounds[items[begin + i - 1]]);
      const double cost = HalfArea(left) * i + right_area[i] * (n - i);
      if (cost < best_cost) {
        best_cost = cost;
        best_axis = axis;
        best_split = i;
      }
    }
  }
  // A leaf costs n tests; splitting costs one box test per child plus the children.
  const double parent_area = HalfArea(box);
  if (parent_area > 0.0 && best_cost / parent_area + 1.0 >= n && n <= 4) return make_leaf();
  std::sort(items.begin() + begin, items.begin() + end, [&](int a, int b) {
    const double ca = bounds[a].center()[best_axis];
    const double cb = bounds[b].center()[best_axis];
    return ca != cb ? ca < cb : a < b;
  });
  const int mid = begin + best_split;
  const int left = Build(items, begin, mid, bounds, depth + 1);
  const int right = Build(items, mid, end, bounds, depth + 1);
  nodes_[index].first = left;
  nodes_[index].right = right;
  nodes_[index].count = 0;
  nodes_[index].axis = best_axis;
  MGSO_CHECK(left == index + 1, "BVH layout");

  return index;
}

}  // namespace mgso::synth
