#include "mgso/eval/lpips_weights.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "mgso/util/error.h"
#include "mgso/util/file_read.h"
#include "mgso/util/random.h"

namespace mgso::eval {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the LPIPS weight file is little-endian float32; add a byte swap for this host");

constexpr char kMagic[] = "mgso_lpips 1";
constexpr std::size_t kMaxHeaderLines = 4096;  // a real file has < 100: anything else is junk

using Kind = LpipsLayerSpec::Kind;

LpipsLayerSpec Conv(int index, int in, int out, int kernel, int stride, int padding,
                    bool tap = false) {
  return {Kind::kConv, index, in, out, kernel, stride, padding, tap};
}
LpipsLayerSpec Relu(int index, bool tap = false) {
  return {Kind::kRelu, index, 0, 0, 0, 1, 0, tap};
}
LpipsLayerSpec Pool(int index, int kernel, int stride) {
  return {Kind::kMaxPool, index, 0, 0, kernel, stride, 0, false};
}

// torchvision.models.alexnet().features[0:12].
std::vector<LpipsLayerSpec> AlexNetLayers() {
  return {Conv(0, 3, 64, 11, 4, 2),
          Relu(1, true),
          Pool(2, 3, 2),
          Conv(3, 64, 192, 5, 1, 2),
          Relu(4, true),
          Pool(5, 3, 2),
          Conv(6, 192, 384, 3, 1, 1),
          Relu(7, true),
          Conv(8, 384, 256, 3, 1, 1),
          Relu(9, true),
          Conv(10, 256, 256, 3, 1, 1),
          Relu(11, true)};
}

// torchvision.models.vgg16().features[0:30]: blocks of 3×3 convolutions (padding 1) and
// ReLUs, 2×2 max pooling between blocks, the last ReLU of each block tapped.
std::vector<LpipsLayerSpec> Vgg16Layers() {
  const int blocks[5][2] = {{2, 64}, {2, 128}, {3, 256}, {3, 512}, {3, 512}};
  std::vector<LpipsLayerSpec> layers;
  int index = 0;
  int in = 3;
  for (int b = 0; b < 5; ++b) {
    if (b > 0) layers.push_back(Pool(index++, 2, 2));
    for (int k = 0; k < blocks[b][0]; ++k) {
      layers.push_back(Conv(index++, in, blocks[b][1], 3, 1, 1));
      in = blocks[b][1];
      layers.push_back(Relu(index++, k + 1 == blocks[b][0]));
    }
  }
  return layers;
}

struct TensorEntry {
  std::string name;
  std::vector<std::int64_t> shape;
  std::int64_t count() const {
    std::int64_t n = 1;
    for (std::int64_t d : shape) n *= d;
    return n;
  }
};

std::string ShapeText(const std::vector<std::int64_t>& shape) {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

// The tensors the architecture needs: name → shape.
std::vector<TensorEntry> RequiredTensors(LpipsNet net) {
  std::vector<TensorEntry> tensors;
  for (const LpipsLayerSpec& l : LpipsArchitecture(net)) {
    if (l.kind != Kind::kConv) continue;
    const std::string prefix = "features." + std::to_string(l.index);
    tensors.push_back({prefix + ".weight", {l.out_channels, l.in_channels, l.kernel, l.kernel}});
    tensors.push_back({prefix + ".bias", {l.out_channels}});
  }
  const std::vector<int> taps = LpipsTapChannels(net);
  for (std::size_t k = 0; k < taps.size(); ++k) {
    tensors.push_back({"lin" + std::to_string(k) + ".model.1.weight", {1, taps[k], 1, 1}});
  }
  return tensors;
}

struct Header {
  LpipsNet net = LpipsNet::kVgg;
  std::vector<TensorEntry> tensors;
};

Header ReadHeader(std::istream& in, const std::string& source) {
  Header header;
  std::string line;
  if (!std::getline(in, line) || line != kMagic) {
    throw InputError(source, "not an MGSO LPIPS weight file (the first line must be '" +
                                 std::string(kMagic) + "', see docs/eval.md)");
  }
  bool have_net = false;
  for (std::size_t number = 2; number < kMaxHeaderLines; ++number) {
    if (!std::getline(in, line)) throw InputError(source, "the header has no 'end_header' line");
    if (line == "end_header") {
      if (!have_net) throw InputError(source, "the header has no 'net alex|vgg' line");
      return header;
    }
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "net") {
      std::string name;
      words >> name;
      if (name != "alex" && name != "vgg") {
        throw InputError(source, static_cast<int>(number),
                         "unknown net '" + name + "' (alex or vgg)");
      }
      header.net = name == "alex" ? LpipsNet::kAlex : LpipsNet::kVgg;
      have_net = true;
    } else if (keyword == "tensor") {
      TensorEntry entry;
      words >> entry.name;
      std::int64_t d = 0;
      while (words >> d) {
        if (d <= 0 || d > (1 << 24)) {
          throw InputError(source, static_cast<int>(number), "bad dimension in '" + line + "'");
        }
        entry.shape.push_back(d);
      }
      if (entry.name.empty() || entry.shape.empty() || !words.eof()) {
        throw InputError(source, static_cast<int>(number),
                         "expected 'tensor NAME D0 [D1 ...]', got '" + line + "'");
      }
      header.tensors.push_back(std::move(entry));
    } else if (!keyword.empty() && keyword != "comment") {
      throw InputError(source, static_cast<int>(number), "unknown header line '" + line + "'");
    }
  }
  throw InputError(source, "the header has no 'end_header' line");
}

void ReadFloats(std::istream& in, std::int64_t count, const std::string& source,
                const std::string& name, std::vector<float>* out) {
  out->resize(static_cast<std::size_t>(count));
  in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(count * 4));
  for (float v : *out) {
    if (!std::isfinite(v)) throw InputError(source, "tensor " + name + " holds a non-finite value");
  }
}

