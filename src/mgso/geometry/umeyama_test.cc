#include "mgso/geometry/umeyama.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "mgso/testing/lie_test_util.h"

namespace mgso {
namespace {

using testing::MatrixNear;
using testing::RandomLie;

Eigen::Matrix3Xd RandomPoints(int n, std::mt19937& engine) {
  std::uniform_real_distribution<double> uniform(-5.0, 5.0);
  Eigen::Matrix3Xd points(3, n);
  for (int i = 0; i < n; ++i)
    points.col(i) = Vec3d(uniform(engine), uniform(engine), uniform(engine));
  return points;
}

Eigen::Matrix3Xd Transform(const Sim3d& t, const Eigen::Matrix3Xd& points) {
  Eigen::Matrix3Xd out(3, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) out.col(i) = t * Vec3d(points.col(i));
  return out;
}

Eigen::Matrix3Xd AddNoise(const Eigen::Matrix3Xd& points, double sigma, std::mt19937& engine) {
  std::normal_distribution<double> normal(0.0, sigma);
  Eigen::Matrix3Xd out = points;
  for (Eigen::Index i = 0; i < out.size(); ++i) out.data()[i] += normal(engine);
  return out;
}

TEST(Umeyama, RecoversExactSim3) {
  RandomLie random(61);
  std::mt19937 engine(61);
  for (int i = 0; i < 20; ++i) {
    const Sim3d truth = random.RandomSim3();
    const Eigen::Matrix3Xd source = RandomPoints(50, engine);
    const std::optional<Alignment> alignment =
        ComputeAlignment(source, Transform(truth, source), AlignmentType::kSim3);
    ASSERT_TRUE(alignment.has_value());
    EXPECT_NEAR(alignment->transform.scale(), truth.scale(), 1e-13);
    EXPECT_TRUE(MatrixNear(alignment->transform.rotation_matrix(), truth.rotation_matrix(), 1e-13));
    EXPECT_TRUE(MatrixNear(alignment->transform.translation(), truth.translation(), 1e-12));
    EXPECT_LT(alignment->rmse, 1e-12);
  }
}

TEST(Umeyama, RecoversSim3UnderNoise) {
  RandomLie random(62);
  std::mt19937 engine(62);
  constexpr double kNoise = 1e-3;
  constexpr int kPoints = 2000;
  for (int i = 0; i < 10; ++i) {
    const Sim3d truth = random.RandomSim3();
    const Eigen::Matrix3Xd source = RandomPoints(kPoints, engine);
    const Eigen::Matrix3Xd target = AddNoise(Transform(truth, source), kNoise, engine);
    const std::optional<Alignment> alignment =
        ComputeAlignment(source, target, AlignmentType::kSim3);
    ASSERT_TRUE(alignment.has_value());
    // Estimation error shrinks as noise / sqrt(N) over a spread of ~3: about 1e-5 here.
    EXPECT_NEAR(alignment->transform.scale() / truth.scale(), 1.0, 1e-4);
    const Vec3d rotation_error =
        (alignment->transform.rotation() * truth.rotation().Inverse()).Log();
    EXPECT_LT(rotation_error.norm(), 1e-4);
    EXPECT_TRUE(MatrixNear(alignment->transform.translation(), truth.translation(), 2e-4));
    // The residual is the noise: sqrt(3) σ per point.
    EXPECT_NEAR(alignment->rmse, std::sqrt(3.0) * kNoise, 0.03 * kNoise);
  }
}

TEST(Umeyama, SE3ModeKeepsUnitScale) {
  RandomLie random(63);
  std::mt19937 engine(63);
  const SE3d truth = random.RandomSE3();
  const Eigen::Matrix3Xd source = RandomPoints(100, engine);
  const Eigen::Matrix3Xd target = AddNoise(Transform(Sim3d(truth), source), 1e-4, engine);
  const std::optional<Sim3d> rigid = AlignPoints(source, target, AlignmentType::kSE3);
  ASSERT_TRUE(rigid.has_value());
  EXPECT_EQ(rigid->scale(), 1.0);
  EXPECT_TRUE(MatrixNear(rigid->rotation_matrix(), truth.rotation_matrix(), 1e-4));
  EXPECT_TRUE(MatrixNear(rigid->translation(), truth.translation(), 1e-4));

  // With a scaled target SE3 mode still returns scale 1, and Sim3 mode finds the scale.
  const Sim3d scaled(2.5, truth.rotation(), truth.translation());
  const Eigen::Matrix3Xd scaled_target = Transform(scaled, source);
  const std::optional<Sim3d> fixed = AlignPoints(source, scaled_target, AlignmentType::kSE3);
  ASSERT_TRUE(fixed.has_value());
  EXPECT_EQ(fixed->scale(), 1.0);
  const std::optional<Sim3d> free = AlignPoints(source, scaled_target, AlignmentType::kSim3);
  ASSERT_TRUE(free.has_value());
  EXPECT_NEAR(free->scale(), 2.5, 1e-13);
}

TEST(Umeyama, NoneGivesIdentityAndItsResidual) {
  std::mt19937 engine(64);
  const Eigen::Matrix3Xd source = RandomPoints(10, engine);
  const Eigen::Matrix3Xd target = source.colwise() + Eigen::Vector3d(3.0, 0.0, 4.0);
  const std::optional<Alignment> alignment = ComputeAlignment(source, target, AlignmentType::kNone);
  ASSERT_TRUE(alignment.has_value());
  EXPECT_TRUE(MatrixNear(alignment->transform.matrix(), Mat4d::Identity(), 0.0));
  EXPECT_NEAR(alignment->rmse, 5.0, 1e-14);
  // One point is enough when nothing is estimated.
  EXPECT_TRUE(AlignPoints(source.leftCols(1), target.leftCols(1), AlignmentType::kNone));
}

TEST(Umeyama, DegenerateInputsGiveNullopt) {
  std::mt19937 engine(65);
  const Eigen::Matrix3Xd source = RandomPoints(10, engine);
  for (AlignmentType type : {AlignmentType::kSim3, AlignmentType::kSE3}) {
    EXPECT_FALSE(AlignPoints(source.leftCols(2), source.leftCols(2), type));
    EXPECT_FALSE(AlignPoints(Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0), type));
    // Collinear points: a rotation about their line is not observable.
    Eigen::Matrix3Xd line(3, 10);
    for (int i = 0; i < 10; ++i) line.col(i) = Vec3d(1, 2, 3) + 0.7 * i * Vec3d(1, -1, 2);
    EXPECT_FALSE(AlignPoints(line, line, type));
    EXPECT_FALSE(AlignPoints(source, line, type));
    EXPECT_FALSE(AlignPoints(line, source, type));
    // All at one point.
    const Eigen::Matrix3Xd same = Vec3d(1, 2, 3).replicate(1, 10);
    EXPECT_FALSE(AlignPoints(same, source, type));
    EXPECT_FALSE(AlignPoints(source, same, type));
    // Three non-collinear points are enough.
    EXPECT_TRUE(AlignPoints(source.leftCols(3), source.leftCols(3), type));
  }
  EXPECT_FALSE(AlignPoints(Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0), AlignmentType::kNone));
}

TEST(Umeyama, BadInputThrows) {
  std::mt19937 engine(66);
  const Eigen::Matrix3Xd source = RandomPoints(10, engine);
  EXPECT_THROW(AlignPoints(source, source.leftCols(9), AlignmentType::kSim3),
               std::invalid_argument);
  Eigen::Matrix3Xd bad = source;
  bad(1, 4) = std::nan("");
  EXPECT_THROW(AlignPoints(source, bad, AlignmentType::kSE3), std::invalid_argument);
}

}  // namespace
}  // namespace mgso
