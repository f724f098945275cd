#include "mgso/splat/rasterizer.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "mgso/util/error.h"
#include "mgso/util/options.h"

// The SIMD code uses GCC/Clang vector extensions (portable, no intrinsics). Only functions
// with internal linkage take vectors, so GCC's ABI note for vectors wider than the target's
// registers (possible with MGSO_RASTER_LANES) does not apply.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace mgso::splat {
namespace {

// SIMD width: 16 float lanes with AVX-512, 8 with AVX, 4 otherwise (MGSO_RASTER_LANES
// overrides). Instances whose span lies within one half-width group of a tile row use the
// half width (on the AVX-512 development machine, where a 16-lane op costs two 8-lane ones,
// that saves the idle half for small Gaussians).
#if !defined(MGSO_RASTER_LANES)
#if defined(__AVX512F__)
#define MGSO_RASTER_LANES 16
#elif defined(__AVX__)
#define MGSO_RASTER_LANES 8
#else
#define MGSO_RASTER_LANES 4
#endif
#endif
constexpr int kLanes = MGSO_RASTER_LANES;
constexpr int kNarrowLanes = kLanes >= 8 ? kLanes / 2 : kLanes;
static_assert(kLanes == 4 || kLanes == 8 || kLanes == 16);

template <int W>
struct Simd {
  typedef float F __attribute__((vector_size(W * sizeof(float))));
  typedef std::int32_t I __attribute__((vector_size(W * sizeof(std::int32_t))));
};
template <int W>
using FloatW = typename Simd<W>::F;
template <int W>
using IntW = typename Simd<W>::I;
using FloatV = FloatW<kLanes>;
using IntV = IntW<kLanes>;

// Per instance (tile, Gaussian) gradient slot, at the instance's flat position: rgb,
// opacity, mean (u, v), conic (A, B, C), depth, AbsGS (|u|, |v|).
constexpr int kSlotValues = 12;
enum SlotIndex : int {
  kSlotR = 0,
  kSlotG,
  kSlotB,
  kSlotOpacity,
  kSlotU,
  kSlotV,
  kSlotA,
  kSlotBB,
  kSlotC,
  kSlotDepth,
  kSlotAbsU,
  kSlotAbsV
};

template <class V>
inline V Splat(float x) {
  return V{} + x;
}
template <class V>
inline V SplatInt(std::int32_t x) {
  return V{} + x;
}
template <class M, class V>
inline V Select(M mask, V a, V b) {
  return mask ? a : b;
}
inline float Max(float a, float b) { return a > b ? a : b; }
template <class F>
inline F Max(F a, float b) {
  return a > b ? a : Splat<F>(b);
}
template <class F>
inline F Min(F a, float b) {
  return a < b ? a : Splat<F>(b);
}
// |a| by clearing the sign bits (one AND; a compare and a blend otherwise).
template <class F>
inline F Abs(F a) {
  using I = decltype(a < a);
  return std::bit_cast<F>(std::bit_cast<I>(a) & 0x7fffffff);
}

template <int W>
inline IntW<W> LaneIndex() {
  IntW<W> v;
  for (int i = 0; i < W; ++i) v[i] = i;
  return v;
}

// The lane sums of n vectors at once (out[k] = Σ lanes of v[k]), as a transposed tree: each
// round adds the low and high halves of every lane group of two vectors into one vector
// with twice as many groups of half the width. log2(W) rounds and about 3(n − 1) shuffles
// and adds in all, against n·log2(W) shuffle-adds for one horizontal sum per vector: the
// backward pass's 12 gradient sums per instance were a large part of a small Gaussian's
// cost.
//
// Output lane i of a round from groups of S lanes (G = W/S groups per input): group
// og = i / (S/2) comes from x's groups (og < G) then y's, lane r = i % (S/2) of its low
// half, or of its high half.
template <int W, int S, bool kHigh>
constexpr int HalfLane(int i) {
  const int half = S / 2, groups = W / S;
  const int og = i / half, r = i % half;
  const int lane = (og % groups) * S + r + (kHigh ? half : 0);
  return og < groups ? lane : lane + W;
}
template <int W, int S, bool kHigh, std::size_t... I>
inline FloatW<W> HalfLanes(FloatW<W> x, FloatW<W> y, std::index_sequence<I...>) {
  return __builtin_shufflevector(x, y, HalfLane<W, S, kHigh>(static_cast<int>(I))...);
}
// One round on m vectors (in place); returns how many are left, ⌈m/2⌉ (an odd last one
// pairs with zeros). Vector j then holds the sums of vectors 2j and 2j + 1, in that order.
template <int W, int S>
inline int LaneSumRound(FloatW<W>* v, int m) {
  const auto lanes = std::make_index_sequence<W>{};
  for (int j = 0; 2 * j < m; ++j) {
    const FloatW<W> x = v[2 * j];
    const FloatW<W> y = 2 * j + 1 < m ? v[2 * j + 1] : FloatW<W>{};
    v[j] = HalfLanes<W, S, false>(x, y, lanes) + HalfLanes<W, S, true>(x, y, lanes);
  }
  return (m + 1) / 2;
}
// The n lane sums of v[0..n) into out[0..n); v is overwritten.
template <int W, int S = W>
inline void LaneSums(FloatW<W>* v, int num_vectors, int n, float* out) {
  if constexpr (S == 1) {
    for (int k = 0; k < n; ++k) out[k] = v[k / W][k % W];
  } else {
    LaneSums<W, S / 2>(v, LaneSumRound<W, S>(v, num_vectors), n, out);
  }
}

inline bool AnyLane(IntV mask) {
  std::int32_t any = 0;
  for (int i = 0; i < kLanes; ++i) any |= mask[i];
  return any != 0;
}

// 2^x (see FastExp2 in the header), written once for scalars and vectors. x = n + r with
// n = round(x) (exact: r = x − n has no rounding error), 2^r = 1 + r q(r) with q of degree 4
// (the coefficients of a fit of (e^y − 1)/y at Chebyshev nodes on |y| ≤ 0.35, rescaled to
// y = r ln 2; relative error 2.5e-7 in float on |r| ≤ ½), and 2ⁿ built in the exponent
// bits. Base 2 saves the multiplication by log₂e and the two-part ln 2 of a base-e
// reduction.
template <class F, class I>
inline F Exp2Core(F x) {
  constexpr float kRound = 12582912.0f;  // 1.5·2²³: t + kRound rounds t to an integer
  // bits(kRound + n) − bits(kRound) = n, so this offset gives the biased exponent n + 127.
  constexpr std::int32_t kExponentOffset = std::bit_cast<std::int32_t>(kRound) - 127;
  x = Max(x, -126.0f);  // keeps 2ⁿ normal
  const F t = x + kRound;
  const F n = t - kRound;
  const F r = x - n;
  F q = r * 1.338226371e-03f + 9.667340666e-03f;
  q = q * r + 5.550379679e-02f;
  q = q * r + 2.402233779e-01f;
  q = q * r + 6.931471825e-01f;
  const F p = q * r + 1.0f;
  return p * std::bit_cast<F>((std::bit_cast<I>(t) - kExponentOffset) << 23);
}

// Per instance: for each reached W-lane group of a tile row, the x offsets of the mean, which
// lanes are inside the span, and the power's terms that depend on x only:
//   power₂ = a dx² + b dx dy + c dy² + log₂ o = p + dy (q + c dy),
//   p = a dx² + log₂ o,  q = b dx;
// and the backward pass's 2a dx (of ∂power₂/∂u = 2a dx + b dy).
template <int W>
struct InstanceLanes {
  int part_begin = 0, part_end = 0;
  FloatW<W> dx[kTileSize / W];
  FloatW<W> p[kTileSize / W];
  FloatW<W> q[kTileSize / W];
  FloatW<W> two_a_dx[kTileSize / W];
  IntW<W> in_span[kTileSize / W];
};

template <int W>
inline InstanceLanes<W> MakeInstanceLanes(const TileSpan& span,
                                          const Rasterizer::GaussianRecord& rec, float tile_x0) {
  InstanceLanes<W> l;
  l.part_begin = span.x_begin / W;
  l.part_end = (span.x_end + W - 1) / W;
  const IntW<W> lane = LaneIndex<W>();
  for (int part = l.part_begin; part < l.part_end; ++part) {
    const IntW<W> x = lane + part * W;
    l.in_span[part] = (x >= static_cast<std::int32_t>(span.x_begin)) &
                      (x < static_cast<std::int32_t>(span.x_end));
    const FloatW<W> dx = rec.u - (tile_x0 + __builtin_convertvector(x, FloatW<W>));
    l.dx[part] = dx;
    l.p[part] = dx * (rec.a * dx) + rec.log2_opacity;
    l.q[part] = rec.b * dx;
    l.two_a_dx[part] = (2.0f * rec.a) * dx;
  }
  return l;
}

// The y offset of the mean from the instance's first row, as a vector; each row then
// subtracts 1 (exact), so forward and backward see the same offsets without per-row
// scalar work.
template <int W>
inline FloatW<W> FirstRowOffset(const Rasterizer::GaussianRecord& rec, const TileSpan& span,
                                int tile_y0) {
  return Splat<FloatW<W>>(rec.v - static_cast<float>(tile_y0 + span.y_begin));
}

// What every tile loop computes for one Gaussian at one vector of pixels; shared by forward
// and backward (which use the same width for the same instance) so that their decisions
// agree exactly. The record's power is in base 2 and carries log₂ o (see GaussianRecord),
// so one exponential gives o·G.
template <int W>
struct PixelAlpha {
  FloatW<W> alpha;  // min(max_alpha, o·G)
  FloatW<W> s;      // q + c dy (the backward pass's ∂power₂/∂v is s + c dy)
  FloatW<W> c_dy;   // c dy
  IntW<W> valid;    // inside the span, power test passed and α ≥ min_alpha
  IntW<W> flows;    // valid and not clamped (o·G ≤ max_alpha): α = o·G
};

template <int W>
inline PixelAlpha<W> EvaluateAlpha(const Rasterizer::GaussianRecord& rec,
                                   const InstanceLanes<W>& lanes, int part, FloatW<W> dy,
                                   IntW<W> in_span, const RasterOptions& o) {
  PixelAlpha<W> pa;
  pa.c_dy = rec.c * dy;
  pa.s = lanes.q[part] + pa.c_dy;
  const FloatW<W> power = dy * pa.s + lanes.p[part];
  // Lanes with power > log₂ o are either rounding next to the mean of a positive-definite
  // conic (2^power is o to float precision) or skipped below; either way no clamp is needed.
  const FloatW<W> o_g = Exp2Core<FloatW<W>, IntW<W>>(power);
  pa.alpha = Min(o_g, o.max_alpha);
  pa.valid = in_span & (power <= rec.power_limit) & (pa.alpha >= o.min_alpha);
  pa.flows = pa.valid & (o_g <= o.max_alpha);
  return pa;
}

// Whether the span lies within one group of kNarrowLanes lanes.
inline bool FitsNarrow(const TileSpan& span) {
  return kNarrowLanes < kLanes && span.x_begin / kNarrowLanes == (span.x_end - 1) / kNarrowLanes;
}

struct BackwardInputs {
  const RenderOutput* output;
  const PixelGradients* pixel_grads;
};

struct TileGeometry {
  int x0, y0;      // first pixel
  int cols, rows;  // pixels inside the image
};

TileGeometry GeometryOf(const TileBinning& binning, int tile) {
  TileGeometry g;
  g.x0 = (tile % binning.tiles_x()) * kTileSize;
  g.y0 = (tile / binning.tiles_x()) * kTileSize;
  g.cols = std::min(kTileSize, binning.width() - g.x0);
  g.rows = std::min(kTileSize, binning.height() - g.y0);
  return g;
}

constexpr int kTilePixels = kTileSize * kTileSize;

// The records of a tile's list are scattered over the whole ranked array (megabytes, beyond
// L2), so the tile loops fetch the record this many list entries ahead.
constexpr int kPrefetchAhead = 8;

template <class V, class T>
inline V Load(const T* p) {
  V v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
template <class V, class T>
inline void Store(T* p, V v) {
  std::memcpy(p, &v, sizeof(v));
}

// Front-to-back compositing of one tile. The per-pixel state lives in plain arrays (tile
// row-major, 16 × 16) so that reading and writing the images is simple scalar code. A pixel
// that has stopped keeps its final T with the sign flipped (T > 0 means still compositing),
// which saves a separate mask.
class ForwardTile {
 public:
  explicit ForwardTile(const TileGeometry& geo) : geo_(geo) {
    std::fill_n(r_, kTilePixels, 0.0f);
    std::fill_n(g_, kTilePixels, 0.0f);
    std::fill_n(b_, kTilePixels, 0.0f);
    std::fill_n(d_, kTilePixels, 0.0f);
    std::fill_n(last_, kTilePixels, 0);
    // Pixels outside the image count as done from the start.
    for (int row = 0; row < kTileSize; ++row) {
      for (int x = 0; x < kTileSize; ++x) {
        t_[row * kTileSize + x] = (row < geo.rows && x < geo.cols) ? 1.0f : -1.0f;
      }
    }
  }

  void Composite(std::span<const TileInstance> list,
                 const std::vector<Rasterizer::GaussianRecord>& records, const RasterOptions& o) {
    // The saturation test only for the renders that ask for it (training renders do not),
    // the depth only for those that want it (training renders do not either).
    const bool saturate = o.saturation_transmittance > 0.0f;
    if (saturate && o.render_depth) {
      CompositeList<true, true>(list, records, o);
    } else if (saturate) {
      CompositeList<true, false>(list, records, o);
    } else if (o.render_depth) {
      CompositeList<false, true>(list, records, o);
    } else {
      CompositeList<false, false>(list, records, o);
    }
  }

  void Write(const RasterOptions& o, RenderOutput* out) const {
    const int width = out->width;
    for (int row = 0; row < geo_.rows; ++row) {
      const std::size_t first = static_cast<std::size_t>(geo_.y0 + row) * width + geo_.x0;
      const int at = row * kTileSize;
      float* color = out->color.data() + 3 * first;
      for (int x = 0; x < geo_.cols; ++x) {
        const float t = std::abs(t_[at + x]);
        color[3 * x + 0] = r_[at + x] + t * o.background[0];
        color[3 * x + 1] = g_[at + x] + t * o.background[1];
        color[3 * x + 2] = b_[at + x] + t * o.background[2];
        out->alpha[first + x] = 1.0f - t;
        out->final_transmittance[first + x] = t;
      }
      std::copy_n(last_ + at, geo_.cols, out->num_contributors.data() + first);
      if (o.render_depth) std::copy_n(d_ + at, geo_.cols, out->depth.data() + first);
    }
  }

 private:
  template <bool kSaturate, bool kDepth>
  void CompositeList(std::span<const TileInstance> list,
                     const std::vector<Rasterizer::GaussianRecord>& records,
                     const RasterOptions& o) {
    const int n = static_cast<int>(list.size());
    for (int k = 0; k < n; ++k) {
      // Stop when every pixel has saturated (checked now and then: it costs a sweep).
      if ((k & 15) == 15 && AllDone()) break;
      if (k + kPrefetchAhead < n) __builtin_prefetch(&records[list[k + kPrefetchAhead].rank]);
      const TileInstance& inst = list[k];
      if (FitsNarrow(inst.span)) {
        CompositeInstance<kNarrowLanes, kSaturate, kDepth>(k, inst, records[inst.rank], o);
      } else {
        CompositeInstance<kLanes, kSaturate, kDepth>(k, inst, records[inst.rank], o);
      }
    }
  }

  // Composites list entry k (one Gaussian) over its span, W pixels at a time.
  template <int W, bool kSaturate, bool kDepth>
  void CompositeInstance(int k, const TileInstance& inst, const Rasterizer::GaussianRecord& rec,
                         const RasterOptions& o) {
    using F = FloatW<W>;
    using I = IntW<W>;
    const InstanceLanes<W> lanes =
        MakeInstanceLanes<W>(inst.span, rec, static_cast<float>(geo_.x0));
    const I position = SplatInt<I>(k + 1);
    F dy = FirstRowOffset<W>(rec, inst.span, geo_.y0);
    for (int row = inst.span.y_begin; row < inst.span.y_end; ++row, dy -= 1.0f) {
      for (int p = lanes.part_begin; p < lanes.part_end; ++p) {
        const int at = row * kTileSize + p * W;
        const F t = Load<F>(t_ + at);
        const PixelAlpha<W> pa =
            EvaluateAlpha<W>(rec, lanes, p, dy, lanes.in_span[p] & (t > 0.0f), o);
        const F t_next = t * (1.0f - pa.alpha);
        const I stop = pa.valid & (t_next < o.min_transmittance);
        const I add = pa.valid & ~stop;
        const F w = Select(add, pa.alpha * t, Splat<F>(0.0f));
        Store(r_ + at, Load<F>(r_ + at) + w * rec.rgb[0]);
        Store(g_ + at, Load<F>(g_ + at) + w * rec.rgb[1]);
        Store(b_ + at, Load<F>(b_ + at) + w * rec.rgb[2]);
        if constexpr (kDepth) Store(d_ + at, Load<F>(d_ + at) + w * rec.depth);
        const F t_stored = Select(add, t_next, Select(stop, -t, t));
        if constexpr (kSaturate) {
          Store(t_ + at, Select(add & (t_next < o.saturation_transmittance), -t_next, t_stored));
        } else {
          Store(t_ + at, t_stored);
        }
        Store(last_ + at, Select(add, position, Load<I>(last_ + at)));
      }
    }
  }

  bool AllDone() const {
    IntV any = SplatInt<IntV>(0);
    for (int at = 0; at < kTilePixels; at += kLanes) any |= (Load<FloatV>(t_ + at) > 0.0f);
    return !AnyLane(any);
  }

  TileGeometry geo_;
  alignas(64) float t_[kTilePixels];
  alignas(64) float r_[kTilePixels];
  alignas(64) float g_[kTilePixels];
  alignas(64) float b_[kTilePixels];
  alignas(64) float d_[kTilePixels];
  alignas(64) std::int32_t last_[kTilePixels];
};

// Back-to-front pass over one tile. Per pixel it carries T (recovered from T_final) and
// W = Σ_{j behind} α_j T_j q_j + T_final (g·bg − g_alpha), with q_j = g·c_j + g_depth z_j,
// so that ∂L/∂α_k = T_k q_k − W / (1 − α_k) (the colour, depth and alpha terms at once).
class BackwardTile {
 public:
  BackwardTile(const TileGeometry& geo, const RenderOutput& out, const PixelGradients& pg,
               const RasterOptions& o)
      : geo_(geo), has_depth_(o.render_depth && !pg.depth.empty()) {
    const int width = out.width;
    const bool has_depth = has_depth_;
    const bool has_alpha = !pg.alpha.empty();
    if (geo.rows < kTileSize || geo.cols < kTileSize) {
      // Pixels outside the image: no contributors, no gradient.
      for (float* a : {t_, w_, gr_, gg_, gb_, gd_}) std::fill_n(a, kTilePixels, 0.0f);
      std::fill_n(nc_, kTilePixels, 0);
    }
    for (int row = 0; row < geo_.rows; ++row) {
      const std::size_t first = static_cast<std::size_t>(geo_.y0 + row) * width + geo_.x0;
      const int at = row * kTileSize;
      const float* color = pg.color.data() + 3 * first;
      for (int x = 0; x < geo_.cols; ++x) {
        gr_[at + x] = color[3 * x + 0];
        gg_[at + x] = color[3 * x + 1];
        gb_[at + x] = color[3 * x + 2];
      }
      std::copy_n(out.final_transmittance.data() + first, geo_.cols, t_ + at);
      std::copy_n(out.num_contributors.data() + first, geo_.cols, nc_ + at);
      if (has_depth) {
        std::copy_n(pg.depth.data() + first, geo_.cols, gd_ + at);
      } else {
        std::fill_n(gd_ + at, geo_.cols, 0.0f);
      }
      const float bg_r = o.background[0], bg_g = o.background[1], bg_b = o.background[2];
      for (int x = 0; x < geo_.cols; ++x) {
        const float g_alpha = has_alpha ? pg.alpha[first + x] : 0.0f;
        w_[at + x] =
            t_[at + x] * (gr_[at + x] * bg_r + gg_[at + x] * bg_g + gb_[at + x] * bg_b - g_alpha);
      }
    }
  }

  void Run(std::span<const TileInstance> list,
           const std::vector<Rasterizer::GaussianRecord>& records, const RasterOptions& o,
           float* slots) {
    std::int32_t n_used = 0;
    for (int at = 0; at < kTilePixels; ++at) n_used = std::max(n_used, nc_[at]);
    const int n = static_cast<int>(list.size());
    std::fill(slots + static_cast<std::size_t>(n_used) * kSlotValues,
              slots + static_cast<std::size_t>(n) * kSlotValues, 0.0f);
    for (int k = n_used - 1; k >= 0; --k) {
      if (k >= kPrefetchAhead) __builtin_prefetch(&records[list[k - kPrefetchAhead].rank]);
      const TileInstance& inst = list[k];
      float* slot = slots + static_cast<std::size_t>(k) * kSlotValues;
      const bool narrow = FitsNarrow(inst.span);
      if (has_depth_) {
        narrow ? Accumulate<kNarrowLanes, true>(k, inst, records[inst.rank], o, slot)
               : Accumulate<kLanes, true>(k, inst, records[inst.rank], o, slot);
      } else {
        narrow ? Accumulate<kNarrowLanes, false>(k, inst, records[inst.rank], o, slot)
               : Accumulate<kLanes, false>(k, inst, records[inst.rank], o, slot);
      }
    }
  }

 private:
  // Un-composites list entry k over its span, W pixels at a time, and writes its gradient
  // (∂L/∂depth only with kDepth: without a depth loss it is 0).
  template <int W, bool kDepth>
  void Accumulate(int k, const TileInstance& inst, const Rasterizer::GaussianRecord& rec,
                  const RasterOptions& o, float* slot) {
    using F = FloatW<W>;
    using I = IntW<W>;
    const InstanceLanes<W> lanes =
        MakeInstanceLanes<W>(inst.span, rec, static_cast<float>(geo_.x0));
    const I position = SplatInt<I>(k);
    F acc[kSlotValues];
    for (F& a : acc) a = Splat<F>(0.0f);
    F dy = FirstRowOffset<W>(rec, inst.span, geo_.y0);
    for (int row = inst.span.y_begin; row < inst.span.y_end; ++row, dy -= 1.0f) {
      for (int p = lanes.part_begin; p < lanes.part_end; ++p) {
        const int at = row * kTileSize + p * W;
        const F dx = lanes.dx[p];
        const I in = lanes.in_span[p] & (position < Load<I>(nc_ + at));
        const PixelAlpha<W> pa = EvaluateAlpha<W>(rec, lanes, p, dy, in, o);
        const F inv = 1.0f / (1.0f - pa.alpha);
        const F t_behind = Load<F>(t_ + at);
        const F t = Select(pa.valid, t_behind * inv, t_behind);  // T_k
        Store(t_ + at, t);
        const F gr = Load<F>(gr_ + at), gg = Load<F>(gg_ + at), gb = Load<F>(gb_ + at);
        F q = gr * rec.rgb[0] + gg * rec.rgb[1] + gb * rec.rgb[2];
        F gd{};
        if constexpr (kDepth) {
          gd = Load<F>(gd_ + at);
          q += gd * rec.depth;
        }
        const F w = Select(pa.valid, pa.alpha * t, Splat<F>(0.0f));
        const F w_behind = Load<F>(w_ + at);
        const F v_alpha = t * q - w_behind * inv;
        Store(w_ + at, w_behind + w * q);
        acc[kSlotR] += w * gr;
        acc[kSlotG] += w * gg;
        acc[kSlotB] += w * gb;
        if constexpr (kDepth) acc[kSlotDepth] += w * gd;
        // ∂L/∂power = ∂L/∂α · o G (natural units; ∂L/∂o = ∂L/∂power / o).
        const F v_power = Select(pa.flows, v_alpha * pa.alpha, Splat<F>(0.0f));
        acc[kSlotOpacity] += v_power;
        // ∂power₂/∂u = 2a dx + b dy and ∂power₂/∂v = b dx + 2c dy in the record's base-2
        // units (scaled to natural ones below).
        const F du = v_power * (lanes.two_a_dx[p] + rec.b * dy);
        const F dv = v_power * (pa.s + pa.c_dy);
        acc[kSlotU] += du;
        acc[kSlotV] += dv;
        acc[kSlotAbsU] += Abs(du);
        acc[kSlotAbsV] += Abs(dv);
        const F v_power_dx = v_power * dx;
        acc[kSlotA] += v_power_dx * dx;
        acc[kSlotBB] += v_power_dx * dy;
        acc[kSlotC] += (v_power * dy) * dy;
      }
    }
    LaneSums<W>(acc, kSlotValues, kSlotValues, slot);
    slot[kSlotOpacity] /= rec.opacity;  // o ≥ min_alpha > 0 for every binned Gaussian
    // power₂ = log₂e · power.
    constexpr float kLn2 = 0.693147180559945309f;
    for (const int v : {kSlotU, kSlotV, kSlotAbsU, kSlotAbsV}) slot[v] *= kLn2;
    // ∂power/∂A = −½dx², ∂power/∂B = −dx dy, ∂power/∂C = −½dy².
    slot[kSlotA] *= -0.5f;
    slot[kSlotBB] *= -1.0f;
    slot[kSlotC] *= -0.5f;
  }

  TileGeometry geo_;
  bool has_depth_;
  alignas(64) float t_[kTilePixels];
  alignas(64) float w_[kTilePixels];
  alignas(64) float gr_[kTilePixels];
  alignas(64) float gg_[kTilePixels];
  alignas(64) float gb_[kTilePixels];
  alignas(64) float gd_[kTilePixels];
  alignas(64) std::int32_t nc_[kTilePixels];
};

}  // namespace

float FastExp2(float x) { return Exp2Core<float, std::int32_t>(x); }

Rasterizer::Rasterizer(RasterOptions options)
    : options_(options),
      own_pool_(std::make_unique<ThreadPool>(options.num_threads)),
      pool_(own_pool_.get()) {
  // The backward pass divides by 1 − α, so α must stay below 1.
  Require(options_.max_alpha > 0.0f && options_.max_alpha < 1.0f, "splat.raster.max_alpha",
          "must be in (0, 1)");
  // min_alpha > 0 keeps o = 0 out of the lists (the backward pass divides by o).
  Require(options_.min_alpha > 0.0f && options_.min_alpha <= options_.max_alpha,
          "splat.raster.min_alpha", "must be in (0, max_alpha]");
  Require(options_.min_transmittance >= 0.0f && options_.min_transmittance < 1.0f,
          "splat.raster.min_transmittance", "must be in [0, 1)");
  Require(options_.saturation_transmittance >= 0.0f && options_.saturation_transmittance < 1.0f,
          "splat.raster.saturation_transmittance", "must be in [0, 1)");
}

Rasterizer::~Rasterizer() = default;

void Rasterizer::UsePool(ThreadPool* pool) {
  MGSO_CHECK(pool != nullptr, "no pool");
  options_.num_threads = pool->num_threads();
  own_pool_.reset();
  pool_ = pool;
}

// (The parallel loops' lambdas capture at most two references, which std::function stores
// without allocating.)
void Rasterizer::PackRecords(const ProjectedGaussians& g) {
  records_.resize(static_cast<std::size_t>(binning_.num_ranked()));
  pool_->ParallelFor(0, binning_.num_ranked(), 4096, [this, &g](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      const int i = binning_.ranked_ids()[r];
      GaussianRecord& rec = records_[r];
      rec.u = g.mean2d[2 * i];
      rec.v = g.mean2d[2 * i + 1];
      constexpr float kLog2e = 1.44269504088896341f;
      rec.a = -0.5f * kLog2e * g.conic[3 * i];
      rec.b = -kLog2e * g.conic[3 * i + 1];
      rec.c = -0.5f * kLog2e * g.conic[3 * i + 2];
      rec.opacity = g.opacity[i];
      rec.log2_opacity = std::log2(g.opacity[i]);
      for (int ch = 0; ch < 3; ++ch) rec.rgb[ch] = g.rgb[3 * i + ch];
      rec.depth = g.depth[i];
      rec.power_limit = IsPositiveDefinite(g.conic[3 * i], g.conic[3 * i + 1], g.conic[3 * i + 2])
                            ? std::numeric_limits<float>::infinity()
                            : rec.log2_opacity;
    }
  });
}

