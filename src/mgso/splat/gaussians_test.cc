#include "mgso/splat/gaussians.h"

#include <gtest/gtest.h>

#include "mgso/splat/covariance.h"

namespace mgso::splat {
namespace {

Gaussians Numbered(int n, int degree) {
  Gaussians g = Gaussians::Zeros(n, degree);
  for (int p = 0; p < kNumParams; ++p) {
    std::vector<float>& data = g.Data(static_cast<Param>(p));
    for (std::size_t k = 0; k < data.size(); ++k) data[k] = static_cast<float>(100 * p + k);
  }
  return g;
}

TEST(Gaussians, ShapesFollowTheDegree) {
  const Gaussians g = Gaussians::Zeros(4, 3);
  EXPECT_EQ(g.size(), 4);
  EXPECT_EQ(g.Dims(Param::kShRest), 45);
  EXPECT_EQ(g.sh_rest.size(), 4u * 45);
  EXPECT_EQ(g.rotation.size(), 16u);
  EXPECT_TRUE(Gaussians::Zeros(2, 0).sh_rest.empty());
}

TEST(Gaussians, CompactAndAppendKeepRowsAligned) {
  Gaussians g = Numbered(5, 1);
  const Gaussians original = g;
  const std::vector<std::uint8_t> keep = {1, 0, 1, 0, 1};
  g.Compact(keep);
  ASSERT_EQ(g.size(), 3);
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    const int d = g.Dims(param);
    for (int row = 0; row < 3; ++row) {
      for (int k = 0; k < d; ++k) {
        EXPECT_EQ(g.Data(param)[row * d + k], original.Data(param)[(2 * row) * d + k]);
      }
    }
  }
  g.AppendRow(original, 3);
  g.AppendZeros(2);
  ASSERT_EQ(g.size(), 6);
  EXPECT_EQ(g.position[3 * 3], original.position[3 * 3]);
  EXPECT_EQ(g.rotation[5 * 4], 0.0f);
  EXPECT_EQ(g.sh_rest.size(), 6u * 9);
}

// A rigid motion of the listed rows: means by R p + t, covariances to R Σ Rᵀ (against the
// covariance built from the moved quaternion), the other rows and parameters untouched.
TEST(Gaussians, MoveRowsAppliesARigidMotion) {
  Gaussians g = Gaussians::Zeros(3, 0);
  const float positions[] = {1.0f, 2.0f, 3.0f, -0.5f, 0.25f, 4.0f, 0.0f, 0.0f, 1.0f};
  const float rotations[] = {0.9f, 0.1f, -0.3f, 0.2f, 1.0f, 0.0f,
                             0.0f, 0.0f, 0.5f,  0.5f, 0.5f, 0.5f};
  const float log_scales[] = {-2.0f, -1.0f, -3.0f, -1.5f, -1.5f, -0.5f, -2.0f, -2.0f, -2.0f};
  std::copy(std::begin(positions), std::end(positions), g.position.begin());
  std::copy(std::begin(rotations), std::end(rotations), g.rotation.begin());
  std::copy(std::begin(log_scales), std::end(log_scales), g.log_scale.begin());
  const Gaussians before = g;
  const SE3d motion(SO3d::Exp(Vec3d(0.3, -0.7, 0.2)), Vec3d(0.5, -1.0, 2.0));
  const std::vector<std::int32_t> rows = {0, 1};
  MoveRows(motion, rows, &g);
  const Mat3d r = motion.rotation().matrix();
  for (const int i : rows) {
    const Vec3d p0(before.position[3 * i], before.position[3 * i + 1], before.position[3 * i + 2]);
    const Vec3d p1(g.position[3 * i], g.position[3 * i + 1], g.position[3 * i + 2]);
    EXPECT_LT((p1 - (r * p0 + motion.translation())).norm(), 1e-5);
    const auto cov = [](const Gaussians& s, int k) {
      const Vec4d q(s.rotation[4 * k], s.rotation[4 * k + 1], s.rotation[4 * k + 2],
                    s.rotation[4 * k + 3]);
      const Vec3d ls(s.log_scale[3 * k], s.log_scale[3 * k + 1], s.log_scale[3 * k + 2]);
      return QuatScaleToCovariance<double>(q, ls);
    };
    const Mat3d expected = r * cov(before, i) * r.transpose();
    EXPECT_LT((cov(g, i) - expected).norm(), 1e-5 * expected.norm()) << "row " << i;
  }
  for (int k = 0; k < 3; ++k) EXPECT_EQ(g.position[6 + k], before.position[6 + k]);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(g.rotation[8 + k], before.rotation[8 + k]);
  EXPECT_EQ(g.log_scale, before.log_scale);
  EXPECT_EQ(g.opacity_logit, before.opacity_logit);
  EXPECT_EQ(g.color, before.color);
  const std::vector<std::int32_t> out_of_range = {3};
  EXPECT_ANY_THROW(MoveRows(motion, out_of_range, &g));
}

}  // namespace
}  // namespace mgso::splat
