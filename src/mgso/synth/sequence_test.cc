#include "mgso/synth/sequence.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mgso/testing/synth_test_util.h"
#include "mgso/util/thread_pool.h"

namespace mgso::synth {
namespace {

SynthOptions SmallOptions() { return testing::SmallSequence(); }

double MeanAbsDifference(const ImageRgb8& a, const ImageRgb8& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.num_values(); ++i) sum += std::abs(a.data()[i] - b.data()[i]);
  return sum / static_cast<double>(a.num_values());
}

TEST(SequenceGenerator, FramesRepeatForASeedAndDifferAcrossSeeds) {
  SynthOptions options = SmallOptions();
  const SequenceGenerator a(options);
  options.threads = 1;
  const SequenceGenerator b(options);
  options.seed = 1;
  const SequenceGenerator c(options);
  const SynthFrame fa = a.RenderFrame(5);
  const SynthFrame fb = b.RenderFrame(5);
  const SynthFrame fc = c.RenderFrame(5);
  EXPECT_EQ(MeanAbsDifference(fa.rgb, fb.rgb), 0.0);  // whatever the thread count
  EXPECT_GT(MeanAbsDifference(fa.rgb, fc.rgb), 5.0);
  EXPECT_DOUBLE_EQ(fa.timestamp, 1.166667);  // 1 + 5 / 30, to the microsecond
  EXPECT_THROW(a.RenderFrame(30), InputError);
}

TEST(SequenceGenerator, MotionBlurAveragesAroundTheGroundTruthPose) {
  SynthOptions options = SmallOptions();
  options.photometric.exposure_ms = 30.0;  // a long exposure: visible blur
  options.render.psf_sigma_px = 0.0;       // compare motion blur alone
  const SequenceGenerator sharp(options);
  options.photometric.motion_blur = true;
  const SequenceGenerator blurred(options);
  const SynthFrame a = sharp.RenderFrame(12);
  const SynthFrame b = blurred.RenderFrame(12);
  // Same pose, same depth (from the mid-exposure pose); a softer but similar image.
  EXPECT_TRUE(std::equal(a.depth.data(), a.depth.data() + a.depth.num_values(), b.depth.data()));
  const double difference = MeanAbsDifference(a.rgb, b.rgb);
  EXPECT_GT(difference, 0.2);
  EXPECT_LT(difference, 12.0);
}

TEST(SceneLibrary, ScenesDoNotDependOnThreads) {
  ThreadPool pool(2);
  const Scene a = MakeScene("office", 2, testing::FastQuality(), &pool);
  const Scene b = MakeScene("office", 2, testing::FastQuality(), nullptr);
  const PinholeCamera camera{80, 60, 62.5, 62.5, 39.5, 29.5};
  const SE3d pose = testing::LookAt(Vec3d(0, 0, 1.4), Vec3d(1, 1, 1.2));
  const ImageRgb8 ra = Renderer(a, camera, {}, 1).Render(pose).rgb;
  const ImageRgb8 rb = Renderer(b, camera, {}, 1).Render(pose).rgb;
  EXPECT_EQ(MeanAbsDifference(ra, rb), 0.0);
  EXPECT_THROW(MakeScene("garage", 0), InputError);
}

}  // namespace
}  // namespace mgso::synth
