#pragma once
// Tile binning for the rasterizer: which Gaussians can touch which 16×16 pixel tile, in
// front-to-back order.
//
// Support of a Gaussian. A visible Gaussian (radius r_x > 0 and r_y > 0) can only cover the
// pixels of its box, columns ⌈u − r_x⌉ … ⌊u + r_x⌋ and rows ⌈v − r_y⌉ … ⌊v + r_y⌋ (float
// arithmetic, integer pixel centres). This box test is part of the compositing rule (the
// rasterizer and the reference rasterizer both apply it per pixel), so the result does not
// depend on the tiling. Inside the box a pixel can only receive α ≥ min_alpha where
// o·G ≥ min_alpha, i.e. inside the cut-off ellipse A x² + 2B x y + C y² ≤ 2 ln(o / min_alpha)
// (x, y the offset from the mean; conics that are not positive definite are limited by the
// box only). The binning clips the box with a slightly inflated copy of that ellipse: this
// only drops pixels that would be skipped anyway, so it is exact. Gaussians with
// o < min_alpha never contribute and are not binned.
//
// Layout. Visible Gaussians get a depth rank (front to back, ties by index). Every (tile,
// Gaussian) pair is an instance; the instances of one tile are contiguous in one flat array
// (tile t's start at TileBegin(t)), in rank order, and each carries the pixel span of the
// tile it can reach (for the rasterizer's loops). InstancesOf(r) lists the flat positions of
// rank r's instances in a fixed order: the backward pass writes one gradient per instance
// (sequentially, tile by tile) and sums each Gaussian's in that order, which is
// deterministic.
//
// Build is parallel (per-Gaussian footprints; a stable radix sort by depth; each chunk of
// ranks lists its (tile, span) pairs and counts them per tile; prefix sums; then each chunk
// scatters its pairs into its own part of every tile's range), and its result is the same
// for any thread count. Buffers are reused: after warm-up a Build of a scene of
// the same size allocates nothing.

#include <cstdint>
#include <span>
#include <vector>

#include "mgso/splat/projected.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {

inline constexpr int kTileSize = 16;

// The pixels of one tile an instance can reach, in tile-local coordinates: columns
// [x_begin, x_end) and rows [y_begin, y_end), all within [0, 16].
struct TileSpan {
  std::uint8_t x_begin = 0;
  std::uint8_t x_end = 0;
  std::uint8_t y_begin = 0;
  std::uint8_t y_end = 0;
};

struct TileInstance {
  std::int32_t rank = 0;  // depth rank of the Gaussian
  TileSpan span;
};

// The cut-off ellipse A x² + 2B x y + C y² ≤ s of one Gaussian, with x, y the offset of a
// point from the mean. `bounded` is false for conics that are not positive definite (then
// only the box limits the support).
struct CutoffEllipse {
  bool bounded = false;
  float a = 0.0f, b = 0.0f, c = 0.0f;  // the conic (A, B, C)
  float s = 0.0f;                      // the level
  float det = 0.0f;                    // AC − B²
  float half_width = 0.0f;             // max |x| on the ellipse: √(s C / det)
  float half_height = 0.0f;            // max |y| on the ellipse: √(s A / det)
  // Precomputed for the band ranges (no division there): for fixed y the section is
  // x ∈ x_slope·y ± √(x_s − x_q y²), x_slope = −B/A, x_s = s/A, x_q = det/A²; the rightmost
  // point has y = y_at_x_max = −B·half_width/C. The same with x and y swapped.
  float x_slope = 0.0f, x_s = 0.0f, x_q = 0.0f, y_at_x_max = 0.0f;
  float y_slope = 0.0f, y_s = 0.0f, y_q = 0.0f, x_at_y_max = 0.0f;
};

// The inflated cut-off ellipse (see the header comment) of a Gaussian with the given conic
// and opacity; `bounded` is false when min_alpha ≤ 0 or the conic is not positive definite.
CutoffEllipse MakeCutoffEllipse(float conic_a, float conic_b, float conic_c, float opacity,
                                float min_alpha);

