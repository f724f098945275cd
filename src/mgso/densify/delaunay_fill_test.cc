#include "mgso/densify/delaunay_fill.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/image/depth_map.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/testing/odometry_test_util.h"
#include "mgso/util/error.h"

namespace mgso::densify {
namespace {

using odometry::testing::SyntheticScene;
using odometry::testing::SyntheticView;

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kInputPoints = 2000;

struct SceneCase {
  SyntheticView view;
  std::vector<DepthPixel> points;  // DSO-selected pixels with their true inverse depth
};

// DSO-like sparse points: the pixel selector's ~2000 pixels with the rendered inverse depth,
// leaving out pixels on occlusion edges (their depth is ill-defined).
SceneCase MakeSceneCase(const std::string& scene) {
  const SyntheticScene synthetic(scene, kWidth, kHeight, 10);
  SceneCase c{synthetic.View(synthetic.TrajectoryPose(0)), {}};
  odometry::PixelSelector selector;
  for (const auto& p : selector.Select(c.view.frame->pyramid, kInputPoints)) {
    const float z = c.view.depth(p.x, p.y);
    if (!(z > 0.05f) || OnDepthEdge(c.view.depth, p.x, p.y)) continue;
    c.points.push_back({static_cast<float>(p.x), static_cast<float>(p.y), 1.0f / z});
  }
  return c;
}

double Median(std::vector<double> values) {
  if (values.empty()) return NAN;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// Median relative depth error |1/idepth − z| / z of the interpolated points on planar pixels;
// `count` receives how many were measured.
double MedianPlanarDepthError(const std::vector<InterpolatedPoint>& fill, const ImageF& depth,
                              int* count) {
  std::vector<double> errors;
  for (const InterpolatedPoint& p : fill) {
    const int x = static_cast<int>(p.u);
    const int y = static_cast<int>(p.v);
    if (!OnDepthPlane(depth, x, y)) continue;
    const double z = depth(x, y);
    errors.push_back(std::abs(1.0 / static_cast<double>(p.idepth) - z) / z);
  }
  *count = static_cast<int>(errors.size());
  return Median(errors);
}

// Share of 16×16 cells holding at least one point.
double CellCoverage(const std::vector<DepthPixel>& points,
                    const std::vector<InterpolatedPoint>& fill) {
  constexpr int kCell = 16;
  const int cols = (kWidth + kCell - 1) / kCell;
  const int rows = (kHeight + kCell - 1) / kCell;
  std::vector<char> hit(cols * rows, 0);
  const auto mark = [&](float u, float v) {
    const int i = static_cast<int>(u) / kCell;
    const int j = static_cast<int>(v) / kCell;
    if (i >= 0 && j >= 0 && i < cols && j < rows) hit[j * cols + i] = 1;
  };
  for (const auto& p : points) mark(p.u, p.v);
  for (const auto& p : fill) mark(p.u, p.v);
  return static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / hit.size();
}

// A flat (gradient-free) image: every grid point is low-gradient.
ImageGradF FlatImage() { return ImageGradF(kWidth, kHeight, 0.0f); }

// Rendered views are built once for the suite (scene build and render take about a second).
class DelaunayFillSynth : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cases_ = new std::map<std::string, SceneCase>;
    for (const char* scene : {"room", "office"}) (*cases_)[scene] = MakeSceneCase(scene);
  }
  static void TearDownTestSuite() {
    delete cases_;
    cases_ = nullptr;
  }
  static const SceneCase& Case(const std::string& scene) { return cases_->at(scene); }

