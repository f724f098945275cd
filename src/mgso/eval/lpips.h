#pragma once
// LPIPS v0.1, the learned perceptual distance (Zhang et al. 2018), on the CPU:
//
//   d(x, y) = Σ_l  1/(H_l W_l) Σ_hw  Σ_c w_lc (x̂_lchw − ŷ_lchw)²
//
// where x̂_l are the activations at tap l of the feature network (lpips_weights.h) for the
// scaled input, normalized to unit length over the channels at each pixel
// (x / (|x| + 1e-10), LPIPS's normalize_tensor), and w_l the linear layer of tap l. The
// input goes through LPIPS's ScalingLayer: (x − shift) / scale with shift = (−0.030, −0.088,
// −0.188), scale = (0.458, 0.448, 0.450).
//
// Input range. LPIPS expects images in [−1, 1]. 3DGS's metrics.py (the paper's protocol)
// passes its [0, 1] images unchanged (lpipsPyTorch has no rescaling), which gives other
// numbers; both conventions are offered and the default is the paper's:
//   "3dgs":  x as is, in [0, 1]      (3DGS metrics.py, lpipsPyTorch)
//   "lpips": 2x − 1, in [−1, 1]       (the lpips package with normalize=True, torchmetrics)
//
// The forward pass is float32 (as PyTorch's); convolutions are im2col + GEMM (Eigen) over
// bands of output rows in parallel.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "mgso/eval/lpips_weights.h"
#include "mgso/image/image.h"

namespace mgso {
class ThreadPool;
}  // namespace mgso

namespace mgso::eval {

struct LpipsOptions {
  std::string input = "3dgs";  // "3dgs" or "lpips", see above
  int num_threads = 0;         // 0: one per hardware thread

  template <class V>
  void VisitFields(V&& v) {
    v("input", input);
    v("num_threads", num_threads);
  }
  void Validate() const;  // InputError naming "option lpips.<field>"
};

// A feature map, channels first as PyTorch. [C, H, W]
struct FeatureMap {
  int channels = 0;
  int height = 0;
  int width = 0;
  std::vector<float> data;
  float& at(int c, int y, int x) {
    return data[(static_cast<std::size_t>(c) * height + y) * width + x];
  }
  float at(int c, int y, int x) const {
    return data[(static_cast<std::size_t>(c) * height + y) * width + x];
  }
};

class Lpips {
 public:
  Lpips(LpipsWeights weights, const LpipsOptions& options = {});
  ~Lpips();
  Lpips(Lpips&&) noexcept;
  Lpips& operator=(Lpips&&) noexcept;

  // ReadLpipsWeights + the constructor.
  static Lpips Load(const std::filesystem::path& weights_file, const LpipsOptions& options = {});

  // The distance of two images of the same size (InputError naming them otherwise, or when
  // they are too small for the network: AlexNet needs 31×31, VGG16 16×16).
  double Distance(const ImageRgb8& a, const ImageRgb8& b, const std::string& a_source = "image a",
                  const std::string& b_source = "image b") const;
  // The same for images in [0, 1].
  double Distance(const ImageRgbF& a, const ImageRgbF& b, const std::string& a_source = "image a",
                  const std::string& b_source = "image b") const;

  // The unit-normalized activations at each tap for an image in [0, 1] (for tests).
  std::vector<FeatureMap> Features(const ImageRgbF& image, const std::string& source) const;

  LpipsNet net() const { return weights_.net; }
  const LpipsOptions& options() const { return options_; }
  // A one-line description for reports, e.g. "LPIPS v0.1 vgg, 3DGS input range [0, 1]".
  std::string Description() const;

 private:
  LpipsWeights weights_;
  LpipsOptions options_;
  std::unique_ptr<ThreadPool> pool_;
};

// The layer operations, exposed for the tests' independent reference.
// 2-D convolution with zero padding, PyTorch's definition (cross-correlation).
FeatureMap Conv2d(const FeatureMap& input, const ConvWeights& conv, ThreadPool* pool);
// Max pooling without padding, floor((H − k) / s) + 1 outputs per axis.
FeatureMap MaxPool2d(const FeatureMap& input, int kernel, int stride);

}  // namespace mgso::eval
