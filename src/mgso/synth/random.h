#pragma once
// Deterministic random numbers for scene, texture and trajectory generation.
//
// std::mt19937 is specified exactly, but the std distributions are not (their algorithms are
// implementation-defined), and a synthetic sequence must be the same for a given seed
// wherever it is generated. So the few distributions needed are written here, on SplitMix64
// (Steele et al., "Fast splittable pseudorandom number generators", 2014).
//
// Independent streams come from Fork(tag): generating one part of a scene (a texture, the
// trajectory) never shifts the numbers another part draws, so parts can be generated in any
// order or in parallel and still repeat bit for bit.

#include <cmath>
#include <cstdint>
#include <numbers>

#include "mgso/util/random.h"

namespace mgso::synth {

inline std::uint64_t HashCombine(std::uint64_t a, std::uint64_t b) {
  return Mix64(a ^ Mix64(b + 0x9e3779b97f4a7c15ULL));
}

// A 32-bit integer hash for noise lattices (cheap, well mixed; "lowbias32" by C. Wellons).
inline std::uint32_t Hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : generator_(Mix64(seed ^ 0x5851f42d4c957f2dULL)) {}

  std::uint64_t NextU64() { return generator_.Next(); }
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [lo, hi] (inclusive); the modulo bias is below 2^-32 for small ranges.
  int UniformInt(int lo, int hi) {
    const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo + 1);
    return lo + static_cast<int>(NextU64() % span);
  }
  bool Bernoulli(double p) { return Uniform() < p; }
  // Standard normal (Box-Muller; one value per call, so the stream position stays simple).
  double Normal() {
    const double u1 = 1.0 - Uniform();  // (0, 1]: log is finite
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  // Log-uniform in [lo, hi] (lo > 0): scale-free choices such as shape sizes.
  double LogUniform(double lo, double hi) { return lo * std::exp(Uniform() * std::log(hi / lo)); }

  // An independent stream named by `tag`; does not advance this one.
  Rng Fork(std::uint64_t tag) const { return Rng(HashCombine(generator_.state(), tag)); }

 private:
  SplitMix64 generator_;
};

}  // namespace mgso::synth