  static std::map<std::string, SceneCase>* cases_;
};
std::map<std::string, SceneCase>* DelaunayFillSynth::cases_ = nullptr;

TEST_F(DelaunayFillSynth, MedianDepthErrorOnPlanesWithinTwoPercent) {
  for (const std::string scene : {"room", "office"}) {
    const SceneCase& c = Case(scene);
    for (const std::string interpolation : {"mean", "barycentric"}) {
      for (const std::string backend : {"opencv", "cgal"}) {
        DelaunayFillOptions options;
        options.interpolation = interpolation;
        options.backend = backend;
        if (interpolation == "mean") {  // the paper's small triangles
          options.max_edge_px = 80.0;
          options.max_depth_ratio = 1.25;
        }
        const auto fill = DelaunayFill(c.points, c.view.frame->pyramid.images[0], options);
        int count = 0;
        const double error = MedianPlanarDepthError(fill, c.view.depth, &count);
        std::printf(
            "  %-6s %-11s %-6s: %zu inputs, %zu filled, median rel. depth error %.4f %%"
            " over %d planar\n",
            scene.c_str(), interpolation.c_str(), backend.c_str(), c.points.size(), fill.size(),
            100 * error, count);
        EXPECT_GT(count, 1000) << scene;
        EXPECT_LT(error, 0.02) << scene << " " << interpolation << " " << backend;
      }
    }
  }
}

TEST_F(DelaunayFillSynth, NoPointOnHighGradientPixel) {
  for (const std::string scene : {"room", "office"}) {
    const SceneCase& c = Case(scene);
    DelaunayFillOptions options;
    options.block_relative_gradient = false;  // the absolute bound, checkable per pixel
    const ImageGradF& image = c.view.frame->pyramid.images[0];
    DelaunayFillStats stats;
    const auto fill = DelaunayFill(c.points, image, options, &stats);
    ASSERT_FALSE(fill.empty()) << scene;
    // Relative to the blocks' median gradient, the bound can only rise.
    options.block_relative_gradient = true;
    EXPECT_GT(DelaunayFill(c.points, image, options).size(), fill.size()) << scene;
    for (const auto& p : fill) {
      const int x = static_cast<int>(p.u);
      const int y = static_cast<int>(p.v);
      ASSERT_LT(std::hypot(image(x, y, 1), image(x, y, 2)), options.max_gradient)
          << scene << " at " << x << "," << y;
      ASSERT_GE(p.confidence, 0.0f);
      ASSERT_LE(p.confidence, 1.0f);
    }
    std::printf(
        "  %s: %d triangles, %d rejected (edge), %d rejected (depth), %d grid points "
        "skipped for gradient, %d occupied\n",
        scene.c_str(), stats.triangles, stats.rejected_long_edge, stats.rejected_depth_ratio,
        stats.skipped_gradient, stats.skipped_occupied);
  }
}

// Coverage as the issue measures it (share of 16×16 cells with a point). The default
// row is asserted; the others show what limits it: long-edge rejection (the untextured walls
// of the office have no points for more than 80 px), not the gradient threshold.
TEST_F(DelaunayFillSynth, CoverageRises) {
  struct Variant {
    double max_gradient;
    double max_edge_px;
  };
  for (const std::string scene : {"office", "room"}) {
    const SceneCase& c = Case(scene);
    const double before = CellCoverage(c.points, {});
    const double with_defaults =
        CellCoverage(c.points, DelaunayFill(c.points, c.view.frame->pyramid.images[0], {}));
    std::printf("  %-6s defaults: 16x16-cell coverage %.1f %% (inputs) -> %.1f %%\n", scene.c_str(),
                100 * before, 100 * with_defaults);
    EXPECT_GT(with_defaults, 0.9) << scene;
    for (const Variant variant :
         {Variant{7, 80}, Variant{10, 80}, Variant{1e9, 80}, Variant{7, 160}, Variant{7, 1e9}}) {
      DelaunayFillOptions options;  // the paper's rule, without this module's extensions
      options.interpolation = "mean";
      options.max_depth_ratio = 1.25;
      options.border_anchor_spacing_px = 0.0;
      options.block_relative_gradient = false;
      options.max_gradient = variant.max_gradient;
      options.max_edge_px = variant.max_edge_px;
      const auto fill = DelaunayFill(c.points, c.view.frame->pyramid.images[0], options);
      const double after = CellCoverage(c.points, fill);
      std::printf(
          "  %-6s max_gradient %-5g max_edge_px %-5g: 16x16-cell coverage %.1f %% "
          "(inputs) -> %.1f %%\n",
          scene.c_str(), variant.max_gradient, variant.max_edge_px, 100 * before, 100 * after);
      if (variant.max_gradient == 7 && variant.max_edge_px == 80) {
        EXPECT_GT(after, before + 0.15) << scene;
      }
    }
  }
}

TEST_F(DelaunayFillSynth, DeterministicOutput) {
  const SceneCase& c = Case("office");
  const DelaunayFillOptions options;
  const auto a = DelaunayFill(c.points, c.view.frame->pyramid.images[0], options);
  const auto b = DelaunayFill(c.points, c.view.frame->pyramid.images[0], options);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].u, b[i].u);
    ASSERT_EQ(a[i].v, b[i].v);
    ASSERT_EQ(a[i].idepth, b[i].idepth);
    ASSERT_EQ(a[i].triangle, b[i].triangle);
  }
}

