#include "mgso/odometry/front_end/pixel_selector.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/image/convert.h"
#include "mgso/synth/sequence.h"
#include "mgso/util/options.h"

namespace mgso::odometry {
namespace {

constexpr int kTargets[] = {500, 1000, 2000, 4000, 8000};

FramePyramid RenderPyramid(const std::string& scene, int index) {
  synth::SynthOptions options;
  options.scene = scene;
  options.frames = 10;
  options.width = 640;
  options.height = 480;
  const synth::SequenceGenerator generator(options, synth::RenderCacheFromEnvironment());
  return BuildFramePyramid(RgbToGray(generator.RenderFrame(index).rgb), generator.camera());
}

PinholeCamera SelectorTestCamera(int w, int h) {
  return {w, h, 0.8 * w, 0.8 * w, (w - 1) / 2.0, (h - 1) / 2.0};
}

// Rendered frames are built once for the suite (the scene build and render take about a
// second each).
class PixelSelectorSynth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    room_ = std::make_unique<FramePyramid>(RenderPyramid("room", 0));
    office_ = std::make_unique<FramePyramid>(RenderPyramid("office", 0));
  }
  static void TearDownTestSuite() {
    room_.reset();
    office_.reset();
  }
  static const FramePyramid& room() { return *room_; }
  static const FramePyramid& office() { return *office_; }

  static void ExpectCountNearTarget(const std::vector<SelectedPixel>& pixels, int target,
                                    const std::string& what) {
    const double count = static_cast<double>(pixels.size());
    EXPECT_GE(count, 0.9 * target) << what << " target " << target;
    EXPECT_LE(count, 1.1 * target) << what << " target " << target;
  }

  static void ExpectValidSelection(const FramePyramid& frame,
                                   const std::vector<SelectedPixel>& pixels, int border) {
    std::set<std::pair<int, int>> seen;
    for (const SelectedPixel& p : pixels) {
      ASSERT_GE(p.x, border);
      ASSERT_GE(p.y, border);
      ASSERT_LE(p.x, frame.width() - 1 - border);
      ASSERT_LE(p.y, frame.height() - 1 - border);
      ASSERT_TRUE(p.type == 1 || p.type == 2 || p.type == 4) << p.type;
      ASSERT_TRUE(seen.emplace(p.x, p.y).second) << "duplicate " << p.x << "," << p.y;
    }
  }

 private:
  static inline std::unique_ptr<FramePyramid> room_;
  static inline std::unique_ptr<FramePyramid> office_;
};

TEST_F(PixelSelectorSynth, CountWithinTenPercentWithFreshSelectors) {
  for (const auto* frame : {&room(), &office()}) {
    const std::string what = frame == &room() ? "room" : "office";
    for (const int target : kTargets) {
      PixelSelector selector;
      const auto pixels = selector.Select(*frame, target);
      ExpectCountNearTarget(pixels, target, what);
      ExpectValidSelection(*frame, pixels, selector.options().border);
    }
  }
}

TEST_F(PixelSelectorSynth, CountWithinTenPercentWithAReusedSelector) {
  // As in a run: one selector, its potential carried from call to call, targets changing.
  for (const auto* frame : {&room(), &office()}) {
    const std::string what = frame == &room() ? "room" : "office";
    PixelSelector selector;
    for (const int target : {2000, 2000, 8000, 500, 4000, 1000, 8000, 2000, 500, 500}) {
      const auto pixels = selector.Select(*frame, target);
      ExpectCountNearTarget(pixels, target, what);
      ExpectValidSelection(*frame, pixels, selector.options().border);
    }
  }
}