void Rasterizer::Forward(const ProjectedGaussians& gaussians, RenderOutput* out) {
  const int width = gaussians.width, height = gaussians.height;
  MGSO_CHECK(width >= 0 && height >= 0, "image size " << width << "x" << height);
  binning_.Build(gaussians, options_.min_alpha, pool_);
  PackRecords(gaussians);
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  out->width = width;
  out->height = height;
  out->color.resize(3 * pixels);
  out->depth.resize(options_.render_depth ? pixels : 0);
  out->alpha.resize(pixels);
  out->final_transmittance.resize(pixels);
  out->num_contributors.resize(pixels);
  pool_->ParallelFor(0, binning_.num_tiles(), 1, [this, out](int begin, int end) {
    for (int tile = begin; tile < end; ++tile) {
      ForwardTile state(GeometryOf(binning_, tile));
      state.Composite(binning_.Tile(tile), records_, options_);
      state.Write(options_, out);
    }
  });
}

void Rasterizer::Backward(const ProjectedGaussians& gaussians, const RenderOutput& output,
                          const PixelGradients& pixel_grads, ProjectedGradients* grads) {
  const int width = gaussians.width, height = gaussians.height;
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  MGSO_CHECK(binning_.num_gaussians() == gaussians.size() && binning_.width() == width &&
                 binning_.height() == height,
             "Backward without the matching Forward");
  MGSO_CHECK(
      output.final_transmittance.size() == pixels && output.num_contributors.size() == pixels,
      "render output of another size");
  MGSO_CHECK(pixel_grads.color.size() == 3 * pixels &&
                 (pixel_grads.depth.empty() || pixel_grads.depth.size() == pixels) &&
                 (pixel_grads.alpha.empty() || pixel_grads.alpha.size() == pixels),
             "pixel gradients of another size");
  slot_grads_.resize(static_cast<std::size_t>(binning_.num_instances()) * kSlotValues);
  const BackwardInputs inputs{&output, &pixel_grads};
  pool_->ParallelFor(0, binning_.num_tiles(), 1, [this, &inputs](int begin, int end) {
    for (int tile = begin; tile < end; ++tile) {
      BackwardTile state(GeometryOf(binning_, tile), *inputs.output, *inputs.pixel_grads, options_);
      state.Run(
          binning_.Tile(tile), records_, options_,
          slot_grads_.data() + static_cast<std::size_t>(binning_.TileBegin(tile)) * kSlotValues);
    }
  });
  grads->Resize(gaussians.size());
  ReduceSlots(grads);
}

