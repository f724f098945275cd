#include "mgso/splat/image_loss.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "mgso/util/error.h"
#include "mgso/util/options.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {
namespace {

// SSIM's stabilizers for intensities in [0, 1]: (K1·L)², (K2·L)² with K1 = 0.01, K2 = 0.03.
constexpr float kC1 = 0.01f * 0.01f;
constexpr float kC2 = 0.03f * 0.03f;

// Σ v[i] in double, in a fixed order (8 interleaved partial sums, so that it vectorizes).
double SumRow(const float* v, int n) {
  double lanes[8] = {};
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    for (int l = 0; l < 8; ++l) lanes[l] += static_cast<double>(v[i + l]);
  }
  double sum = 0.0;
  for (double lane : lanes) sum += lane;
  for (; i < n; ++i) sum += static_cast<double>(v[i]);
  return sum;
}

// Filtering a row of n values with the (2r + 1)-tap window g takes few passes over the row,
// each handling several taps, with contiguous inner loops over the values (they vectorize)
// and few loads and stores of the accumulators. The window is symmetric, so the taps at
// ±k share one multiplication: out = g[r]·c + Σ_k g[r − k]·(lo_k + hi_k).
//
// The passes are non-inlined functions with restrict parameters: inlined, GCC interchanges
// the tap and value loops at -O3 and turns every load into a gather.

constexpr int kMaxPairsPerPass = 5;  // one pass for the default 11-tap window

// The taps of one pass: pairs (lo_j, hi_j) with weights g_j, and the centre c (with weight
// g_c) in the first pass.
struct TapPairs {
  const float* lo[kMaxPairsPerPass];
  const float* hi[kMaxPairsPerPass];
  float g[kMaxPairsPerPass];
};

// out[i] (= in the first pass, += after) g_c·c[i] + Σ_j g_j·(lo_j[i] + hi_j[i]).
template <int kPairs, bool kFirst>
[[gnu::noinline]] void TapPass(const float* __restrict center, float g_center, const TapPairs& taps,
                               int n, float* __restrict out) {
  const float* lo[kPairs + 1];  // local copies: loop-invariant, provably not aliased by out
  const float* hi[kPairs + 1];
  float g[kPairs + 1];
  for (int j = 0; j < kPairs; ++j) {
    lo[j] = taps.lo[j];
    hi[j] = taps.hi[j];
    g[j] = taps.g[j];
  }
  for (int i = 0; i < n; ++i) {
    float acc = kFirst ? g_center * center[i] : out[i];
    for (int j = 0; j < kPairs; ++j) acc += g[j] * (lo[j][i] + hi[j][i]);
    out[i] = acc;
  }
}

template <bool kFirst>
void DispatchTapPass(int pairs, const float* center, float g_center, const TapPairs& taps, int n,
                     float* out) {
  static_assert(kMaxPairsPerPass == 5);
  switch (pairs) {
    case 0:
      return TapPass<0, kFirst>(center, g_center, taps, n, out);
    case 1:
      return TapPass<1, kFirst>(center, g_center, taps, n, out);
    case 2:
      return TapPass<2, kFirst>(center, g_center, taps, n, out);
    case 3:
      return TapPass<3, kFirst>(center, g_center, taps, n, out);
    case 4:
      return TapPass<4, kFirst>(center, g_center, taps, n, out);
    default:
      return TapPass<5, kFirst>(center, g_center, taps, n, out);
  }
}

// out[i] = Σ_k g[k]·tap(k)[i] for k = 0 … 2r, tap(k) pointing at the row of values that
// tap k reads (tap(r) is the centre).
template <class Tap>
void FilterTaps(const Tap& tap, const float* g, int r, int n, float* out) {
  bool first = true;
  for (int k = 1; first || k <= r; first = false) {
    const int pairs = std::min(kMaxPairsPerPass, r - k + 1);
    TapPairs taps;
    for (int j = 0; j < pairs; ++j) {
      taps.lo[j] = tap(r - k - j);
      taps.hi[j] = tap(r + k + j);
      taps.g[j] = g[r - k - j];
    }
    if (first) {
      DispatchTapPass<true>(pairs, tap(r), g[r], taps, n, out);
    } else {
      DispatchTapPass<false>(pairs, tap(r), g[r], taps, n, out);
    }
    k += pairs;
  }
}

