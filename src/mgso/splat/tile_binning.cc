#include "mgso/splat/tile_binning.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>

namespace mgso::splat {
namespace {

// The level of the cut-off ellipse is inflated by 1 % and 0.02 so that float rounding in the
// rasterizer's power and exp (relative errors ≪ 1e-4) can never put a contributing pixel
// outside it.
constexpr float kLevelInflation = 1.01f;
constexpr float kLevelMargin = 0.02f;

// Range of the output coordinate p over the band t ∈ [t0, t1] of an ellipse whose section at
// fixed t is p ∈ slope·t ± √(s − q t²) (see CutoffEllipse). The section's upper end is
// concave in t, so over a band its maximum is the ellipse's extreme point (p = p_extent at
// t = t_at_p_max) when that lies in the band, otherwise the larger end value; likewise the
// minimum (−p_extent at −t_at_p_max).
bool RangeOverBand(float slope, float s, float q, float p_extent, float t_extent, float t_at_p_max,
                   float t0, float t1, float* p_min, float* p_max) {
  t0 = std::max(t0, -t_extent);
  t1 = std::min(t1, t_extent);
  if (!(t0 <= t1)) return false;
  const float h0 = std::sqrt(std::max(0.0f, s - q * t0 * t0));
  const float h1 = std::sqrt(std::max(0.0f, s - q * t1 * t1));
  const float c0 = slope * t0, c1 = slope * t1;
  *p_max = (t0 <= t_at_p_max && t_at_p_max <= t1) ? p_extent : std::max(c0 + h0, c1 + h1);
  *p_min = (t0 <= -t_at_p_max && -t_at_p_max <= t1) ? -p_extent : std::min(c0 - h0, c1 - h1);
  return true;
}

// x clamped to [lo, hi] and converted (no overflow for huge or infinite x).
int ClampToInt(float x, int lo, int hi) {
  if (!(x > static_cast<float>(lo))) return lo;
  if (x >= static_cast<float>(hi)) return hi;
  return static_cast<int>(x);
}

// Depth as an unsigned key with the same order (IEEE bits, sign handled).
std::uint32_t DepthKey(float depth) {
  const auto bits = std::bit_cast<std::uint32_t>(depth);
  return (bits & 0x80000000u) != 0 ? ~bits : (bits | 0x80000000u);
}

}  // namespace

CutoffEllipse MakeCutoffEllipse(float conic_a, float conic_b, float conic_c, float opacity,
                                float min_alpha) {
  CutoffEllipse e;
  e.a = conic_a;
  e.b = conic_b;
  e.c = conic_c;
  e.det = conic_a * conic_c - conic_b * conic_b;
  if (!(min_alpha > 0.0f) || !(opacity >= min_alpha)) return e;
  if (!(conic_a > 0.0f && conic_c > 0.0f && e.det > 0.0f) || !std::isfinite(e.det)) return e;
  // o·G ≥ min_alpha ⇔ ½(A x² + 2B x y + C y²) ≤ ln(o / min_alpha).
  e.s = 2.0f * std::log(opacity / min_alpha) * kLevelInflation + kLevelMargin;
  const float inv_a = 1.0f / conic_a, inv_c = 1.0f / conic_c, inv_det = 1.0f / e.det;
  e.half_width = std::sqrt(e.s * conic_c * inv_det);
  e.half_height = std::sqrt(e.s * conic_a * inv_det);
  // A(x + B y / A)² = s − det y² / A for the section at fixed y (and symmetrically).
  e.x_slope = -conic_b * inv_a;
  e.x_s = e.s * inv_a;
  e.x_q = e.det * inv_a * inv_a;
  e.y_at_x_max = -conic_b * e.half_width * inv_c;
  e.y_slope = -conic_b * inv_c;
  e.y_s = e.s * inv_c;
  e.y_q = e.det * inv_c * inv_c;
  e.x_at_y_max = -conic_b * e.half_height * inv_a;
  e.bounded = std::isfinite(e.half_width) && std::isfinite(e.half_height) && std::isfinite(e.x_q) &&
              std::isfinite(e.y_q);
  return e;
}

bool EllipseXRangeOverBand(const CutoffEllipse& e, float y0, float y1, float* x_min, float* x_max) {
  if (!e.bounded) {
    *x_min = -std::numeric_limits<float>::infinity();
    *x_max = std::numeric_limits<float>::infinity();
    return y0 <= y1;
  }
  return RangeOverBand(e.x_slope, e.x_s, e.x_q, e.half_width, e.half_height, e.y_at_x_max, y0, y1,
                       x_min, x_max);
}

bool EllipseYRangeOverBand(const CutoffEllipse& e, float x0, float x1, float* y_min, float* y_max) {
  if (!e.bounded) {
    *y_min = -std::numeric_limits<float>::infinity();
    *y_max = std::numeric_limits<float>::infinity();
    return x0 <= x1;
  }
  return RangeOverBand(e.y_slope, e.y_s, e.y_q, e.half_height, e.half_width, e.x_at_y_max, x0, x1,
                       y_min, y_max);
}

// Visits (tile, span) for every tile whose part of the footprint can hold a contributing
// pixel: per tile row, the ellipse's x extent over the row band gives the tiles and the
// columns; per tile, the y extent over its columns gives the rows.
template <class Visit>
void TileBinning::ForEachTileOf(const Footprint& f, Visit&& visit) const {
  const int tx_lo = f.x_lo / kTileSize, ty_lo = f.y_lo / kTileSize;
  if (tx_lo == f.x_hi / kTileSize && ty_lo == f.y_hi / kTileSize) {
    // Inside one tile (most small Gaussians): the footprint itself is the span.
    TileSpan span;
    span.x_begin = static_cast<std::uint8_t>(f.x_lo - tx_lo * kTileSize);
    span.x_end = static_cast<std::uint8_t>(f.x_hi + 1 - tx_lo * kTileSize);
    span.y_begin = static_cast<std::uint8_t>(f.y_lo - ty_lo * kTileSize);
    span.y_end = static_cast<std::uint8_t>(f.y_hi + 1 - ty_lo * kTileSize);
    visit(ty_lo * tiles_x_ + tx_lo, span);
    return;
  }
  for (int ty = f.y_lo / kTileSize; ty <= f.y_hi / kTileSize; ++ty) {
    const int row0 = std::max(f.y_lo, ty * kTileSize);
    const int row1 = std::min(f.y_hi, ty * kTileSize + kTileSize - 1);
    float x_min, x_max;
    if (!EllipseXRangeOverBand(f.ellipse, static_cast<float>(row0) - f.v,
                               static_cast<float>(row1) - f.v, &x_min, &x_max)) {
      continue;
    }
    const int col0 = ClampToInt(std::ceil(f.u + x_min), f.x_lo, f.x_hi + 1);
    const int col1 = ClampToInt(std::floor(f.u + x_max), f.x_lo - 1, f.x_hi);
    if (col0 > col1) continue;
    for (int tx = col0 / kTileSize; tx <= col1 / kTileSize; ++tx) {
      const int c0 = std::max(col0, tx * kTileSize);
      const int c1 = std::min(col1, tx * kTileSize + kTileSize - 1);
      float y_min, y_max;
      if (!EllipseYRangeOverBand(f.ellipse, static_cast<float>(c0) - f.u,
                                 static_cast<float>(c1) - f.u, &y_min, &y_max)) {
        continue;
      }
      const int r0 = ClampToInt(std::ceil(f.v + y_min), row0, row1 + 1);
      const int r1 = ClampToInt(std::floor(f.v + y_max), row0 - 1, row1);
      if (r0 > r1) continue;
      TileSpan span;
      span.x_begin = static_cast<std::uint8_t>(c0 - tx * kTileSize);
      span.x_end = static_cast<std::uint8_t>(c1 + 1 - tx * kTileSize);
      span.y_begin = static_cast<std::uint8_t>(r0 - ty * kTileSize);
      span.y_end = static_cast<std::uint8_t>(r1 + 1 - ty * kTileSize);
      visit(ty * tiles_x_ + tx, span);
    }
  }
}

// (The parallel loops' lambdas capture at most two references, which std::function stores
// without allocating.)
void TileBinning::ComputeFootprints(const ProjectedGaussians& g, ThreadPool* pool) {
  footprints_.resize(static_cast<std::size_t>(num_gaussians_));
  const auto compute = [this, &g](int begin, int end) {
    const float min_alpha = min_alpha_;
    const auto max_x = static_cast<float>(width_ - 1);
    const auto max_y = static_cast<float>(height_ - 1);
    for (int i = begin; i < end; ++i) {
      Footprint& f = footprints_[i];
      f = Footprint{};
      const int rx = g.radius[2 * i], ry = g.radius[2 * i + 1];
      const float u = g.mean2d[2 * i], v = g.mean2d[2 * i + 1];
      // α = min(max_alpha, o·G) ≤ o, so o < min_alpha never contributes.
      if (rx <= 0 || ry <= 0 || !(g.opacity[i] >= min_alpha)) continue;
      if (!std::isfinite(u) || !std::isfinite(v)) continue;
      f.u = u;
      f.v = v;
      f.ellipse = MakeCutoffEllipse(g.conic[3 * i], g.conic[3 * i + 1], g.conic[3 * i + 2],
                                    g.opacity[i], min_alpha);
      // The box (exact, part of the rule) clipped by the ellipse's extent and the image.
      float x_lo = std::ceil(u - static_cast<float>(rx));
      float x_hi = std::floor(u + static_cast<float>(rx));
      float y_lo = std::ceil(v - static_cast<float>(ry));
      float y_hi = std::floor(v + static_cast<float>(ry));
      if (f.ellipse.bounded) {
        x_lo = std::max(x_lo, std::ceil(u - f.ellipse.half_width));
        x_hi = std::min(x_hi, std::floor(u + f.ellipse.half_width));
        y_lo = std::max(y_lo, std::ceil(v - f.ellipse.half_height));
        y_hi = std::min(y_hi, std::floor(v + f.ellipse.half_height));
      }
      x_lo = std::max(x_lo, 0.0f);
      y_lo = std::max(y_lo, 0.0f);
      x_hi = std::min(x_hi, max_x);
      y_hi = std::min(y_hi, max_y);
      if (!(x_lo <= x_hi && y_lo <= y_hi)) continue;
      f.x_lo = static_cast<int>(x_lo);
      f.x_hi = static_cast<int>(x_hi);
      f.y_lo = static_cast<int>(y_lo);
      f.y_hi = static_cast<int>(y_hi);
    }
  };
  if (pool != nullptr) {
    pool->ParallelFor(0, num_gaussians_, 4096, compute);
  } else {
    compute(0, num_gaussians_);
  }
}

// Stable LSD radix sort of the visible Gaussians by depth key, 8 bits per pass; the ids
// start in index order, so equal depths stay ordered by index.
void TileBinning::SortVisibleByDepth(const ProjectedGaussians& g) {
  ranked_ids_.clear();
  sort_keys_.clear();
  for (int i = 0; i < num_gaussians_; ++i) {
    if (footprints_[i].empty()) continue;
    ranked_ids_.push_back(i);
    sort_keys_.push_back(DepthKey(g.depth[i]));
  }
  const std::size_t n = ranked_ids_.size();
  sort_keys_tmp_.resize(n);
  sort_ids_tmp_.resize(n);
  // Three passes of 11 bits (the counts, 8 KB, stay in L1).
  constexpr int kDigitBits = 11;
  constexpr int kBuckets = 1 << kDigitBits;
  constexpr std::uint32_t kMask = kBuckets - 1;
  std::array<std::int32_t, kBuckets + 1> count;
  for (int shift = 0; shift < 32; shift += kDigitBits) {
    count.fill(0);
    for (std::uint32_t key : sort_keys_) ++count[((key >> shift) & kMask) + 1];
    if (std::any_of(count.begin() + 1, count.end(),
                    [n](std::int32_t c) { return static_cast<std::size_t>(c) == n; })) {
      continue;  // every key has the same digit: the pass would not move anything
    }
    for (int d = 0; d < kBuckets; ++d) count[d + 1] += count[d];
    for (std::size_t k = 0; k < n; ++k) {
      const std::int32_t dst = count[(sort_keys_[k] >> shift) & kMask]++;
      sort_keys_tmp_[dst] = sort_keys_[k];
      sort_ids_tmp_[dst] = ranked_ids_[k];
    }
    sort_keys_.swap(sort_keys_tmp_);
    ranked_ids_.swap(sort_ids_tmp_);
  }
}

void TileBinning::GatherRankedFootprints(ThreadPool* pool) {
  ranked_footprints_.resize(ranked_ids_.size());
  const auto gather = [this](int begin, int end) {
    for (int r = begin; r < end; ++r) ranked_footprints_[r] = footprints_[ranked_ids_[r]];
  };
  if (pool != nullptr) {
    pool->ParallelFor(0, num_ranked(), 4096, gather);
  } else {
    gather(0, num_ranked());
  }
}

// Each chunk of ranks lists its pairs (rank order), counts them per tile, and counts each
// rank's pairs.
void TileBinning::ListInstances(ThreadPool* pool) {
  chunk_pairs_.resize(static_cast<std::size_t>(num_chunks_));
  chunk_tile_count_.assign(static_cast<std::size_t>(num_chunks_) * num_tiles(), 0);
  rank_begin_.resize(ranked_ids_.size() + 1);
  const auto list_chunk = [this](int chunk, int begin, int end) {
    std::vector<Pair>& pairs = chunk_pairs_[chunk];
    pairs.clear();
    std::int32_t* counts = chunk_tile_count_.data() + static_cast<std::size_t>(chunk) * num_tiles();
    for (int r = begin; r < end; ++r) {
      const std::size_t before = pairs.size();
      ForEachTileOf(ranked_footprints_[r], [&](int tile, TileSpan span) {
        ++counts[tile];
        pairs.push_back(Pair{r, tile, span});
      });
      rank_begin_[r + 1] = static_cast<std::int32_t>(pairs.size() - before);
    }
  };
  if (pool != nullptr) {
    pool->ForEachChunk(0, num_ranked(), num_chunks_, list_chunk);
  } else {
    for (int c = 0; c < num_chunks_; ++c) {
      list_chunk(c, ThreadPool::ChunkBegin(0, num_ranked(), num_chunks_, c),
                 ThreadPool::ChunkBegin(0, num_ranked(), num_chunks_, c + 1));
    }
  }
}

// Rank ranges (rank-major numbering), tile ranges, and each chunk's first position inside
// every tile (chunks in rank order, so every tile's list stays in rank order).
void TileBinning::ComputeRanges() {
  const int tiles = num_tiles();
  rank_begin_[0] = 0;
  for (int r = 0; r < num_ranked(); ++r) rank_begin_[r + 1] += rank_begin_[r];
  chunk_rank_begin_.resize(static_cast<std::size_t>(num_chunks_));
  std::int32_t pairs = 0;
  for (int c = 0; c < num_chunks_; ++c) {
    chunk_rank_begin_[c] = pairs;
    pairs += static_cast<std::int32_t>(chunk_pairs_[c].size());
  }
  tile_begin_.resize(static_cast<std::size_t>(tiles) + 1);
  std::int32_t total = 0;
  for (int t = 0; t < tiles; ++t) {
    tile_begin_[t] = total;
    for (int c = 0; c < num_chunks_; ++c) {
      std::int32_t& count = chunk_tile_count_[static_cast<std::size_t>(c) * tiles + t];
      const std::int32_t n = count;
      count = total;
      total += n;
    }
  }
  tile_begin_[tiles] = total;
}

void TileBinning::ScatterInstances(ThreadPool* pool) {
  const int tiles = num_tiles();
  instances_.resize(static_cast<std::size_t>(tile_begin_[tiles]));
  rank_instances_.resize(instances_.size());
  const auto scatter_chunk = [&](int chunk) {
    std::int32_t* cursor = chunk_tile_count_.data() + static_cast<std::size_t>(chunk) * tiles;
    std::int32_t rank_major = chunk_rank_begin_[chunk];
    for (const Pair& pair : chunk_pairs_[chunk]) {
      const std::int32_t position = cursor[pair.tile]++;
      instances_[position] = TileInstance{pair.rank, pair.span};
      rank_instances_[rank_major++] = position;
    }
  };
  if (pool != nullptr) {
    pool->ForEachChunk(0, num_chunks_, num_chunks_,
                       [&](int chunk, int, int) { scatter_chunk(chunk); });
  } else {
    for (int c = 0; c < num_chunks_; ++c) scatter_chunk(c);
  }
}

void TileBinning::Build(const ProjectedGaussians& gaussians, float min_alpha, ThreadPool* pool) {
  width_ = gaussians.width;
  height_ = gaussians.height;
  tiles_x_ = (std::max(width_, 0) + kTileSize - 1) / kTileSize;
  tiles_y_ = (std::max(height_, 0) + kTileSize - 1) / kTileSize;
  num_gaussians_ = gaussians.size();
  // Chunk boundaries only decide which thread writes what; the result is the same for any.
  num_chunks_ = pool != nullptr ? 4 * pool->num_threads() : 1;
  min_alpha_ = min_alpha;
  ComputeFootprints(gaussians, pool);
  SortVisibleByDepth(gaussians);
  GatherRankedFootprints(pool);
  ListInstances(pool);
  ComputeRanges();
  ScatterInstances(pool);
}

}  // namespace mgso::splat