// Two fronto-parallel planes side by side, 1 m and 2 m away: every triangle bridging them
// has a vertex inverse-depth ratio of 2 and must be rejected.
TEST(DelaunayFillDiscontinuity, RejectsTrianglesAcrossDepthJump) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-3.0f, 3.0f);
  std::vector<DepthPixel> points;
  for (int y = 10; y < kHeight; y += 20) {
    for (int x = 10; x < kWidth; x += 20) {
      const float u = x + jitter(rng);
      points.push_back({u, y + jitter(rng), u < kWidth / 2 ? 1.0f : 0.5f});
    }
  }
  const ImageGradF image = FlatImage();
  DelaunayFillOptions options;
  options.border_anchor_spacing_px = 0.0;  // anchors extrapolate across the jump
  DelaunayFillStats stats;
  const auto fill = DelaunayFill(points, image, options, &stats);
  EXPECT_GT(stats.rejected_depth_ratio, 10);
  ASSERT_FALSE(fill.empty());
  for (const auto& p : fill) {
    ASSERT_TRUE(p.idepth == 1.0f || p.idepth == 0.5f) << p.u << "," << p.v << ": " << p.idepth;
  }
  // The check is what keeps them out: allowing the ratio lets mixed depths through.
  options.max_depth_ratio = 3.0;
  const auto mixed = DelaunayFill(points, image, options);
  EXPECT_TRUE(std::any_of(mixed.begin(), mixed.end(),
                          [](const auto& p) { return p.idepth != 1.0f && p.idepth != 0.5f; }));
}

TEST(DelaunayFillGeometry, LongEdgesRejectedAndOccupiedGridSkipped) {
  // One big triangle (edges > 80 px) and one small one, without border anchors.
  DelaunayFillOptions options;
  options.max_edge_px = 80.0;
  options.border_anchor_spacing_px = 0.0;
  const std::vector<DepthPixel> big = {{0, 0, 1}, {300, 0, 1}, {0, 300, 1}};
  DelaunayFillStats stats;
  EXPECT_TRUE(DelaunayFill(big, FlatImage(), options, &stats).empty());
  EXPECT_EQ(stats.rejected_long_edge, 1);
  options.max_edge_px = 500.0;
  EXPECT_FALSE(DelaunayFill(big, FlatImage(), options, &stats).empty());
  options.max_edge_px = 80.0;

  const std::vector<DepthPixel> small = {{100, 100, 1}, {140, 100, 1}, {100, 140, 1}};
  const auto fill = DelaunayFill(small, FlatImage(), options, &stats);
  // Grid points at multiples of 4 in the closed triangle, minus the 3 cells of the vertices.
  const int inside = 11 * 12 / 2;
  EXPECT_EQ(static_cast<int>(fill.size()), inside - 3);
  for (const auto& p : fill) {
    EXPECT_EQ(static_cast<int>(p.u) % 4, 0);
    EXPECT_EQ(static_cast<int>(p.v) % 4, 0);
    EXPECT_EQ(p.triangle, 0);
  }
}

TEST(DelaunayFillInterpolation, BarycentricExactOnPlaneMeanIsNot) {
  // Inverse depth affine in (u, v): a plane.
  const auto plane = [](float u, float v) { return 0.5f + 0.001f * u + 0.0005f * v; };
  std::vector<DepthPixel> points;
  for (float y : {100.0f, 150.0f})
    for (float x : {100.0f, 150.0f}) points.push_back({x, y, plane(x, y)});
  DelaunayFillOptions options;
  options.border_anchor_spacing_px = 0.0;  // anchors far off the plane's patch fall back
  options.interpolation = "barycentric";
  for (const auto& p : DelaunayFill(points, FlatImage(), options)) {
    EXPECT_NEAR(p.idepth, plane(p.u, p.v), 1e-6f);
  }
  options.interpolation = "mean";
  double max_error = 0;
  for (const auto& p : DelaunayFill(points, FlatImage(), options)) {
    max_error = std::max(max_error, double{std::abs(p.idepth - plane(p.u, p.v))});
  }
  EXPECT_GT(max_error, 0.01);
}

std::vector<DepthPixel> RandomPoints(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, kWidth - 1.0f);
  std::uniform_real_distribution<float> v(0.0f, kHeight - 1.0f);
  std::uniform_real_distribution<float> idepth(0.8f, 1.0f);
  std::vector<DepthPixel> points(n);
  for (auto& p : points) p = {u(rng), v(rng), idepth(rng)};
  return points;
}