// Horizontal pass: out[i] = Σ_k g[k]·in[i + (k − r)·stride] over one interleaved row
// (stride = channels, so each channel is filtered on its own). `in` points at the row's
// first value and has r·stride readable zeros on each side (the zero padding).
void FilterRowHorizontal(const float* in, int n, int stride, const float* g, int r, float* out) {
  FilterTaps([&](int k) { return in + (k - r) * stride; }, g, r, n, out);
}

// Vertical pass of one map: out[i] = Σ_k g[k]·rows[k][i], rows[k] being row y + k − r of
// the map (a zero row outside the image).
void FilterColumns(const float* const* rows, int n, const float* g, int r, float* out) {
  FilterTaps([&](int k) { return rows[k]; }, g, r, n, out);
}

// The five column-filtered maps of SSIM at once: G_v x, G_v y, G_v x², G_v y², G_v xy
// (products formed on the fly, so x², y², xy are never stored).
struct MomentRows {
  float* mu_x;
  float* mu_y;
  float* xx;
  float* yy;
  float* xy;
};

struct MomentTaps {
  TapPairs x;
  TapPairs y;
};

template <int kPairs, bool kFirst>
[[gnu::noinline]] void MomentsPass(const float* __restrict xc, const float* __restrict yc,
                                   float g_center, const MomentTaps& taps, int n,
                                   float* __restrict mu_x, float* __restrict mu_y,
                                   float* __restrict xx, float* __restrict yy,
                                   float* __restrict xy) {
  const float* xlo[kPairs + 1];
  const float* xhi[kPairs + 1];
  const float* ylo[kPairs + 1];
  const float* yhi[kPairs + 1];
  float g[kPairs + 1];
  for (int j = 0; j < kPairs; ++j) {
    xlo[j] = taps.x.lo[j];
    xhi[j] = taps.x.hi[j];
    ylo[j] = taps.y.lo[j];
    yhi[j] = taps.y.hi[j];
    g[j] = taps.x.g[j];
  }
  for (int i = 0; i < n; ++i) {
    float a_mx, a_my, a_xx, a_yy, a_xy;
    if constexpr (kFirst) {
      const float x = xc[i];
      const float y = yc[i];
      a_mx = g_center * x;
      a_my = g_center * y;
      a_xx = g_center * (x * x);
      a_yy = g_center * (y * y);
      a_xy = g_center * (x * y);
    } else {
      a_mx = mu_x[i];
      a_my = mu_y[i];
      a_xx = xx[i];
      a_yy = yy[i];
      a_xy = xy[i];
    }
    for (int j = 0; j < kPairs; ++j) {
      const float xa = xlo[j][i];
      const float xb = xhi[j][i];
      const float ya = ylo[j][i];
      const float yb = yhi[j][i];
      a_mx += g[j] * (xa + xb);
      a_my += g[j] * (ya + yb);
      a_xx += g[j] * (xa * xa + xb * xb);
      a_yy += g[j] * (ya * ya + yb * yb);
      a_xy += g[j] * (xa * ya + xb * yb);
    }
    mu_x[i] = a_mx;
    mu_y[i] = a_my;
    xx[i] = a_xx;
    yy[i] = a_yy;
    xy[i] = a_xy;
  }
}

template <bool kFirst>
void DispatchMomentsPass(int pairs, const float* xc, const float* yc, float g_center,
                         const MomentTaps& taps, int n, const MomentRows& m) {
  static_assert(kMaxPairsPerPass == 5);
  switch (pairs) {
    case 0:
      return MomentsPass<0, kFirst>(xc, yc, g_center, taps, n, m.mu_x, m.mu_y, m.xx, m.yy, m.xy);
    case 1:
      return MomentsPass<1, kFirst>(xc, yc, g_center, taps, n, m.mu_x, m.mu_y, m.xx, m.yy, m.xy);
    case 2:
      return MomentsPass<2, kFirst>(xc, yc, g_center, taps, n, m.mu_x, m.mu_y, m.xx, m.yy, m.xy);
    case 3:
      return MomentsPass<3, kFirst>(xc, yc, g_center, taps, n, m.mu_x, m.mu_y, m.xx, m.yy, m.xy);
    case 4:
      return MomentsPass<4, kFirst>(xc, yc, g_center, taps, n, m.mu_x, m.mu_y, m.xx, m.yy, m.xy);
    default:
      return MomentsPass<5, kFirst>(xc, yc, g_center, taps, n, m.mu_x, m.mu_y, m.xx, m.yy, m.xy);
  }
}

