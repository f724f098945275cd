#include "mgso/odometry/front_end/pixel_selector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "mgso/util/error.h"
#include "mgso/util/options.h"
#include "mgso/util/random.h"

namespace mgso::odometry {
namespace {

// Independent streams for the cell directions of each potential and for the subsampling.
constexpr std::uint64_t kDirectionStream = 0x6a09e667f3bcc909ULL;
constexpr std::uint64_t kSubsampleStream = 0xbb67ae8584caa73bULL;

std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
  SplitMix64 mix(seed ^ stream);
  mix.Next();
  return mix.Next() ^ (index * 0x9e3779b97f4a7c15ULL);
}

// The 16 axes at angles k·π/16: |∇I·d| is the same for d and −d, so 16 distinct axes.
struct Directions {
  std::array<float, 16> x;
  std::array<float, 16> y;
};

Directions MakeDirections() {
  Directions d{};
  for (int k = 0; k < 16; ++k) {
    const double angle = k * std::numbers::pi / 16.0;
    d.x[k] = static_cast<float>(std::cos(angle));
    d.y[k] = static_cast<float>(std::sin(angle));
  }
  return d;
}

const Directions kDirections = MakeDirections();

int CeilDiv(int a, int b) { return (a + b - 1) / b; }

// Running arg-max of a positive score over the candidates of one cell (index −1: none).
struct Best {
  int index = -1;
  float value = 0.0f;
  void Offer(const Best& other) {
    if (other.index >= 0 && other.value > value) *this = other;
  }
};

// A pot×pot cell clipped to the selectable area; end coordinates exclusive.
struct CellRange {
  int x_begin;
  int x_end;
  int y_begin;
  int y_end;
};

// The level-0 data every scan reads: gradients for the direction test, block lookup.
struct BaseLevel {
  const ImageGradF* image;
  int block_size;
  const int* column_block;  // [w]
  int blocks_x;
};

// The test of one pyramid level: its |∇I|², compared with a scaled block threshold.
struct LevelTest {
  const float* squared_gradient = nullptr;  // [h_l, w_l]
  int width = 0;                            // w_l
  const float* threshold = nullptr;         // [blocks]
};

// Arg-max of |∇I·d| (level-0 gradient) over the cell's pixels whose level-kShift |∇I|²
// beats their block's threshold; the first such pixel wins ties. Best::value is the score
// |∇I·d| + 1 (0 for a pixel that fails), computed without a branch: the threshold test is
// unpredictable in textured areas, and compilers turn a ?: here into a branch.
template <int kShift>
Best ScanCell(const BaseLevel& base, const LevelTest& level, const CellRange& cell, int direction) {
  const float dx = kDirections.x[direction];
  const float dy = kDirections.y[direction];
  const int w = base.image->width();
  Best best;
  for (int y = cell.y_begin; y < cell.y_end; ++y) {
    const float* grad_row = base.image->row(y);
    const float* g_row =
        level.squared_gradient + static_cast<std::size_t>(y >> kShift) * level.width;
    const float* th_row =
        level.threshold + static_cast<std::size_t>(y / base.block_size) * base.blocks_x;
    for (int x = cell.x_begin; x < cell.x_end; ++x) {
      const float along = std::abs(grad_row[3 * x + 1] * dx + grad_row[3 * x + 2] * dy);
      const float pass = static_cast<float>(g_row[x >> kShift] > th_row[base.column_block[x]]);
      const float score = pass * (along + 1.0f);
      if (score > best.value) {
        best.value = score;
        best.index = y * w + x;
      }
    }
  }
  return best;
}

}  // namespace

void PixelSelectorOptions::Validate(std::string_view at) const {
  Require(block_size >= 1, at, "block_size", "must be at least 1");
  Require(hist_cut >= 0.0 && hist_cut <= 1.0, at, "hist_cut", "must be in [0, 1]");
  Require(std::isfinite(hist_add) && hist_add >= 0.0, at, "hist_add", "must be finite and >= 0");
  Require(max_gradient_bin >= 1 && max_gradient_bin <= 255, at, "max_gradient_bin",
          "must be in [1, 255]");
  Require(std::isfinite(level_downweight) && level_downweight > 0.0, at, "level_downweight",
          "must be finite and > 0");
  Require(initial_potential >= 1, at, "initial_potential", "must be at least 1");
  Require(border >= 0, at, "border", "must be >= 0");
  Require(min_fraction > 0.0 && min_fraction <= 1.0, at, "min_fraction", "must be in (0, 1]");
  Require(std::isfinite(max_fraction) && max_fraction >= 1.0, at, "max_fraction",
          "must be finite and >= 1");
  Require(max_reruns >= 0, at, "max_reruns", "must be >= 0");
}