TEST(DelaunayFillBackends, SameTrianglesAndPointsOnGenericInput) {
  const auto points = RandomPoints(2000, 11);
  const auto cv_triangles = DelaunayTriangles(points, TriangulationBackend::kOpenCv);
  const auto cgal_triangles = DelaunayTriangles(points, TriangulationBackend::kCgal);
  // Euler: 2n − 2 − h triangles for n points with h on the hull; Subdiv2D's finite
  // super-triangle may drop a few hull slivers, never interior ones.
  std::vector<Triangle> missing;
  std::set_difference(cgal_triangles.begin(), cgal_triangles.end(), cv_triangles.begin(),
                      cv_triangles.end(), std::back_inserter(missing));
  std::vector<Triangle> extra;
  std::set_difference(cv_triangles.begin(), cv_triangles.end(), cgal_triangles.begin(),
                      cgal_triangles.end(), std::back_inserter(extra));
  std::printf("  %zu CGAL triangles, %zu OpenCV; %zu only in CGAL, %zu only in OpenCV\n",
              cgal_triangles.size(), cv_triangles.size(), missing.size(), extra.size());
  EXPECT_TRUE(extra.empty());
  EXPECT_LE(missing.size(), 10u);

  DelaunayFillOptions options;
  options.backend = "opencv";
  const auto cv_fill = DelaunayFill(points, FlatImage(), options);
  options.backend = "cgal";
  const auto cgal_fill = DelaunayFill(points, FlatImage(), options);
  if (missing.empty()) {
    ASSERT_EQ(cv_fill.size(), cgal_fill.size());
    for (std::size_t i = 0; i < cv_fill.size(); ++i) {
      EXPECT_EQ(cv_fill[i].u, cgal_fill[i].u);
      EXPECT_EQ(cv_fill[i].v, cgal_fill[i].v);
      EXPECT_EQ(cv_fill[i].idepth, cgal_fill[i].idepth);
    }
  }
}

void ExpectNoTriangles(const std::vector<DepthPixel>& points, const std::string& what) {
  for (const auto backend : {TriangulationBackend::kOpenCv, TriangulationBackend::kCgal}) {
    EXPECT_TRUE(DelaunayTriangles(points, backend).empty()) << what;
  }
  for (const std::string backend : {"opencv", "cgal"}) {
    DelaunayFillOptions options;
    options.backend = backend;
    EXPECT_TRUE(DelaunayFill(points, FlatImage(), options).empty()) << what;
  }
}

TEST(DelaunayFillDegenerate, FewCollinearOrDuplicatePointsDoNotCrash) {
  ExpectNoTriangles({}, "no points");
  ExpectNoTriangles({{10, 10, 1}}, "one point");
  ExpectNoTriangles({{10, 10, 1}, {20, 20, 1}}, "two points");
  std::vector<DepthPixel> line;
  for (int i = 0; i < 50; ++i) line.push_back({10.0f + 3 * i, 20.0f + 2 * i, 1});
  ExpectNoTriangles(line, "collinear");
  ExpectNoTriangles(std::vector<DepthPixel>(20, {50, 50, 1}), "one point repeated");
  ExpectNoTriangles({{10, 10, 1}, {20, 10, 1}, {15, 20, 0}, {15, 20, NAN}, {NAN, 1, 1}},
                    "invalid depths or positions");

  // A triangle with every vertex repeated: one triangle, on the first occurrences.
  const std::vector<DepthPixel> repeated = {{10, 10, 1}, {40, 10, 1}, {10, 40, 1},
                                            {10, 10, 2}, {40, 10, 2}, {10, 40, 2}};
  for (const auto backend : {TriangulationBackend::kOpenCv, TriangulationBackend::kCgal}) {
    const auto triangles = DelaunayTriangles(repeated, backend);
    ASSERT_EQ(triangles.size(), 1u);
    EXPECT_EQ(triangles[0], (Triangle{0, 1, 2}));
  }
  // Near-duplicates (1e-3 px apart) among collinear runs: CGAL's exact predicates keep every
  // point; Subdiv2D may merge the closest ones, but neither may crash or emit a bad index.
  std::vector<DepthPixel> near;
  for (int i = 0; i < 200; ++i) {
    const float x = 20.0f + 3 * (i % 40), y = 20.0f + 3 * (i / 40);
    near.push_back({x, y, 1});
    near.push_back({x + 1e-3f, y, 1});
    near.push_back({x + 1e-3f * (i % 7), y + 1e-3f * (i % 5), 1});
  }
  for (const auto backend : {TriangulationBackend::kOpenCv, TriangulationBackend::kCgal}) {
    const auto triangles = DelaunayTriangles(near, backend);
    EXPECT_FALSE(triangles.empty());
    for (const Triangle& t : triangles) {
      for (int i : t) ASSERT_TRUE(i >= 0 && i < static_cast<int>(near.size()));
    }
    std::printf("  near-duplicates, %s: %zu triangles\n",
                backend == TriangulationBackend::kCgal ? "cgal" : "opencv", triangles.size());
  }
  // Integer grid (all cocircular quadruples) and points outside the image.
  std::vector<DepthPixel> grid;
  for (int y = -20; y < kHeight + 20; y += 10)
    for (int x = -20; x < kWidth + 20; x += 10) grid.push_back({float(x), float(y), 1});
  for (const std::string backend : {"opencv", "cgal"}) {
    DelaunayFillOptions options;
    options.backend = backend;
    EXPECT_FALSE(DelaunayFill(grid, FlatImage(), options).empty()) << backend;
  }
}