void ColumnMoments(const float* const* x_rows, const float* const* y_rows, int n, const float* g,
                   int r, const MomentRows& m) {
  bool first = true;
  for (int k = 1; first || k <= r; first = false) {
    const int pairs = std::min(kMaxPairsPerPass, r - k + 1);
    MomentTaps taps;
    for (int j = 0; j < pairs; ++j) {
      taps.x.lo[j] = x_rows[r - k - j];
      taps.x.hi[j] = x_rows[r + k + j];
      taps.y.lo[j] = y_rows[r - k - j];
      taps.y.hi[j] = y_rows[r + k + j];
      taps.x.g[j] = g[r - k - j];
    }
    if (first) {
      DispatchMomentsPass<true>(pairs, x_rows[r], y_rows[r], g[r], taps, n, m);
    } else {
      DispatchMomentsPass<false>(pairs, x_rows[r], y_rows[r], g[r], taps, n, m);
    }
    k += pairs;
  }
}

// The SSIM map of one row from the filtered maps μx, μy, E[x²], E[y²], E[xy], and, with
// kDerivatives, its partial derivatives wrt the three filtered maps that depend on x.
//
// With σx² = E[x²] − μx², σy² = E[y²] − μy², σxy = E[xy] − μx μy and
//   A1 = 2 μx μy + C1,  A2 = 2 σxy + C2,  B1 = μx² + μy² + C1,  B2 = σx² + σy² + C2,
//   S = A1 A2 / (B1 B2):
// ∂A1/∂μx = 2μy, ∂A2/∂μx = −2μy, ∂B1/∂μx = 2μx, ∂B2/∂μx = −2μx, hence
//   ∂S/∂μx    = [2μy (A2 − A1) − 2μx S (B2 − B1)] / (B1 B2),
//   ∂S/∂E[x²] = −S / B2 = −S B1 / (B1 B2),
//   ∂S/∂E[xy] = 2 A1 / (B1 B2).
// No division by A2 (which can vanish); B1 ≥ C1 and B2 ≥ C2 (the window weights sum to 1,
// so the local variances are non-negative).
//
// Outputs are multiplied by the pixel's weight w: weighted_ssim = w·S, d_* = w·∂S/∂(·).
// (Separate restrict parameters: GCC does not vectorize this loop through a struct of
// pointers.)
template <bool kDerivatives>
void SsimRow(const float* __restrict mu_x, const float* __restrict mu_y,
             const float* __restrict exx, const float* __restrict eyy, const float* __restrict exy,
             const float* __restrict w, int n, float* __restrict weighted_ssim,
             float* __restrict d_mu, float* __restrict d_xx, float* __restrict d_xy) {
  for (int i = 0; i < n; ++i) {
    const float mx = mu_x[i];
    const float my = mu_y[i];
    const float mxx = mx * mx;
    const float myy = my * my;
    const float mxy = mx * my;
    const float a1 = 2.0f * mxy + kC1;
    const float a2 = 2.0f * (exy[i] - mxy) + kC2;
    const float b1 = mxx + myy + kC1;
    const float b2 = (exx[i] - mxx) + (eyy[i] - myy) + kC2;
    const float inv_b = 1.0f / (b1 * b2);
    const float s = a1 * a2 * inv_b;
    weighted_ssim[i] = w[i] * s;
    if constexpr (kDerivatives) {
      const float w_inv_b = w[i] * inv_b;
      d_mu[i] = 2.0f * w_inv_b * (my * (a2 - a1) - mx * s * (b2 - b1));
      d_xx[i] = -w_inv_b * s * b1;
      d_xy[i] = 2.0f * w_inv_b * a1;
    }
  }
}

}  // namespace