void WriteTensor(std::ostream& out, const std::vector<float>& values) {
  out.write(reinterpret_cast<const char*>(values.data()),
            static_cast<std::streamsize>(values.size() * sizeof(float)));
}

}  // namespace

std::string LpipsNetName(LpipsNet net) { return net == LpipsNet::kAlex ? "alex" : "vgg"; }

const std::vector<LpipsLayerSpec>& LpipsArchitecture(LpipsNet net) {
  static const std::vector<LpipsLayerSpec> alex = AlexNetLayers();
  static const std::vector<LpipsLayerSpec> vgg = Vgg16Layers();
  return net == LpipsNet::kAlex ? alex : vgg;
}

std::vector<int> LpipsTapChannels(LpipsNet net) {
  std::vector<int> channels;
  int current = 3;
  for (const LpipsLayerSpec& l : LpipsArchitecture(net)) {
    if (l.kind == Kind::kConv) current = l.out_channels;
    if (l.tap) channels.push_back(current);
  }
  return channels;
}

LpipsWeights ReadLpipsWeights(const std::filesystem::path& path) {
  const std::string source = path.string();
  CheckReadableFile(path, MaxInMemoryFileBytes());
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(source, "cannot open the LPIPS weight file");
  const Header header = ReadHeader(in, source);
  const std::streamoff data_begin = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff data_bytes = in.tellg() - data_begin;
  std::int64_t expected = 0;
  for (const TensorEntry& t : header.tensors) expected += 4 * t.count();
  if (data_bytes != expected) {
    throw InputError(source, "the header lists " + std::to_string(expected) +
                                 " bytes of tensor data but the file has " +
                                 std::to_string(data_bytes) + " (truncated or not float32?)");
  }
  in.seekg(data_begin);

  std::map<std::string, std::vector<float>> values;
  std::map<std::string, std::vector<std::int64_t>> shapes;
  for (const TensorEntry& t : header.tensors) {
    std::vector<float> data;
    ReadFloats(in, t.count(), source, t.name, &data);
    shapes[t.name] = t.shape;
    values[t.name] = std::move(data);
  }
  if (!in) throw InputError(source, "could not read the tensor data");

  LpipsWeights weights;
  weights.net = header.net;
  for (const TensorEntry& required : RequiredTensors(header.net)) {
    const auto it = shapes.find(required.name);
    if (it == shapes.end()) {
      throw InputError(source, "missing tensor " + required.name + " " + ShapeText(required.shape) +
                                   " of the " + LpipsNetName(header.net) + " LPIPS network");
    }
    if (it->second != required.shape) {
      throw InputError(source, "tensor " + required.name + " has shape " + ShapeText(it->second) +
                                   ", the " + LpipsNetName(header.net) + " network needs " +
                                   ShapeText(required.shape));
    }
  }
  for (const LpipsLayerSpec& l : LpipsArchitecture(header.net)) {
    if (l.kind != Kind::kConv) continue;
    const std::string prefix = "features." + std::to_string(l.index);
    weights.convs.push_back({l.in_channels, l.out_channels, l.kernel, l.stride, l.padding,
                             std::move(values[prefix + ".weight"]),
                             std::move(values[prefix + ".bias"])});
  }
  for (std::size_t k = 0; k < LpipsTapChannels(header.net).size(); ++k) {
    weights.linear.push_back(std::move(values["lin" + std::to_string(k) + ".model.1.weight"]));
  }
  return weights;
}