TEST_F(PixelSelectorSynth, SpreadsOverEveryTexturedCell) {
  constexpr int kCell = 64;
  for (const auto* frame : {&room(), &office()}) {
    const std::string what = frame == &room() ? "room" : "office";
    PixelSelector selector;
    const auto pixels = selector.Select(*frame, 2000);
    const ImageF thresholds = selector.BlockThresholds(*frame);
    const int bs = selector.options().block_size;
    const int border = selector.options().border;
    const int cells_x = (frame->width() + kCell - 1) / kCell;
    const int cells_y = (frame->height() + kCell - 1) / kCell;
    std::vector<int> textured(cells_x * cells_y, 0);
    std::vector<int> selected(cells_x * cells_y, 0);
    for (int y = border; y < frame->height() - border; ++y) {
      for (int x = border; x < frame->width() - border; ++x) {
        if (frame->squared_gradients[0](x, y) > thresholds(x / bs, y / bs)) {
          ++textured[(y / kCell) * cells_x + x / kCell];
        }
      }
    }
    for (const SelectedPixel& p : pixels) ++selected[(p.y / kCell) * cells_x + p.x / kCell];
    int num_textured = 0;
    for (int c = 0; c < cells_x * cells_y; ++c) {
      // "Textured": at least 1 % of the cell's pixels beat their block's threshold.
      if (textured[c] < kCell * kCell / 100) continue;
      ++num_textured;
      EXPECT_GE(selected[c], 1) << what << " cell " << c % cells_x << "," << c / cells_x << " with "
                                << textured[c] << " pixels above threshold";
    }
    EXPECT_GT(num_textured, cells_x * cells_y / 2) << what;
  }
}

TEST_F(PixelSelectorSynth, CellsFollowDsoRules) {
  // Without subsampling (a target above the count, no re-run) every cell obeys select():
  // each pot cell with a pixel above TH holds exactly one type-1 pixel, which is above TH;
  // a type-2 pixel's 2pot cell has no pixel above TH and it beats 0.75·TH at level 1; a
  // type-4 pixel's 4pot cell has no pixel above TH at level 0 or 0.75·TH at level 1.
  PixelSelector::Options options;
  options.max_reruns = 0;
  PixelSelector selector(options);
  const FramePyramid& frame = office();
  const auto pixels = selector.Select(frame, 1000000);
  ASSERT_EQ(static_cast<int>(pixels.size()), selector.last_candidates());
  const int pot = selector.last_potential();
  const ImageF thresholds = selector.BlockThresholds(frame);
  const int w = frame.width();
  const int h = frame.height();
  const int border = options.border;
  const int bs = options.block_size;
  auto th = [&](int x, int y) { return thresholds(x / bs, y / bs); };
  auto passes0 = [&](int x, int y) { return frame.squared_gradients[0](x, y) > th(x, y); };
  auto passes1 = [&](int x, int y) {
    return frame.squared_gradients[1](x >> 1, y >> 1) > th(x, y) * 0.75f;
  };
  auto passes2 = [&](int x, int y) {
    return frame.squared_gradients[2](x >> 2, y >> 2) > th(x, y) * 0.75f * 0.75f * 0.75f;
  };
  // Whether any selectable pixel of the cell of size `size` around (x, y) satisfies `test`.
  auto any_in_cell = [&](int x, int y, int size, auto test) {
    const int x0 = x / size * size;
    const int y0 = y / size * size;
    for (int yy = std::max(y0, border); yy < std::min(y0 + size, h - border); ++yy) {
      for (int xx = std::max(x0, border); xx < std::min(x0 + size, w - border); ++xx) {
        if (test(xx, yy)) return true;
      }
    }
    return false;
  };
  const int cells_x = (w + pot - 1) / pot;
  std::vector<int> type1_per_cell(cells_x * ((h + pot - 1) / pot), 0);
  int counts[5] = {0, 0, 0, 0, 0};
  for (const SelectedPixel& p : pixels) {
    ++counts[p.type];
    if (p.type == 1) {
      EXPECT_TRUE(passes0(p.x, p.y));
      ++type1_per_cell[(p.y / pot) * cells_x + p.x / pot];
    } else if (p.type == 2) {
      EXPECT_TRUE(passes1(p.x, p.y));
      EXPECT_FALSE(any_in_cell(p.x, p.y, 2 * pot, passes0)) << p.x << "," << p.y;
    } else {
      EXPECT_TRUE(passes2(p.x, p.y));
      EXPECT_FALSE(any_in_cell(p.x, p.y, 4 * pot, passes0)) << p.x << "," << p.y;
      EXPECT_FALSE(any_in_cell(p.x, p.y, 4 * pot, passes1)) << p.x << "," << p.y;
    }
  }
  for (int cy = 0; cy * pot < h; ++cy) {
    for (int cx = 0; cx * pot < w; ++cx) {
      const bool expected = any_in_cell(cx * pot, cy * pot, pot, passes0);
      EXPECT_EQ(type1_per_cell[cy * cells_x + cx], expected ? 1 : 0) << cx << "," << cy;
    }
  }
  // The low-texture office uses all three types.
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
  EXPECT_GT(counts[4], 0);
}