void ImageLossOptions::Validate(std::string_view at) const {
  Require(std::isfinite(ssim_weight) && ssim_weight >= 0.0f && ssim_weight <= 1.0f, at,
          "ssim_weight", "must be in [0, 1]");
  Require(window >= 1 && window % 2 == 1, at, "window", "must be a positive odd number");
  Require(std::isfinite(sigma) && sigma > 0.0f, at, "sigma", "must be positive");
}

std::vector<float> GaussianWindow(int window, float sigma) {
  MGSO_CHECK(window >= 1 && window % 2 == 1 && sigma > 0.0f,
             "bad Gaussian window " << window << ", sigma " << sigma);
  const int r = window / 2;
  const double two_sigma2 = 2.0 * static_cast<double>(sigma) * static_cast<double>(sigma);
  std::vector<double> g(window);
  double sum = 0.0;
  for (int k = 0; k < window; ++k) {
    g[k] = std::exp(-static_cast<double>((k - r) * (k - r)) / two_sigma2);
    sum += g[k];
  }
  std::vector<float> out(window);
  for (int k = 0; k < window; ++k) out[k] = static_cast<float>(g[k] / sum);
  return out;
}

// Per parallel chunk of rows: the row buffers of one row at a time.
struct ImageLoss::ChunkScratch {
  std::vector<const float*> rows[3];  // [window] source rows y − r … y + r of up to 3 maps
  std::vector<float> padded[5];       // [(W + 2r)·C] column-filtered maps, zero margins
  std::vector<float> filtered[5];     // [W·C] fully filtered maps
  std::vector<float> weight;          // [W·C] the mask, repeated per channel
  std::vector<float> values;          // [W·C] per-value terms being summed
};

struct ImageLoss::Frame {
  const float* rendered;  // [H·W·C]
  const float* target;    // [H·W·C]
  const float* mask;      // [H·W] or null
  float* grad;            // [H·W·C] or null
  int width;
  int height;
  int channels;
  int n;  // values per row, W·C
};

ImageLoss::ImageLoss(const Options& options, ThreadPool* pool) : options_(options), pool_(pool) {
  options_.Validate();
  kernel_ = GaussianWindow(options_.window, options_.sigma);
  radius_ = options_.window / 2;
}

ImageLoss::~ImageLoss() = default;
ImageLoss::ImageLoss(ImageLoss&&) noexcept = default;
ImageLoss& ImageLoss::operator=(ImageLoss&&) noexcept = default;

void ImageLoss::Resize(int width, int height, int channels) {
  const int num_chunks = std::min(height, pool_ ? 4 * pool_->num_threads() : 1);
  if (width == width_ && height == height_ && channels == channels_ &&
      static_cast<int>(chunks_.size()) == num_chunks) {
    return;
  }
  width_ = width;
  height_ = height;
  channels_ = channels;
  const int n = width * channels;
  const std::size_t size = static_cast<std::size_t>(height) * n;
  d_mu_.assign(size, 0.0f);
  d_xx_.assign(size, 0.0f);
  d_xy_.assign(size, 0.0f);
  zero_row_.assign(n, 0.0f);
  row_sums_.assign(3 * static_cast<std::size_t>(height), 0.0);
  chunks_.resize(num_chunks);
  for (ChunkScratch& s : chunks_) {
    for (auto& rows : s.rows) rows.assign(options_.window, nullptr);
    for (auto& p : s.padded) p.assign(n + 2 * radius_ * channels, 0.0f);
    for (auto& f : s.filtered) f.assign(n, 0.0f);
    s.weight.assign(n, 0.0f);
    s.values.assign(n, 0.0f);
  }
}

void ImageLoss::RunRows(int height, const std::function<void(int, ChunkScratch&)>& row_fn) {
  const int num_chunks = static_cast<int>(chunks_.size());
  auto run_chunk = [&](int chunk, int begin, int end) {
    for (int y = begin; y < end; ++y) row_fn(y, chunks_[chunk]);
  };
  if (pool_ == nullptr || num_chunks == 1) {
    run_chunk(0, 0, height);
  } else {
    pool_->ForEachChunk(0, height, num_chunks, run_chunk);
  }
}