// The x extent [*x_min, *x_max] of the part of the ellipse with y in [y0, y1]; false when
// that part is empty. Conservative up to float rounding (the level is inflated).
bool EllipseXRangeOverBand(const CutoffEllipse& e, float y0, float y1, float* x_min, float* x_max);
// The same with the roles of x and y swapped.
bool EllipseYRangeOverBand(const CutoffEllipse& e, float x0, float x1, float* y_min, float* y_max);

class TileBinning {
 public:
  // Bins the Gaussians for an image of gaussians.width × gaussians.height pixels. `pool` may
  // be null (single-threaded).
  void Build(const ProjectedGaussians& gaussians, float min_alpha, ThreadPool* pool);

  int width() const { return width_; }
  int height() const { return height_; }
  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  int num_tiles() const { return tiles_x_ * tiles_y_; }
  // Number of Gaussians that were binned into at least one tile.
  int num_ranked() const { return static_cast<int>(ranked_ids_.size()); }
  int num_instances() const { return static_cast<int>(instances_.size()); }
  // The number of Gaussians of the ProjectedGaussians this binning was built from.
  int num_gaussians() const { return num_gaussians_; }

  // The instances of tile t = ty · tiles_x + tx, front to back, and the flat position of
  // the first.
  std::span<const TileInstance> Tile(int tile) const {
    return {instances_.data() + tile_begin_[tile],
            static_cast<std::size_t>(tile_begin_[tile + 1] - tile_begin_[tile])};
  }
  std::int32_t TileBegin(int tile) const { return tile_begin_[tile]; }
  // The Gaussian index of each depth rank (front to back).  [num_ranked]
  std::span<const std::int32_t> ranked_ids() const { return ranked_ids_; }
  // Flat positions of the instances of depth rank r (tile order of the enumeration).
  std::span<const std::int32_t> InstancesOf(int rank) const {
    return {rank_instances_.data() + rank_begin_[rank],
            static_cast<std::size_t>(rank_begin_[rank + 1] - rank_begin_[rank])};
  }

 private:
  // Per Gaussian (index order): where it can contribute.
  struct Footprint {
    float u = 0.0f, v = 0.0f;
    CutoffEllipse ellipse;
    int x_lo = 0, x_hi = -1, y_lo = 0, y_hi = -1;  // inclusive pixel bounds; empty if lo > hi
    bool empty() const { return x_lo > x_hi || y_lo > y_hi; }
  };
  template <class Visit>
  void ForEachTileOf(const Footprint& f, Visit&& visit) const;

  void ComputeFootprints(const ProjectedGaussians& gaussians, ThreadPool* pool);
  void SortVisibleByDepth(const ProjectedGaussians& gaussians);
  void GatherRankedFootprints(ThreadPool* pool);
  void ListInstances(ThreadPool* pool);
  void ComputeRanges();
  void ScatterInstances(ThreadPool* pool);

  // A (tile, Gaussian) pair as listed by a chunk of ranks, in rank order.
  struct Pair {
    std::int32_t rank;
    std::int32_t tile;
    TileSpan span;
  };

  int width_ = 0, height_ = 0, tiles_x_ = 0, tiles_y_ = 0, num_gaussians_ = 0;
  int num_chunks_ = 1;
  float min_alpha_ = 0.0f;
  std::vector<Footprint> footprints_;           // [N]
  std::vector<Footprint> ranked_footprints_;    // [V] in rank order (sequential reads later)
  std::vector<std::uint32_t> sort_keys_;        // [V] scratch for the radix sort
  std::vector<std::uint32_t> sort_keys_tmp_;    // [V]
  std::vector<std::int32_t> sort_ids_tmp_;      // [V]
  std::vector<std::int32_t> ranked_ids_;        // [V]
  std::vector<std::int32_t> rank_begin_;        // [V + 1] into rank_instances_
  std::vector<std::int32_t> rank_instances_;    // [M] flat positions, rank-major
  std::vector<std::vector<Pair>> chunk_pairs_;  // [chunks][pairs of the chunk]
  std::vector<std::int32_t> chunk_rank_begin_;  // [chunks] first rank-major index of each
  std::vector<std::int32_t> chunk_tile_count_;  // [chunks, tiles] then each chunk's write cursor
  std::vector<std::int32_t> tile_begin_;        // [tiles + 1]
  std::vector<TileInstance> instances_;         // [M]
};

}  // namespace mgso::splat
