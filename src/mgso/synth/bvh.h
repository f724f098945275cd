#pragma once
// A bounding volume hierarchy over the primitives' world boxes, so that a ray tests a few
// primitives instead of all of them. Scenes hold some tens to a few hundred primitives, so the
// tree is built with an exhaustive surface-area-heuristic split (deterministic: ties are
// broken by item index).

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "mgso/synth/primitives.h"

namespace mgso::synth {

class Bvh {
 public:
  Bvh() = default;
  explicit Bvh(const std::vector<Eigen::AlignedBox3d>& bounds);

  bool empty() const { return nodes_.empty(); }

  // Calls visit(item, t_max) for every item whose box the ray enters before t_max, nearer
  // subtrees first; visit may lower t_max (it is passed by reference) to prune the rest.
  template <typename Visit>
  void Traverse(const Ray& ray, double& t_max, Visit&& visit) const;

 private:
  struct Node {
    Eigen::Vector3d lo;
    Eigen::Vector3d hi;
    int first = 0;  // leaf: first index into items_; inner: index of the left child
    int count = 0;  // leaf: number of items; inner: 0 (the right child is `right`)
    int right = 0;
    int axis = 0;
  };

  static constexpr int kStackSize = 128;

  int Build(std::vector<int>& items, int begin, int end,
            const std::vector<Eigen::AlignedBox3d>& bounds, int depth);

  std::vector<Node> nodes_;
  std::vector<int> items_;
  int max_depth_ = 0;
};

// ---------------------------------------------------------------------------------------

template <typename Visit>
void Bvh::Traverse(const Ray& ray, double& t_max, Visit&& visit) const {
  if (nodes_.empty()) return;
  // A zero direction component gets a huge inverse instead of infinity: (lo − o) · inv stays
  // finite (no 0 · ∞ = NaN when the origin lies on a slab plane).
  Eigen::Vector3d inv;
  for (int i = 0; i < 3; ++i) {
    const double d = ray.direction[i];
    inv[i] = 1.0 / (std::abs(d) > 1e-30 ? d : std::copysign(1e-30, d));
  }
  auto entry = [&](const Node& node, double limit) {
    double t0 = 0.0;
    double t1 = limit;
    for (int i = 0; i < 3; ++i) {
      double a = (node.lo[i] - ray.origin[i]) * inv[i];
      double b = (node.hi[i] - ray.origin[i]) * inv[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
    }
    return t0 <= t1 ? t0 : -1.0;
  };
  std::array<int, kStackSize> stack;
  int top = 0;
  if (entry(nodes_[0], t_max) < 0.0) return;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.count > 0) {
      for (int i = 0; i < node.count; ++i) visit(items_[node.first + i], t_max);
      continue;
    }
    const int near_child = ray.direction[node.axis] >= 0.0 ? node.first : node.right;
    const int far_child = near_child == node.first ? node.right : node.first;
    const double t_near = entry(nodes_[near_child], t_max);
    const double t_far = entry(nodes_[far_child], t_max);
    // Push the far child first so the near one is visited first.
    if (t_far >= 0.0) stack[top++] = far_child;
    if (t_near >= 0.0) stack[top++] = near_child;
  }
}

}  // namespace mgso::synth