namespace {

// rows[k] = row y + k − r of a [H, n] plane, or the zero row outside the image.
void GatherRows(const float* plane, int y, int height, int n, int r, const float* zero_row,
                std::vector<const float*>& rows) {
  for (int k = 0; k <= 2 * r; ++k) {
    const int yy = y + k - r;
    rows[k] = (yy >= 0 && yy < height) ? plane + static_cast<std::size_t>(yy) * n : zero_row;
  }
}

void FillWeights(const float* mask, int y, int width, int channels, float* weight) {
  if (mask == nullptr) {
    std::fill(weight, weight + static_cast<std::size_t>(width) * channels, 1.0f);
    return;
  }
  const float* m = mask + static_cast<std::size_t>(y) * width;
  for (int x = 0; x < width; ++x) {
    for (int c = 0; c < channels; ++c) weight[x * channels + c] = m[x];
  }
}

}  // namespace

// Row y of the forward pass: the SSIM map (and its derivatives when a gradient is wanted)
// and the row's sums Σ w·S, Σ w·|r − t|, Σ w.
void ImageLoss::ForwardRow(const Frame& frame, int y, ChunkScratch& s) {
  const int n = frame.n;
  const int r = radius_;
  const float* g = kernel_.data();
  const int margin = r * frame.channels;
  GatherRows(frame.rendered, y, frame.height, n, r, zero_row_.data(), s.rows[0]);
  GatherRows(frame.target, y, frame.height, n, r, zero_row_.data(), s.rows[1]);
  float* p[5];
  for (int j = 0; j < 5; ++j) p[j] = s.padded[j].data() + margin;
  ColumnMoments(s.rows[0].data(), s.rows[1].data(), n, g, r,
                MomentRows{p[0], p[1], p[2], p[3], p[4]});
  const float* f[5];
  for (int j = 0; j < 5; ++j) {
    FilterRowHorizontal(p[j], n, frame.channels, g, r, s.filtered[j].data());
    f[j] = s.filtered[j].data();
  }
  FillWeights(frame.mask, y, frame.width, frame.channels, s.weight.data());
  const std::size_t offset = static_cast<std::size_t>(y) * n;
  float* d_mu = d_mu_.data() + offset;
  float* d_xx = d_xx_.data() + offset;
  float* d_xy = d_xy_.data() + offset;
  if (frame.grad != nullptr) {
    SsimRow<true>(f[0], f[1], f[2], f[3], f[4], s.weight.data(), n, s.values.data(), d_mu, d_xx,
                  d_xy);
  } else {
    SsimRow<false>(f[0], f[1], f[2], f[3], f[4], s.weight.data(), n, s.values.data(), d_mu, d_xx,
                   d_xy);
  }
  double* sums = &row_sums_[3 * static_cast<std::size_t>(y)];
  sums[0] = SumRow(s.values.data(), n);

  const float* x = frame.rendered + offset;
  const float* t = frame.target + offset;
  const float* w = s.weight.data();
  float* __restrict v = s.values.data();
  for (int i = 0; i < n; ++i) v[i] = w[i] * std::abs(x[i] - t[i]);
  sums[1] = SumRow(v, n);
  sums[2] = frame.mask != nullptr ? SumRow(w, n) : static_cast<double>(n);
}

