#pragma once
// The networks of LPIPS v0.1 (Zhang et al., "The Unreasonable Effectiveness of Deep Features
// as a Perceptual Metric", CVPR 2018) and their weight file.
//
// Architectures: torchvision's `alexnet().features` (up to relu5) or `vgg16().features` (up
// to relu5_3), the activations after the ReLUs LPIPS taps (AlexNet: features 1, 4, 7, 9,
// 11; VGG16: 3, 8, 15, 22, 29), and one 1×1 linear layer per tap without bias (`lin0` ..
// `lin4`). The network weights cannot be downloaded here: they are read from a file the user
// converts once (docs/eval.md shows the conversion from the PyTorch weights).
//
// File format "mgso_lpips 1": an ASCII header, then raw little-endian float32 data.
//
//   mgso_lpips 1
//   net vgg                                  (or alex)
//   tensor features.0.weight 64 3 3 3        (name, then the shape, PyTorch's order)
//   tensor features.0.bias 64
//   ...
//   tensor lin0.model.1.weight 1 64 1 1
//   ...
//   end_header
//   <the tensors' values in header order, each in PyTorch's contiguous (row-major) order:
//    a convolution weight is [out][in][kh][kw]>
//
// Names are the PyTorch state_dict keys: torchvision's `features.<i>.weight|bias` and the
// official LPIPS weights' `lin<k>.model.1.weight`. Every tensor the architecture needs must
// be there with its exact shape; other tensors (e.g. a classifier) are skipped.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mgso::eval {

enum class LpipsNet { kAlex, kVgg };

std::string LpipsNetName(LpipsNet net);  // "alex", "vgg"

// One layer of the feature network.
struct LpipsLayerSpec {
  enum class Kind { kConv, kRelu, kMaxPool };
  Kind kind = Kind::kConv;
  int index = 0;        // position in torchvision's `features` (the state_dict key)
  int in_channels = 0;  // kConv
  int out_channels = 0;
  int kernel = 0;    // kConv, kMaxPool
  int stride = 1;    // kConv, kMaxPool
  int padding = 0;   // kConv (zero padding); max pooling has none (ceil_mode false)
  bool tap = false;  // LPIPS compares the activations after this layer
};

// The layers up to the last tap, in order.
const std::vector<LpipsLayerSpec>& LpipsArchitecture(LpipsNet net);
// Channels of each tap (AlexNet 64 192 384 256 256; VGG16 64 128 256 512 512).
std::vector<int> LpipsTapChannels(LpipsNet net);

struct ConvWeights {
  int in_channels = 0;
  int out_channels = 0;
  int kernel = 0;
  int stride = 1;
  int padding = 0;
  std::vector<float> weight;  // [out, in, kernel, kernel]
  std::vector<float> bias;    // [out]
};

struct LpipsWeights {
  LpipsNet net = LpipsNet::kVgg;
  std::vector<ConvWeights> convs;          // the kConv layers of LpipsArchitecture, in order
  std::vector<std::vector<float>> linear;  // per tap: [channels] the lin layer's weights
};

// Throws InputError(path, problem) for a missing or malformed file: a wrong first line, an
// unknown net, a malformed tensor line, a missing tensor or one of the wrong shape, data
// shorter or longer than the header says, a non-finite value.
LpipsWeights ReadLpipsWeights(const std::filesystem::path& path);
// Writes the format above (the tensors the architecture needs, nothing else).
void WriteLpipsWeights(const std::filesystem::path& path, const LpipsWeights& weights);

// Weights of the right shapes drawn from a seed (He-scaled convolutions, small biases,
// non-negative linear weights as trained LPIPS has): for tests and timing, not a metric.
LpipsWeights RandomLpipsWeights(LpipsNet net, std::uint64_t seed);

}  // namespace mgso::eval