TEST_F(PixelSelectorSynth, DeterministicForASeed) {
  PixelSelector a;
  PixelSelector b;
  for (const int target : {2000, 500, 8000}) {
    EXPECT_EQ(a.Select(room(), target), b.Select(room(), target)) << target;
  }
  // A reset potential repeats the first call.
  PixelSelector c;
  const auto first = c.Select(room(), 1000);
  c.Select(room(), 8000);
  c.ResetPotential();
  EXPECT_EQ(c.potential(), c.options().initial_potential);
  EXPECT_EQ(c.Select(room(), 1000), first);

  PixelSelector::Options other_seed;
  other_seed.seed = 7;
  PixelSelector d(other_seed);
  PixelSelector e;
  EXPECT_NE(d.Select(room(), 2000), e.Select(room(), 2000));
}

TEST_F(PixelSelectorSynth, PotentialAdaptsToTheTarget) {
  PixelSelector selector;
  selector.Select(room(), 500);
  const int coarse = selector.potential();
  selector.Select(room(), 8000);
  const int fine = selector.potential();
  EXPECT_GT(coarse, fine);
  EXPECT_GE(fine, 1);
  // A second call with the same target starts at the adapted potential and needs no re-run
  // to stay within the bounds.
  selector.Select(room(), 2000);
  const int adapted = selector.potential();
  selector.Select(room(), 2000);
  EXPECT_EQ(selector.last_potential(), adapted);
}

TEST_F(PixelSelectorSynth, HigherThresholdFactorKeepsFewerCandidates) {
  PixelSelector::Options options;
  options.max_reruns = 0;  // compare at one potential
  PixelSelector normal(options);
  PixelSelector strict(options);
  normal.Select(room(), 2000, 1.0f);
  strict.Select(room(), 2000, 2.0f);
  EXPECT_LT(strict.last_candidates(), normal.last_candidates());
}

// One level whose squared gradients are set by hand (the intensity is irrelevant to the
// thresholds).
FramePyramid HandBuiltPyramid(const ImageF& squared_gradient) {
  FramePyramid pyramid;
  pyramid.images.emplace_back(squared_gradient.width(), squared_gradient.height());
  pyramid.squared_gradients.push_back(squared_gradient);
  pyramid.cameras.push_back(
      SelectorTestCamera(squared_gradient.width(), squared_gradient.height()));
  return pyramid;
}

TEST(PixelSelector, BlockThresholdsAreSmoothedSquaredMedianPlusSeven) {
  // 98×66: 4×3 blocks of 32, the last column and row partial (2 pixels, one of them the
  // image's one-pixel border that the histogram skips).
  constexpr int kW = 98;
  constexpr int kH = 66;
  ImageF g2(kW, kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int bx = x / 32;
      const int by = y / 32;
      float magnitude = static_cast<float>(bx + 2 * by + 1) + 0.25f;     // median bin bx+2by+1
      if (bx == 1 && by == 1) magnitude = (y % 32) < 19 ? 10.5f : 3.2f;  // 59 % high: 10
      if (bx == 2 && by == 1) magnitude = (y % 32) < 13 ? 10.5f : 3.2f;  // 41 % high: 3
      if (bx == 1 && by == 0) magnitude = 100.0f;                        // clipped at 48
      // The image border has zero gradient, as ComputeGradients gives; it is not counted.
      if (x == 0 || y == 0 || x == kW - 1 || y == kH - 1) magnitude = 0.0f;
      g2(x, y) = magnitude * magnitude;
    }
  }
  double raw[3][4];
  for (int by = 0; by < 3; ++by) {
    for (int bx = 0; bx < 4; ++bx) raw[by][bx] = bx + 2 * by + 1 + 7.0;
  }
  raw[1][1] = 10.0 + 7.0;
  raw[1][2] = 3.0 + 7.0;
  raw[0][1] = 48.0 + 7.0;

  const PixelSelector selector;
  const ImageF thresholds = selector.BlockThresholds(HandBuiltPyramid(g2));
  ASSERT_EQ(thresholds.width(), 4);
  ASSERT_EQ(thresholds.height(), 3);
  for (int by = 0; by < 3; ++by) {
    for (int bx = 0; bx < 4; ++bx) {
      double sum = 0.0;
      int num = 0;
      for (int ny = by - 1; ny <= by + 1; ++ny) {
        for (int nx = bx - 1; nx <= bx + 1; ++nx) {
          if (nx < 0 || ny < 0 || nx >= 4 || ny >= 3) continue;
          sum += raw[ny][nx];
          ++num;
        }
      }
      const double mean = sum / num;
      EXPECT_NEAR(thresholds(bx, by), mean * mean, 1e-3) << bx << "," << by;
    }
  }
  // Spot check by hand: the corner block averages its 4 neighbours (8 + 55 + 10 + 17) / 4.
  EXPECT_NEAR(thresholds(0, 0), 22.5 * 22.5, 1e-3);
}

