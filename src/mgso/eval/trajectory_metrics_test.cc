#include "mgso/eval/trajectory_metrics.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace mgso::eval {
namespace {

std::vector<io::TimedPose> Circle(int n, double t0, double dt) {
  std::vector<io::TimedPose> poses;
  for (int i = 0; i < n; ++i) {
    const double a = 0.1 * i;
    io::TimedPose p;
    p.timestamp = t0 + dt * i;
    p.world_from_cam = SE3d(SO3d::Exp(Vec3d(0, a, 0)), Vec3d(std::cos(a), 0.2 * a, std::sin(a)));
    poses.push_back(p);
  }
  return poses;
}

TEST(AssociateByTimestamp, MatchesNearestWithinToleranceOnce) {
  const std::vector<io::TimedPose> reference = Circle(10, 0.0, 0.1);
  std::vector<io::TimedPose> estimated;
  for (double t : {0.004, 0.096, 0.104, 0.35, 0.515, 2.0}) {
    io::TimedPose p;
    p.timestamp = t;
    estimated.push_back(p);
  }
  const std::vector<PosePair> pairs = AssociateByTimestamp(estimated, reference, 0.02);
  // 0.004 → 0.0; 0.096 → 0.1; 0.104 would also take 0.1, already used; 0.35 is 0.05 away;
  // 0.515 → 0.5; 2.0 is past the end.
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_DOUBLE_EQ(pairs[0].timestamp, 0.004);
  EXPECT_TRUE(pairs[0].reference.translation().isApprox(reference[0].world_from_cam.translation()));
  EXPECT_DOUBLE_EQ(pairs[1].timestamp, 0.096);
  EXPECT_TRUE(pairs[1].reference.translation().isApprox(reference[1].world_from_cam.translation()));
  EXPECT_DOUBLE_EQ(pairs[2].timestamp, 0.515);
  EXPECT_TRUE(pairs[2].reference.translation().isApprox(reference[5].world_from_cam.translation()));
}

// An estimate that is the reference seen through a similarity, plus known noise: Sim3 ATE
// recovers the similarity and the noise's RMSE; SE3 cannot absorb the scale.
TEST(ComputeAte, RecoversSimilarityAndNoiseLevel) {
  const std::vector<io::TimedPose> reference = Circle(200, 0.0, 0.05);
  const Sim3d estimated_from_reference(0.37, SO3d::Exp(Vec3d(0.2, -0.5, 0.1)),
                                       Vec3d(1.0, -2.0, 0.5));
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<PosePair> pairs;
  double noise_sq = 0.0;
  for (const io::TimedPose& r : reference) {
    const Vec3d offset(noise(rng), noise(rng), noise(rng));
    noise_sq += offset.squaredNorm();
    PosePair pair;
    pair.timestamp = r.timestamp;
    pair.reference = r.world_from_cam;
    pair.estimated = SE3d(r.world_from_cam.rotation(),
                          estimated_from_reference * (r.world_from_cam.translation() + offset));
    pairs.push_back(pair);
  }
  const double noise_rmse = std::sqrt(noise_sq / static_cast<double>(pairs.size()));

  const std::optional<AteResult> sim3 = ComputeAte(pairs, AlignmentType::kSim3);
  ASSERT_TRUE(sim3.has_value());
  EXPECT_EQ(sim3->num_poses, 200);
  EXPECT_NEAR(sim3->alignment.scale(), 1.0 / 0.37, 0.01);
  // The alignment absorbs a little of the noise (7 of 600 degrees of freedom).
  EXPECT_NEAR(sim3->rmse, noise_rmse, 0.05 * noise_rmse);
  EXPECT_LE(sim3->median, sim3->max);
  EXPECT_LE(sim3->mean, sim3->rmse);
  std::vector<Vec3d> positions;
  for (const PosePair& p : pairs) positions.push_back(p.reference.translation());
  EXPECT_DOUBLE_EQ(sim3->path_length, PathLength(positions));

  const std::optional<AteResult> se3 = ComputeAte(pairs, AlignmentType::kSE3);
  ASSERT_TRUE(se3.has_value());
  EXPECT_GT(se3->rmse, 100 * noise_rmse);
}

TEST(ComputeAte, NeedsThreePoses) {
  std::vector<PosePair> pairs(2);
  EXPECT_FALSE(ComputeAte(pairs, AlignmentType::kSim3).has_value());
}

TEST(PathLength, SumsSegments) {
  EXPECT_DOUBLE_EQ(PathLength({Vec3d(0, 0, 0), Vec3d(3, 4, 0), Vec3d(3, 4, 2)}), 7.0);
  EXPECT_DOUBLE_EQ(PathLength({}), 0.0);
}

}  // namespace
}  // namespace mgso::eval
