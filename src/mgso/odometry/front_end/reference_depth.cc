#include "mgso/odometry/front_end/reference_depth.h"

#include <algorithm>
#include <cmath>

namespace mgso::odometry {
namespace {

// One dilation pass: an empty pixel takes the mean of the (sum, weight) of its non-empty
// neighbours at the given offsets.
void Dilate(ImageF& idepth_sum, ImageF& weight_sum, const int (*offsets)[2], int num_offsets) {
  const ImageF weights_before = weight_sum;
  const ImageF sums_before = idepth_sum;
  const int w = weight_sum.width();
  const int h = weight_sum.height();
  for (int y = 1; y < h - 1; ++y) {
    for (int x = 1; x < w - 1; ++x) {
      if (weights_before(x, y) > 0) continue;
      float sum = 0;
      float weight = 0;
      int count = 0;
      for (int k = 0; k < num_offsets; ++k) {
        const int nx = x + offsets[k][0];
        const int ny = y + offsets[k][1];
        if (weights_before(nx, ny) > 0) {
          sum += sums_before(nx, ny);
          weight += weights_before(nx, ny);
          ++count;
        }
      }
      if (count > 0) {
        idepth_sum(x, y) = sum / count;
        weight_sum(x, y) = weight / count;
      }
    }
  }
}

}  // namespace

std::vector<ReferenceLevel> BuildReferenceDepth(const FramePyramid& reference,
                                                const std::vector<ReferencePoint>& points,
                                                bool robust, int border) {
  const int num_levels = reference.num_levels();
  std::vector<ImageF> idepth_sum;
  std::vector<ImageF> weight_sum;
  for (int l = 0; l < num_levels; ++l) {
    idepth_sum.emplace_back(reference.width(l), reference.height(l));
    weight_sum.emplace_back(reference.width(l), reference.height(l));
  }
  // Splat to the nearest level-0 pixel.
  for (const ReferencePoint& p : points) {
    const int x = static_cast<int>(p.u + 0.5f);
    const int y = static_cast<int>(p.v + 0.5f);
    if (!(p.idepth > 0) || !idepth_sum[0].InBounds(x, y) || !(p.weight > 0)) continue;
    idepth_sum[0](x, y) += p.idepth * p.weight;
    weight_sum[0](x, y) += p.weight;
  }
  if (robust) {
    // MGSO: each coarse pixel takes the weighted median of the level-0 points inside its
    // footprint (stored as median × total weight, so the normalization below still
    // applies). DSO's weighted mean lets a minority of wrong depths shift every coarse
    // pixel they touch, which pulls the coarse levels into a wrong basin.
    struct Contribution {
      int pixel;
      float idepth;
      float weight;
    };
    std::vector<Contribution> contributions;
    contributions.reserve(points.size());
    for (int l = 1; l < num_levels; ++l) {
      contributions.clear();
      const int w = reference.width(l);
      const int h = reference.height(l);
      for (const ReferencePoint& p : points) {
        const int x0 = static_cast<int>(p.u + 0.5f);
        const int y0 = static_cast<int>(p.v + 0.5f);
        if (!(p.idepth > 0) || !idepth_sum[0].InBounds(x0, y0) || !(p.weight > 0)) continue;
        const int x = x0 >> l;
        const int y = y0 >> l;
        if (x >= w || y >= h) continue;
        contributions.push_back({y * w + x, p.idepth, p.weight});
      }
      std::sort(contributions.begin(), contributions.end(), [](const auto& a, const auto& b) {
        return a.pixel != b.pixel ? a.pixel < b.pixel : a.idepth < b.idepth;
      });
      for (std::size_t begin = 0; begin < contributions.size();) {
        std::size_t end = begin;
        float total = 0;
        while (end < contributions.size() &&
               contributions[end].pixel == contributions[begin].pixel) {
          total += contributions[end++].weight;
        }
        float accumulated = 0;
        float median = contributions[begin].idepth;
        for (std::size_t i = begin; i < end; ++i) {
          accumulated += contributions[i].weight;
          if (accumulated >= 0.5f * total) {
            median = contributions[i].idepth;
            break;
          }
        }
        const int pixel = contributions[begin].pixel;
        idepth_sum[l].data()[pixel] = median * total;
        weight_sum[l].data()[pixel] = total;
        begin = end;
      }
    }
  } else {
    // DSO: sum (not average) up the pyramid: the ratio stays the weighted mean.
    for (int l = 1; l < num_levels; ++l) {
      for (int y = 0; y < reference.height(l); ++y) {
        for (int x = 0; x < reference.width(l); ++x) {
          float s = 0;
          float w = 0;
          for (int dy = 0; dy < 2; ++dy) {
            for (int dx = 0; dx < 2; ++dx) {
              s += idepth_sum[l - 1](2 * x + dx, 2 * y + dy);
              w += weight_sum[l - 1](2 * x + dx, 2 * y + dy);
            }
          }
          idepth_sum[l](x, y) = s;
          weight_sum[l](x, y) = w;
        }
      }
    }
  }
  static constexpr int kDiagonal[4][2] = {{1, 1}, {-1, -1}, {-1, 1}, {1, -1}};
  static constexpr int kCross[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (int l = 0; l < num_levels; ++l) {
    Dilate(idepth_sum[l], weight_sum[l], l < 2 ? kDiagonal : kCross, 4);
  }

  std::vector<ReferenceLevel> levels(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    ReferenceLevel& level = levels[l];
    const ImageGradF& image = reference.images[l];
    for (int y = border; y < reference.height(l) - border; ++y) {
      for (int x = border; x < reference.width(l) - border; ++x) {
        const float w = weight_sum[l](x, y);
        if (!(w > 0)) continue;
        level.u.push_back(static_cast<float>(x));
        level.v.push_back(static_cast<float>(y));
        level.idepth.push_back(idepth_sum[l](x, y) / w);
        level.color.push_back(image(x, y, 0));
      }
    }
  }
  return levels;
}

}  // namespace mgso::odometry