TEST(DelaunayFillOptionsTest, ValidateNamesTheBadOption) {
  const auto expect_names = [](auto mutate, const std::string& field) {
    DelaunayFillOptions options;
    mutate(options);
    try {
      options.Validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("points.delaunay." + field), std::string::npos)
          << e.what();
    }
  };
  EXPECT_NO_THROW(DelaunayFillOptions().Validate());
  expect_names([](auto& o) { o.grid_spacing_px = 0.5; }, "grid_spacing_px");
  expect_names([](auto& o) { o.grid_spacing_px = NAN; }, "grid_spacing_px");
  expect_names([](auto& o) { o.max_gradient = 0; }, "max_gradient");
  expect_names([](auto& o) { o.max_edge_px = -1; }, "max_edge_px");
  expect_names([](auto& o) { o.max_depth_ratio = 0.9; }, "max_depth_ratio");
  expect_names([](auto& o) { o.backend = "qhull"; }, "backend");
  expect_names([](auto& o) { o.interpolation = "median"; }, "interpolation");
  DelaunayFillOptions bad;
  bad.backend = "qhull";
  EXPECT_THROW(DelaunayFill({}, FlatImage(), bad), InputError);
}

}  // namespace
}  // namespace mgso::densify

namespace mgso::densify {
namespace {

// Border anchors extrapolate the plane of their nearest points (exact for points on a plane
// whose inverse depth stays within the neighbours' range there), keep the input first, and
// are left out where no triangulation exists.
TEST(DelaunayFillBorderAnchors, ExtrapolateThePlaneAndNeedAnArea) {
  const auto plane = [](float u, float v) { return 1.0f + 0.0002f * u - 0.0001f * v; };
  std::vector<DepthPixel> points;
  for (float y = 20; y < kHeight; y += 40)
    for (float x = 20; x < kWidth; x += 40) points.push_back({x, y, plane(x, y)});
  DelaunayFillOptions options;
  const auto anchored = WithBorderAnchors(points, kWidth, kHeight, options);
  ASSERT_GT(anchored.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(anchored[i].u, points[i].u);
  // Spacing 40 px around a 640×480 border: 16 + 12 + 16 + 12 anchors.
  EXPECT_EQ(anchored.size() - points.size(), 56u);
  for (std::size_t i = points.size(); i < anchored.size(); ++i) {
    const DepthPixel& a = anchored[i];
    EXPECT_TRUE(a.u == 0 || a.v == 0 || a.u == kWidth - 1 || a.v == kHeight - 1);
    EXPECT_NEAR(a.idepth, plane(a.u, a.v), 1e-4f) << a.u << "," << a.v;
  }
  options.border_anchor_spacing_px = 0.0;
  EXPECT_EQ(WithBorderAnchors(points, kWidth, kHeight, options).size(), points.size());
  options.border_anchor_spacing_px = 40.0;
  const std::vector<DepthPixel> collinear = {{10, 10, 1}, {20, 20, 1}, {30, 30, 1}};
  EXPECT_EQ(WithBorderAnchors(collinear, kWidth, kHeight, options).size(), 3u);
  // Too far from every point (beyond max_edge_px): no anchor.
  const std::vector<DepthPixel> centre = {{320, 240, 1}, {330, 240, 1}, {320, 250, 1}};
  options.max_edge_px = 100.0;
  EXPECT_EQ(WithBorderAnchors(centre, kWidth, kHeight, options).size(), 3u);
}

}  // namespace
}  // namespace mgso::densify
