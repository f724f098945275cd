#pragma once
// Dense images: row-major, channels interleaved, no row padding, 64-byte aligned storage
// (so SIMD loads of a row start are aligned for widths that are multiples of 16 floats).
// Pixel (x, y) is column x, row y; its centre is at integer coordinates (DESIGN.md).

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include "mgso/util/error.h"

namespace mgso {

template <typename T, std::size_t kAlignment = 64>
struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() = default;
  template <typename U>
  explicit AlignedAllocator(const AlignedAllocator<U, kAlignment>&) {}
  template <typename U>
  struct rebind {
    using other = AlignedAllocator<U, kAlignment>;
  };
  T* allocate(std::size_t n) {
    if (n == 0) return nullptr;
    const std::size_t bytes = (n * sizeof(T) + kAlignment - 1) / kAlignment * kAlignment;
    void* p = std::aligned_alloc(kAlignment, bytes);
    if (p == nullptr) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) { std::free(p); }
  bool operator==(const AlignedAllocator&) const { return true; }
  bool operator!=(const AlignedAllocator&) const { return false; }
};

template <typename T, int kChannels = 1>
class Image {
 public:
  using Scalar = T;
  static constexpr int kNumChannels = kChannels;

  Image() = default;
  // Value-initialized (zero) pixels.
  Image(int width, int height) : Image(width, height, T{}) {}
  Image(int width, int height, T fill) : width_(width), height_(height) {
    MGSO_CHECK(width >= 0 && height >= 0, "bad image size " << width << "x" << height);
    data_.assign(static_cast<std::size_t>(width) * height * kChannels, fill);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  static constexpr int channels() { return kChannels; }
  std::size_t num_pixels() const { return static_cast<std::size_t>(width_) * height_; }
  std::size_t num_values() const { return data_.size(); }
  bool empty() const { return data_.empty(); }
  bool SameSize(int width, int height) const { return width_ == width && height_ == height; }
  template <typename U, int C>
  bool SameSize(const Image<U, C>& other) const {
    return SameSize(other.width(), other.height());
  }

  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  T* row(int y) { return data_.data() + static_cast<std::size_t>(y) * width_ * kChannels; }
  const T* row(int y) const {
    return data_.data() + static_cast<std::size_t>(y) * width_ * kChannels;
  }

  T& operator()(int x, int y, int c = 0) { return row(y)[x * kChannels + c]; }
  const T& operator()(int x, int y, int c = 0) const { return row(y)[x * kChannels + c]; }
  // Flat index of pixel (x, y) (without the channel factor).
  int Index(int x, int y) const { return y * width_ + x; }

  bool InBounds(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  void Fill(T value) { data_.assign(data_.size(), value); }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<T, AlignedAllocator<T>> data_;
};

using ImageU8 = Image<std::uint8_t, 1>;
using ImageU16 = Image<std::uint16_t, 1>;
using ImageRgb8 = Image<std::uint8_t, 3>;
using ImageF = Image<float, 1>;
using ImageRgbF = Image<float, 3>;
// Per pixel (I, dI/dx, dI/dy), the layout DSO's tracking and BA read.
using ImageGradF = Image<float, 3>;

}  // namespace mgso