PixelSelector::PixelSelector(Options options)
    : options_(options),
      potential_(options.initial_potential),
      last_potential_(options.initial_potential) {
  options_.Validate();
  // bin_of_floor_[i] = min(floor(sqrt(i)), max_bin) for i < (max_bin + 1)², exact in integers.
  const int max_bin = options_.max_gradient_bin;
  bin_of_floor_.resize(static_cast<std::size_t>(max_bin + 1) * (max_bin + 1));
  for (int k = 0; k <= max_bin; ++k) {
    for (int i = k * k; i < (k + 1) * (k + 1); ++i) bin_of_floor_[i] = static_cast<std::uint8_t>(k);
  }
}

ImageF PixelSelector::BlockThresholds(const FramePyramid& frame) const {
  MGSO_CHECK(frame.num_levels() >= 1, "empty frame pyramid");
  ImageF thresholds;
  ComputeThresholds(frame.squared_gradients[0], &thresholds);
  return thresholds;
}

void PixelSelector::ComputeThresholds(const ImageF& squared_gradient, ImageF* thresholds) const {
  const int w = squared_gradient.width();
  const int h = squared_gradient.height();
  const int bs = options_.block_size;
  const int blocks_x = CeilDiv(w, bs);
  const int blocks_y = CeilDiv(h, bs);
  const int max_bin = options_.max_gradient_bin;
  const int num_bins = max_bin + 1;
  const float max_table_f = static_cast<float>(bin_of_floor_.size() - 1);

  // Raw per-block thresholds; a negative value marks a block without valid pixels.
  std::vector<float> raw(static_cast<std::size_t>(blocks_x) * blocks_y, -1.0f);
  constexpr int kSubHistograms = 4;
  std::vector<int> histograms(static_cast<std::size_t>(blocks_x) * kSubHistograms * num_bins);
  std::vector<int> counts(blocks_x);
  std::vector<std::uint8_t> row_bins(w);
  for (int by = 0; by < blocks_y; ++by) {
    std::fill(histograms.begin(), histograms.end(), 0);
    std::fill(counts.begin(), counts.end(), 0);
    // As DSO, the one-pixel image border (zero gradient by construction) is not counted.
    const int y_begin = std::max(by * bs, 1);
    const int y_end = std::min((by + 1) * bs, h - 1);
    for (int y = y_begin; y < y_end; ++y) {
      // int(|∇I|) clipped at max_bin without a square root: floor(sqrt(g)) =
      // floor(sqrt(floor(g))), so a table indexed by int(g) gives the bin.
      const float* row = squared_gradient.row(y);
      for (int x = 0; x < w; ++x) {
        // std::max(0, NaN) is 0; min/max (not branches) keep the loop branch-free.
        const float clipped = std::min(std::max(0.0f, row[x]), max_table_f);
        row_bins[x] = bin_of_floor_[static_cast<int>(clipped)];
      }
      for (int bx = 0; bx < blocks_x; ++bx) {
        const int x_begin = std::max(bx * bs, 1);
        const int x_end = std::min((bx + 1) * bs, w - 1);
        if (x_begin >= x_end) continue;
        // Four interleaved sub-histograms: neighbouring pixels often share a bin, and four
        // independent counters avoid a store-to-load chain on one of them.
        int* hist = histograms.data() + static_cast<std::size_t>(bx) * kSubHistograms * num_bins;
        int x = x_begin;
        for (; x + kSubHistograms <= x_end; x += kSubHistograms) {
          for (int k = 0; k < kSubHistograms; ++k) ++hist[k * num_bins + row_bins[x + k]];
        }
        for (; x < x_end; ++x) ++hist[row_bins[x]];
        counts[bx] += x_end - x_begin;
      }
    }
    for (int bx = 0; bx < blocks_x; ++bx) {
      if (counts[bx] == 0) continue;
      int* hist = histograms.data() + static_cast<std::size_t>(bx) * kSubHistograms * num_bins;
      for (int k = 1; k < kSubHistograms; ++k) {
        for (int i = 0; i < num_bins; ++i) hist[i] += hist[k * num_bins + i];
      }
      // DSO's computeHistQuantil: the first bin whose cumulative count exceeds
      // count·cut + 0.5. Capped at count − 0.5 so that a tiny partial block (DSO has none)
      // gets its largest bin rather than max_bin.
      double remaining = std::min(counts[bx] * options_.hist_cut + 0.5, counts[bx] - 0.5);
      int bin = max_bin;
      for (int i = 0; i < num_bins; ++i) {
        remaining -= hist[i];
        if (remaining < 0.0) {
          bin = i;
          break;
        }
      }
      raw[static_cast<std::size_t>(by) * blocks_x + bx] =
          static_cast<float>(bin + options_.hist_add);
    }
  }

  if (!thresholds->SameSize(blocks_x, blocks_y)) *thresholds = ImageF(blocks_x, blocks_y);
  const float fallback = static_cast<float>(max_bin + options_.hist_add);
  for (int by = 0; by < blocks_y; ++by) {
    for (int bx = 0; bx < blocks_x; ++bx) {
      float sum = 0.0f;
      int num = 0;
      for (int ny = std::max(by - 1, 0); ny <= std::min(by + 1, blocks_y - 1); ++ny) {
        for (int nx = std::max(bx - 1, 0); nx <= std::min(bx + 1, blocks_x - 1); ++nx) {
          const float t = raw[static_cast<std::size_t>(ny) * blocks_x + nx];
          if (t < 0.0f) continue;
          sum += t;
          ++num;
        }
      }
      const float smoothed = num > 0 ? sum / static_cast<float>(num) : fallback;
      (*thresholds)(bx, by) = smoothed * smoothed;
    }
  }
}