TEST(PixelSelector, SmoothPatternSelectsCoarseLevelPixels) {
  // A large-scale sinusoid: too weak per level-0 pixel to beat median + 7, but its
  // gradient per pixel doubles at each coarser level. The left half is stronger (level 1
  // beats the threshold: type 2), the right half weaker (only level 2 does: type 4).
  constexpr int kW = 640;
  constexpr int kH = 480;
  ImageF intensity(kW, kH);
  const double k = 2.0 * std::numbers::pi / 80.0;  // sin(kx) = 0 at the halves' seam
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double amplitude = x < kW / 2 ? 120.0 : 36.0;  // max |∇I| ≈ 9.4 and 2.8
      intensity(x, y) = static_cast<float>(128.0 + amplitude * std::sin(k * x) * std::cos(k * y));
    }
  }
  const FramePyramid frame = BuildFramePyramid(intensity, SelectorTestCamera(kW, kH));
  PixelSelector selector;
  const auto pixels = selector.Select(frame, 2000);
  int left[5] = {0, 0, 0, 0, 0};
  int right[5] = {0, 0, 0, 0, 0};
  for (const SelectedPixel& p : pixels) ++(p.x < kW / 2 ? left : right)[p.type];
  EXPECT_EQ(left[1] + right[1], 0);
  EXPECT_GT(left[2], 500);
  EXPECT_GT(right[4], 200);
  // Type 4 only where no pixel of the 4pot cell passes at level 1 (near the seam, where the
  // smoothed thresholds mix both halves, a few may cross over).
  EXPECT_LT(left[4], left[2] / 10);
  EXPECT_LT(right[2], right[4] / 10);
}

TEST(PixelSelector, NothingSelectedInAFlatImage) {
  const ImageF flat(64, 48, 100.0f);
  PixelSelector selector;
  EXPECT_TRUE(selector.Select(BuildFramePyramid(flat, SelectorTestCamera(64, 48)), 100).empty());
  EXPECT_EQ(selector.potential(), 1);
}

TEST(PixelSelector, OptionsAreValidatedAndListed) {
  PixelSelector::Options options;
  options.Validate();
  const auto fields = FlattenOptions(options);
  ASSERT_EQ(fields.size(), 11u);
  EXPECT_EQ(fields[0].first, "block_size");
  EXPECT_EQ(fields.back(), (std::pair<std::string, std::string>("seed", "3141592")));
  SetOption(options, "hist_add", "9", "test");
  EXPECT_DOUBLE_EQ(options.hist_add, 9.0);

  auto rejects = [](auto modify) {
    PixelSelector::Options bad;
    modify(bad);
    EXPECT_THROW(PixelSelector{bad}, InputError);
  };
  rejects([](auto& o) { o.block_size = 0; });
  rejects([](auto& o) { o.hist_cut = 1.5; });
  rejects([](auto& o) { o.initial_potential = 0; });
  rejects([](auto& o) { o.min_fraction = 0.0; });
  rejects([](auto& o) { o.max_fraction = 0.5; });
  rejects([](auto& o) { o.border = -1; });

  PixelSelector selector;
  const FramePyramid frame = BuildFramePyramid(ImageF(32, 32), SelectorTestCamera(32, 32));
  EXPECT_THROW(selector.Select(frame, 0), InputError);
  EXPECT_THROW(selector.Select(frame, 10, -1.0f), InputError);
}

}  // namespace
}  // namespace mgso::odometry