void WriteLpipsWeights(const std::filesystem::path& path, const LpipsWeights& weights) {
  const std::vector<TensorEntry> tensors = RequiredTensors(weights.net);
  std::vector<const std::vector<float>*> data;
  for (const ConvWeights& c : weights.convs) {
    data.push_back(&c.weight);
    data.push_back(&c.bias);
  }
  for (const std::vector<float>& l : weights.linear) data.push_back(&l);
  MGSO_CHECK(data.size() == tensors.size(),
             "LPIPS weights have " << data.size() << " tensors, expected " << tensors.size());
  std::ostringstream header;
  header << kMagic << "\nnet " << LpipsNetName(weights.net) << "\n";
  for (std::size_t i = 0; i < tensors.size(); ++i) {
    MGSO_CHECK(static_cast<std::int64_t>(data[i]->size()) == tensors[i].count(),
               "tensor " << tensors[i].name << " has " << data[i]->size() << " values");
    header << "tensor " << tensors[i].name;
    for (std::int64_t d : tensors[i].shape) header << " " << d;
    header << "\n";
  }
  header << "end_header\n";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path.string(), "cannot write the LPIPS weight file");
  out << header.str();
  for (const std::vector<float>* values : data) WriteTensor(out, *values);
  if (!out) throw InputError(path.string(), "could not write the LPIPS weight file");
}

LpipsWeights RandomLpipsWeights(LpipsNet net, std::uint64_t seed) {
  SplitMix64 rng(seed);
  auto uniform = [&] { return rng.Uniform(); };
  LpipsWeights weights;
  weights.net = net;
  for (const LpipsLayerSpec& l : LpipsArchitecture(net)) {
    if (l.kind != Kind::kConv) continue;
    ConvWeights c{l.in_channels, l.out_channels, l.kernel, l.stride, l.padding, {}, {}};
    // Uniform with the variance 2 / fan_in (He): activations keep their scale through the
    // ReLUs, so deep taps are neither zero nor huge.
    const double fan_in = static_cast<double>(l.in_channels) * l.kernel * l.kernel;
    const double bound = std::sqrt(6.0 / fan_in);
    c.weight.resize(static_cast<std::size_t>(l.out_channels) * fan_in);
    for (float& w : c.weight) w = static_cast<float>(bound * (2.0 * uniform() - 1.0));
    c.bias.resize(static_cast<std::size_t>(l.out_channels));
    for (float& b : c.bias) b = static_cast<float>(0.1 * (2.0 * uniform() - 1.0));
    weights.convs.push_back(std::move(c));
  }
  for (int channels : LpipsTapChannels(net)) {
    std::vector<float> lin(static_cast<std::size_t>(channels));
    for (float& w : lin) w = static_cast<float>(0.1 * uniform());
    weights.linear.push_back(std::move(lin));
  }
  return weights;
}

}  // namespace mgso::eval
