#pragma once
// The photometric loss of 3DGS training and the image-quality metrics of its evaluation.
//
//   L = (1 − λ)·L1 + λ·(1 − SSIM)                                       (3DGS, λ = 0.2)
//
// L1 is the mean of |r − t| over pixels and channels; SSIM is the mean of the SSIM map
// (Wang et al. 2004, eq. 13) computed per channel with an 11×11 Gaussian window, σ = 1.5:
//
//   S = (2 μx μy + C1)(2 σxy + C2) / ((μx² + μy² + C1)(σx² + σy² + C2)),
//   C1 = 0.01², C2 = 0.03² (intensities in [0, 1]),
//
// where μ, σ², σxy are Gaussian-weighted local means, variances and covariance. This is
// 3DGS's `utils/loss_utils.py::ssim`: the symmetric, normalized window g gᵀ (OpenSplat's
// asymmetric window is a bug we do not copy), and a "same"-size output.
//
// Border convention: zero padding (the window radius, 5 px), as conv2d(padding = 5) in
// 3DGS. Outside the image, x, y, x², y² and xy all count as 0 and the window weights are
// not renormalized, so near the border the local means are pulled towards 0. The SSIM map
// has one value per pixel and channel, and all of them enter the mean.
//
// Precision: the maps are filtered in float (as 3DGS does on the GPU) and the means are
// summed in double; the mean SSIM agrees with a double-precision direct 2-D convolution to
// better than 1e-6 on images in [0, 1].
//
// Images are row-major floats with interleaved channels, [H·W·C] (raster_types.h).

#include <functional>
#include <string_view>
#include <vector>

namespace mgso {
class ThreadPool;
}  // namespace mgso

namespace mgso::splat {

struct ImageLossOptions {
  float ssim_weight = 0.2f;  // λ, in [0, 1]
  int window = 11;           // Gaussian window width in pixels (odd)
  float sigma = 1.5f;        // Gaussian window standard deviation in pixels

  template <class V>
  void VisitFields(V&& v) {
    v("ssim_weight", ssim_weight);
    v("window", window);
    v("sigma", sigma);
  }
  // Errors name the options as `at` + field, their place in the configuration (default:
  // `mgso train`'s).
  void Validate(
      std::string_view at = "splat.loss.") const;  // throws InputError naming "splat.loss.<field>"
};

// The normalized 1-D Gaussian g[k] ∝ exp(−(k − r)² / (2σ²)), k = 0 … window − 1,
// r = window / 2: symmetric (g[k] = g[window − 1 − k]) and summing to 1. The 2-D window is
// g gᵀ. [window]
std::vector<float> GaussianWindow(int window, float sigma);

// The parts of the last Evaluate.
struct ImageLossTerms {
  double l1 = 0.0;    // (weighted) mean |r − t|
  double ssim = 1.0;  // (weighted) mean of the SSIM map
  double loss = 0.0;  // (1 − λ)·l1 + λ·(1 − ssim)
};

// Reusable evaluator: keeps its scratch buffers, so that after the first call at an image
// size, calls allocate nothing. Rows are processed in parallel on the given pool; every
// row's values are computed the same way whatever the thread count and the per-row sums
// are reduced in row order, so results repeat bit for bit for any pool.
//
// Not thread-safe: one Evaluate at a time per object.
class ImageLoss {
 public:
  using Options = ImageLossOptions;

  // pool may be null (everything runs on the calling thread); it is not owned and must
  // outlive this object.
  explicit ImageLoss(const Options& options = {}, ThreadPool* pool = nullptr);
  ~ImageLoss();
  ImageLoss(ImageLoss&&) noexcept;
  ImageLoss& operator=(ImageLoss&&) noexcept;

  // Returns L for a rendered image against a target, both [H·W·C] (C ≥ 1).
  //
  // grad (may be null): receives ∂L/∂rendered, [H·W·C]; it must not alias the inputs. The
  // L1 part uses the subgradient sign(r − t), 0 where r = t.
  //
  // mask (may be null): per-pixel weights m in [0, 1], [H·W], shared by the channels. Both
  // terms become weighted means: L1 = Σ m |r − t| / (C·Σ m) and SSIM = Σ m S / (C·Σ m).
  // Masked-out pixels still enter the windows of their neighbours (the SSIM map is computed
  // on the whole image, then averaged with the weights). With Σ m = 0, L = 0 (L1 = 0,
  // SSIM = 1) and the gradient is 0.
  double Evaluate(const float* rendered, const float* target, int width, int height, int channels,
                  float* grad, const float* mask = nullptr);

  // Another pool for the next calls (null: the calling thread only); same rules as the
  // constructor's.
  void set_pool(ThreadPool* pool) { pool_ = pool; }

  const ImageLossTerms& last_terms() const { return terms_; }
  const Options& options() const { return options_; }

 private:
  struct ChunkScratch;
  struct Frame;

  void Resize(int width, int height, int channels);
  void ForwardRow(const Frame& frame, int y, ChunkScratch& scratch);
  void BackwardRow(const Frame& frame, int y, ChunkScratch& scratch, float l1_scale,
                   float ssim_scale);
  void RunRows(int height, const std::function<void(int, ChunkScratch&)>& row_fn);

  Options options_;
  ThreadPool* pool_ = nullptr;
  std::vector<float> kernel_;  // [window] GaussianWindow(window, sigma)
  int radius_ = 0;             // window / 2

  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  // ∂S/∂μx, ∂S/∂E[x²], ∂S/∂E[xy] per output pixel, times its weight. [H·W·C] each
  std::vector<float> d_mu_;
  std::vector<float> d_xx_;
  std::vector<float> d_xy_;
  std::vector<float> zero_row_;       // [W·C] zeros: the rows outside the image
  std::vector<double> row_sums_;      // [H, 3]: Σ w·S, Σ w·|r − t|, Σ w per row
  std::vector<ChunkScratch> chunks_;  // one per parallel chunk of rows
  ImageLossTerms terms_;
};

// Peak signal-to-noise ratio over n values: 20·log10(max_value / √MSE), as 3DGS's
// `utils/image_utils.py::psnr`. MSE is floored at max_value²·10⁻¹⁰, so identical inputs
// give kMaxPsnr = 100 dB rather than +∞ (means over images stay finite).
inline constexpr double kMaxPsnr = 100.0;
double Psnr(const float* a, const float* b, int n, double max_value = 1.0);

// Mean SSIM of two [H·W·C] images with the default window (11×11, σ = 1.5, zero padding;
// 3DGS's metrics.py). Symmetric in a and b up to float rounding.
double Ssim(const float* a, const float* b, int width, int height, int channels,
            ThreadPool* pool = nullptr);

}  // namespace mgso::splat
