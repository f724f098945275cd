// The training step's exposure: a target taken at another exposure (gain · image + offset)
// trains the map to the reference colours when the step is told that exposure, and not
// when it is not.

#include "mgso/splat/trainer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/util/random.h"

namespace mgso::splat {
namespace {

View SmallView() {
  View view;
  view.camera = PinholeCamera{48, 36, 44.0, 44.0, 23.5, 17.5};
  return view;
}

// A grid of opaque, overlapping Gaussians 2 m ahead covering the view, one colour each.
Gaussians Wall(std::uint64_t seed) {
  SplitMix64 rng(seed);
  const int side = 8;
  Gaussians g = Gaussians::Zeros(side * side, 0);
  for (int i = 0; i < g.size(); ++i) {
    g.position[3 * i + 0] = static_cast<float>(((i % side) - 3.5) * 0.3);
    g.position[3 * i + 1] = static_cast<float>(((i / side) - 3.5) * 0.22);
    g.position[3 * i + 2] = 2.0f;
    for (int d = 0; d < 3; ++d) {
      g.log_scale[3 * i + d] = std::log(0.2f);
      g.color[3 * i + d] = static_cast<float>((rng.Uniform() - 0.5) * 2.5);
    }
    g.rotation[4 * i] = 1.0f;
    g.opacity_logit[i] = 3.0f;
  }
  return g;
}

std::vector<float> RenderColour(const Gaussians& g, const View& view) {
  Renderer renderer;
  return renderer.Render(g, view).color;
}

// Mean |a − b| over the pixels' channels.
double MeanAbsDifference(const std::vector<float>& a, const std::vector<float>& b) {
  double sum = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) sum += static_cast<double>(std::abs(a[k] - b[k]));
  return sum / static_cast<double>(a.size());
}

// Trains a copy of `initial` for `steps` iterations on `target` at `exposure`.
std::vector<float> Trained(const Gaussians& initial, const std::vector<float>& target,
                           ColourAffine exposure, int steps) {
  TrainerOptions options;
  options.densification.interval = 1000000;  // the map's rows stay as they are
  Trainer trainer(options, initial, 2.0f);
  for (int k = 0; k < steps; ++k) trainer.Step(SmallView(), target.data(), nullptr, exposure);
  return RenderColour(trainer.gaussians(), SmallView());
}

TEST(ColourAffine, AppliesAndInverts) {
  const ColourAffine affine{0.5f, 0.1f};
  EXPECT_FLOAT_EQ(affine.Apply(0.8f), 0.5f);
  EXPECT_FLOAT_EQ(affine.Invert(0.5f), 0.8f);
  EXPECT_TRUE(ColourAffine{}.identity());
  EXPECT_FALSE(affine.identity());
}

TEST(Trainer, ExposureOfTheTargetTrainsTheReferenceColours) {
  const Gaussians truth = Wall(1);
  const Gaussians initial = Wall(2);  // same geometry, other colours
  const std::vector<float> reference = RenderColour(truth, SmallView());
  // The same view 1.2 stops darker and with an offset, as a camera's auto exposure gives.
  const ColourAffine exposure{0.45f, 0.03f};
  std::vector<float> darker(reference.size());
  for (std::size_t k = 0; k < darker.size(); ++k) darker[k] = exposure.Apply(reference[k]);

  const int steps = 150;
  const double start = MeanAbsDifference(RenderColour(initial, SmallView()), reference);
  const double plain = MeanAbsDifference(Trained(initial, reference, {}, steps), reference);
  const double compensated =
      MeanAbsDifference(Trained(initial, darker, exposure, steps), reference);
  const double uncompensated = MeanAbsDifference(Trained(initial, darker, {}, steps), reference);
  ASSERT_GT(start, 0.05);
  EXPECT_LT(plain, 0.3 * start);  // measured 0.026 from 0.099
  // Told the exposure, the darker target trains the reference colours about as well as the
  // reference itself; not told, the map learns the darker colours.
  EXPECT_LT(compensated, 1.2 * plain);          // measured 0.027
  EXPECT_GT(uncompensated, 4.0 * compensated);  // measured 0.248
}

}  // namespace
}  // namespace mgso::splat