int PixelSelector::SelectWithPotential(const FramePyramid& frame, int pot) {
  const int w = frame.width(0);
  const int h = frame.height(0);
  std::fill(map_.begin(), map_.end(), std::uint8_t{0});

  const int b = options_.border;
  const int x_lo = b;
  const int x_hi = w - 1 - b;  // inclusive
  const int y_lo = b;
  const int y_hi = h - 1 - b;
  if (x_lo > x_hi || y_lo > y_hi) return 0;

  // DSO reads level 1 at (int)(x·0.5 + 0.25) and level 2 at (int)(x·0.25 + 0.125): for
  // integer x ≥ 0 these are x >> 1 and x >> 2. A level is used only if every index is inside.
  const bool use_level1 =
      frame.num_levels() > 1 && (x_hi >> 1) < frame.width(1) && (y_hi >> 1) < frame.height(1);
  const bool use_level2 = use_level1 && frame.num_levels() > 2 && (x_hi >> 2) < frame.width(2) &&
                          (y_hi >> 2) < frame.height(2);
  const std::size_t num_blocks = thresholds_.num_pixels();
  const BaseLevel base{&frame.images[0], options_.block_size, column_block_.data(),
                       thresholds_.width()};
  LevelTest levels[3];
  for (int l = 0; l < 3; ++l) {
    if (l > 0 && !(l == 1 ? use_level1 : use_level2)) continue;
    levels[l] = {frame.squared_gradients[l].data(), frame.width(l),
                 scaled_thresholds_.data() + l * num_blocks};
  }

  SplitMix64 rng(StreamSeed(options_.seed, kDirectionStream, static_cast<std::uint64_t>(pot)));
  int count = 0;
  const int step4 = 4 * pot;
  const int step2 = 2 * pot;
  // Cells start on the grid from (0, 0), as DSO; the border only removes candidates.
  for (int y4 = 0; y4 <= y_hi; y4 += step4) {
    if (y4 + step4 <= y_lo) continue;
    for (int x4 = 0; x4 <= x_hi; x4 += step4) {
      if (x4 + step4 <= x_lo) continue;
      // One draw gives the 16 pot cells' directions, another the 2pot and 4pot cells'.
      const std::uint64_t bits1 = rng.Next();
      const std::uint64_t bits24 = rng.Next();
      Best best4;
      bool cancel4 = false;  // a type-1 or type-2 candidate exists in this 4pot cell
      const int d4 = static_cast<int>(bits24 & 15);
      for (int y2 = y4; y2 < std::min(y4 + step4, y_hi + 1); y2 += step2) {
        for (int x2 = x4; x2 < std::min(x4 + step4, x_hi + 1); x2 += step2) {
          const int cell2 = ((y2 - y4) / step2) * 2 + (x2 - x4) / step2;
          const int d2 = static_cast<int>((bits24 >> (4 + 4 * cell2)) & 15);
          Best best2;
          bool cancel2 = false;  // a type-1 candidate exists in this 2pot cell
          for (int y1 = y2; y1 < std::min(y2 + step2, y_hi + 1); y1 += pot) {
            for (int x1 = x2; x1 < std::min(x2 + step2, x_hi + 1); x1 += pot) {
              const int cell1 = ((y1 - y4) / pot) * 4 + (x1 - x4) / pot;
              const int d1 = static_cast<int>((bits1 >> (4 * cell1)) & 15);
              const CellRange cell{std::max(x1, x_lo), std::min(x1 + pot, x_hi + 1),
                                   std::max(y1, y_lo), std::min(y1 + pot, y_hi + 1)};
              if (cell.x_begin >= cell.x_end || cell.y_begin >= cell.y_end) continue;
              const Best best1 = ScanCell<0>(base, levels[0], cell, d1);
              if (best1.index >= 0) {
                map_[best1.index] = 1;
                ++count;
                // A type-1 candidate cancels the coarser candidates of the enclosing cells.
                cancel2 = true;
                cancel4 = true;
              } else if (!cancel2 && use_level1) {
                const Best level1 = ScanCell<1>(base, levels[1], cell, d2);
                if (level1.index >= 0) {
                  best2.Offer(level1);
                  cancel4 = true;
                } else if (!cancel4 && use_level2) {
                  const Best level2 = ScanCell<2>(base, levels[2], cell, d4);
                  best4.Offer(level2);
                }
              }
            }
          }
          if (!cancel2 && best2.index >= 0) {
            map_[best2.index] = 2;
            ++count;
          }
        }
      }
      if (!cancel4 && best4.index >= 0) {
        map_[best4.index] = 4;
        ++count;
      }
    }
  }
  return count;
}