// Row y of the gradient. For an output pixel p, S_p depends on the rendered values x_q
// through μx_p = Σ_q G_pq x_q, E[x²]_p = Σ_q G_pq x_q² and E[xy]_p = Σ_q G_pq x_q y_q
// (G the 2-D window with zero padding), so
//   ∂(Σ_p w_p S_p)/∂x_q = Σ_p G_pq (w_p ∂S_p/∂μx + 2 x_q w_p ∂S_p/∂E[x²] + y_q w_p ∂S_p/∂E[xy])
//                       = (Gᵀ d_mu)_q + 2 x_q (Gᵀ d_xx)_q + y_q (Gᵀ d_xy)_q.
// G_pq = g(p − q) with g symmetric, so Gᵀ is the same zero-padded filter. The L1 part is
// w_q sign(x_q − y_q). The scales carry ±λ and the normalization by C·Σm.
void ImageLoss::BackwardRow(const Frame& frame, int y, ChunkScratch& s, float l1_scale,
                            float ssim_scale) {
  const int n = frame.n;
  const int r = radius_;
  const float* g = kernel_.data();
  const int margin = r * frame.channels;
  const float* maps[3] = {d_mu_.data(), d_xx_.data(), d_xy_.data()};
  const float* const* rows[3];
  float* padded[3];
  for (int j = 0; j < 3; ++j) {
    GatherRows(maps[j], y, frame.height, n, r, zero_row_.data(), s.rows[j]);
    rows[j] = s.rows[j].data();
    padded[j] = s.padded[j].data() + margin;
  }
  for (int j = 0; j < 3; ++j) {
    FilterColumns(rows[j], n, g, r, padded[j]);
    FilterRowHorizontal(padded[j], n, frame.channels, g, r, s.filtered[j].data());
  }
  FillWeights(frame.mask, y, frame.width, frame.channels, s.weight.data());
  const std::size_t offset = static_cast<std::size_t>(y) * n;
  const float* x = frame.rendered + offset;
  const float* t = frame.target + offset;
  const float* w = s.weight.data();
  const float* g_mu = s.filtered[0].data();
  const float* g_xx = s.filtered[1].data();
  const float* g_xy = s.filtered[2].data();
  float* __restrict v_x = frame.grad + offset;
  for (int i = 0; i < n; ++i) {
    const float d = x[i] - t[i];
    const float sign = d > 0.0f ? 1.0f : (d < 0.0f ? -1.0f : 0.0f);
    const float v_ssim = g_mu[i] + 2.0f * x[i] * g_xx[i] + t[i] * g_xy[i];
    v_x[i] = l1_scale * w[i] * sign + ssim_scale * v_ssim;
  }
}

double ImageLoss::Evaluate(const float* rendered, const float* target, int width, int height,
                           int channels, float* grad, const float* mask) {
  MGSO_CHECK(rendered != nullptr && target != nullptr, "null image");
  MGSO_CHECK(width > 0 && height > 0 && channels > 0,
             "bad image size " << width << "x" << height << "x" << channels);
  Resize(width, height, channels);
  const Frame frame{rendered, target, mask, grad, width, height, channels, width * channels};
  RunRows(height, [&](int y, ChunkScratch& s) { ForwardRow(frame, y, s); });

  double ssim_sum = 0.0;
  double l1_sum = 0.0;
  double weight_sum = 0.0;  // C·Σm
  for (int y = 0; y < height; ++y) {
    ssim_sum += row_sums_[3 * y];
    l1_sum += row_sums_[3 * y + 1];
    weight_sum += row_sums_[3 * y + 2];
  }
  const double lambda = static_cast<double>(options_.ssim_weight);
  terms_.l1 = weight_sum > 0.0 ? l1_sum / weight_sum : 0.0;
  terms_.ssim = weight_sum > 0.0 ? ssim_sum / weight_sum : 1.0;
  terms_.loss = (1.0 - lambda) * terms_.l1 + lambda * (1.0 - terms_.ssim);

  if (grad != nullptr) {
    if (weight_sum > 0.0) {
      const auto l1_scale = static_cast<float>((1.0 - lambda) / weight_sum);
      const auto ssim_scale = static_cast<float>(-lambda / weight_sum);
      RunRows(height,
              [&](int y, ChunkScratch& s) { BackwardRow(frame, y, s, l1_scale, ssim_scale); });
    } else {
      std::fill(grad, grad + static_cast<std::size_t>(height) * frame.n, 0.0f);
    }
  }
  return terms_.loss;
}

double Psnr(const float* a, const float* b, int n, double max_value) {
  MGSO_CHECK(a != nullptr && b != nullptr && n > 0, "PSNR of an empty image");
  MGSO_CHECK(max_value > 0.0, "PSNR needs a positive peak value, got " << max_value);
  double squared = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = static_cast<double>(a[i]) - static_cast<double>(b[i]);
    squared += d * d;
  }
  const double peak2 = max_value * max_value;
  const double mse = std::max(squared / n, peak2 * 1e-10);  // 1e-10 ↔ kMaxPsnr = 100 dB
  return 10.0 * std::log10(peak2 / mse);
}

double Ssim(const float* a, const float* b, int width, int height, int channels, ThreadPool* pool) {
  ImageLossOptions options;
  options.ssim_weight = 1.0f;
  ImageLoss loss(options, pool);
  loss.Evaluate(a, b, width, height, channels, nullptr);
  return loss.last_terms().ssim;
}

}  // namespace mgso::splat
