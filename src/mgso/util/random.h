#pragma once
// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
// 2014): a tiny generator whose output is specified exactly, so that a seed gives the same
// numbers on every platform and compiler (the std distributions are implementation-defined).
// Pixel selection, the initializer's subsampling and the synthetic scenes draw from it.

#include <cstdint>

namespace mgso {

// SplitMix64's finalizer: a bijective avalanche mix of 64 bits.
inline std::uint64_t Mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

class SplitMix64 {
 public:
  // The raw state: generators started from equal states give equal streams.
  explicit SplitMix64(std::uint64_t state) : state_(state) {}

  std::uint64_t Next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return Mix64(state_);
  }
  // Uniform in [0, n) for n ≥ 1; the modulo bias is below n / 2^64.
  std::uint64_t Below(std::uint64_t n) { return Next() % n; }
  // Uniform in [0, 1): the top 53 bits of Next() as a double.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  std::uint64_t state() const { return state_; }

 private:
  std::uint64_t state_;
};

}  // namespace mgso