std::vector<SelectedPixel> PixelSelector::Select(const FramePyramid& frame, int target,
                                                 float threshold_factor) {
  if (target < 1) {
    throw InputError("pixel selection target", "must be at least 1, got " + std::to_string(target));
  }
  if (!(std::isfinite(threshold_factor) && threshold_factor > 0.0f)) {
    throw InputError("pixel selection threshold factor", "must be finite and > 0");
  }
  MGSO_CHECK(frame.num_levels() >= 1 && frame.squared_gradients.size() == frame.images.size() &&
                 frame.squared_gradients[0].SameSize(frame.images[0]),
             "inconsistent frame pyramid");
  const int w = frame.width(0);
  const int h = frame.height(0);
  ComputeThresholds(frame.squared_gradients[0], &thresholds_);
  map_.resize(static_cast<std::size_t>(w) * h);
  // Thresholds per block, scaled once: TH·f, dw·TH·f, dw³·TH·f (DSO's pixelTH0/1/2).
  const std::size_t num_blocks = thresholds_.num_pixels();
  const float dw = static_cast<float>(options_.level_downweight);
  scaled_thresholds_.resize(3 * num_blocks);
  for (std::size_t i = 0; i < num_blocks; ++i) {
    const float t = thresholds_.data()[i] * threshold_factor;
    scaled_thresholds_[i] = t;
    scaled_thresholds_[num_blocks + i] = t * dw;
    scaled_thresholds_[2 * num_blocks + i] = t * dw * dw * dw;
  }
  // Column → block column, so that the inner loop needs no division.
  column_block_.resize(w);
  for (int x = 0; x < w; ++x) column_block_[x] = x / options_.block_size;

  // makeMaps: the count behaves like K / (pot + 1)², so ideal = sqrt(K / target) − 1.
  int pot = potential_;
  int have = 0;
  int ideal = pot;
  for (int run = 0;; ++run) {
    have = SelectWithPotential(frame, pot);
    const double k = static_cast<double>(have) * (pot + 1) * (pot + 1);
    ideal = std::max(1, static_cast<int>(std::sqrt(k / target) - 1.0));
    if (run < options_.max_reruns) {
      if (have < options_.min_fraction * target && pot > 1) {
        pot = std::min(ideal, pot - 1);
        continue;
      }
      if (have > options_.max_fraction * target) {
        pot = std::max(ideal, pot + 1);
        continue;
      }
    }
    break;
  }
  last_potential_ = pot;
  last_candidates_ = have;
  potential_ = ideal;

  // Selection sampling (Knuth's Algorithm S): exactly `target` of the `have` candidates,
  // each subset equally likely, emitted in row-major order.
  const int keep = std::min(have, target);
  std::vector<SelectedPixel> selected;
  selected.reserve(keep);
  SplitMix64 rng(StreamSeed(options_.seed, kSubsampleStream, 0));
  int seen = 0;
  const std::uint8_t* map = map_.data();
  const std::size_t size = map_.size();
  for (std::size_t i = 0; i < size && static_cast<int>(selected.size()) < keep;) {
    // The map is sparse: skip eight empty pixels at a time.
    std::uint64_t word = 0;
    if (i + sizeof(word) <= size) {
      std::memcpy(&word, map + i, sizeof(word));
      if (word == 0) {
        i += sizeof(word);
        continue;
      }
    }
    if (map[i] != 0) {
      const int needed = keep - static_cast<int>(selected.size());
      const int left = have - seen;
      ++seen;
      if (needed >= left ||
          rng.Below(static_cast<std::uint64_t>(left)) < static_cast<std::uint64_t>(needed)) {
        const int index = static_cast<int>(i);
        selected.push_back({index % w, index / w, map[i]});
      }
    }
    ++i;
  }
  return selected;
}

}  // namespace mgso::odometry