// Sums each Gaussian's slots in the order of InstancesOf (fixed, so the result is
// deterministic). The reads are scattered but independent, which the CPU overlaps far better
// than scattered writes inside the tile loop.
void Rasterizer::ReduceSlots(ProjectedGradients* grads) {
  pool_->ParallelFor(0, binning_.num_ranked(), 2048, [this, grads](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      float sum[kSlotValues] = {};
      for (const std::int32_t position : binning_.InstancesOf(r)) {
        const float* slot = slot_grads_.data() + static_cast<std::size_t>(position) * kSlotValues;
        for (int v = 0; v < kSlotValues; ++v) sum[v] += slot[v];
      }
      const auto i = static_cast<std::size_t>(binning_.ranked_ids()[r]);
      for (int ch = 0; ch < 3; ++ch) grads->rgb[3 * i + ch] = sum[kSlotR + ch];
      grads->opacity[i] = sum[kSlotOpacity];
      grads->mean2d[2 * i] = sum[kSlotU];
      grads->mean2d[2 * i + 1] = sum[kSlotV];
      grads->conic[3 * i] = sum[kSlotA];
      grads->conic[3 * i + 1] = sum[kSlotBB];
      grads->conic[3 * i + 2] = sum[kSlotC];
      grads->depth[i] = sum[kSlotDepth];
      grads->abs_mean2d[2 * i] = sum[kSlotAbsU];
      grads->abs_mean2d[2 * i + 1] = sum[kSlotAbsV];
    }
  });
}

}  // namespace mgso::splat
