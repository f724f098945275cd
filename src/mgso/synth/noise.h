#pragma once
// Band-limited gradient noise on a lattice that wraps, and its fractal (multi-octave) sum:
// the basis of every procedural texture, made periodic so that the textures tile.
//
// A fractal sum whose octave amplitudes halve as the frequency doubles has an amplitude
// spectrum falling as 1/f, the spectrum of natural images (Field, "Relations between the
// statistics of natural images and the response properties of cortical cells", 1987), which
// is what a direct photometric odometry sees in real scenes: texture at every scale.

#include <cstdint>

namespace mgso::synth {

// Perlin's gradient noise in 2D with the quintic fade ("Improving noise", 2002), on a lattice
// of period_x × period_y cells that wraps around: noise(x + period_x, y) = noise(x, y).
class TileableNoise {
 public:
  explicit TileableNoise(std::uint64_t seed);

  // Noise at (x, y) in lattice cells. Zero mean, about [-1, 1] (standard deviation ~0.3).
  // `layer` selects an independent noise field (e.g. one per octave).
  float operator()(double x, double y, int period_x, int period_y, int layer = 0) const;

 private:
  std::uint32_t seed_;
};

struct FractalNoiseParams {
  // Lattice cells across the texture in x and y at the coarsest octave; each octave doubles
  // both, so the sum stays periodic over the texture.
  int cells_x = 4;
  int cells_y = 4;
  int octaves = 6;
  // Amplitude ratio between successive octaves: 0.5 gives the 1/f spectrum; larger values
  // are rougher, smaller smoother.
  float gain = 0.5f;
  int layer = 0;  // selects an independent field
};

// Fractal sum at texture fraction (fx, fy) in [0, 1)² (periodic in both), normalized to a
// standard deviation of about 1/3 whatever the octave count and gain.
float FractalNoise(const TileableNoise& noise, double fx, double fy,
                   const FractalNoiseParams& params);

}  // namespace mgso::synth
