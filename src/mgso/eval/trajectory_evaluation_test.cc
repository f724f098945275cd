#include "mgso/eval/trajectory_evaluation.h"

#include <cmath>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>

#include "mgso/io/trajectory.h"
#include "mgso/testing/expect_error.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso::eval {
namespace {

using testing::ExpectInputError;

std::vector<io::TimedPose> Truth(int n) {
  std::vector<io::TimedPose> poses;
  for (int i = 0; i < n; ++i) {
    const double a = 0.04 * i;
    poses.push_back({1.0 + i / 30.0, SE3d(SO3d::Exp(Vec3d(0.1 * std::sin(a), a, 0.0)),
                                          Vec3d(std::cos(a), 0.3 * std::sin(2 * a), std::sin(a)))});
  }
  return poses;
}

// TUM lines of S⁻¹ · truth[begin, end) with a small deterministic wobble.
std::string SegmentText(const std::vector<io::TimedPose>& truth, int begin, int end, const Sim3d& s,
                        double wobble) {
  std::vector<io::TimedPose> poses;
  const Sim3d inverse = s.Inverse();
  for (int i = begin; i < end; ++i) {
    const Vec3d offset = wobble * Vec3d(std::sin(7.0 * i), std::cos(5.0 * i), std::sin(3.0 * i));
    poses.push_back(
        {truth[i].timestamp, SE3d(inverse.rotation() * truth[i].world_from_cam.rotation(),
                                  inverse * (truth[i].world_from_cam.translation() + offset))});
  }
  return io::FormatTumTrajectory(poses);
}

TEST(ReadReferenceTrajectory, FilesAndMissingPaths) {
  testing::ScopedTempDir dir;
  const auto tum = dir.WriteFile("gt.txt", "1 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1\n");
  std::string source;
  EXPECT_EQ(ReadReferenceTrajectory(tum, &source).size(), 2u);
  EXPECT_EQ(source, tum.string());
  const auto csv = dir.WriteFile("gt.csv", "#t,x,y,z,qw,qx,qy,qz\n1000000000,1,2,3,1,0,0,0\n");
  const auto poses = ReadReferenceTrajectory(csv, &source);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_DOUBLE_EQ(poses[0].timestamp, 1.0);
  EXPECT_DOUBLE_EQ(poses[0].world_from_cam.translation().z(), 3.0);
  ExpectInputError([&] { ReadReferenceTrajectory(dir.path() / "none.txt", &source); },
                   {"none.txt", "no such"});
}

// Two segments, each with its own similarity (a re-initialization with a new scale): per
// segment alignment recovers both; the combined RMSE is over every pose.
TEST(EvaluateTrajectory, AlignsEachSegment) {
  const std::vector<io::TimedPose> truth = Truth(200);
  const Sim3d s0(0.5, SO3d::Exp(Vec3d(0.1, 0.2, 0.3)), Vec3d(1, 2, 3));
  const Sim3d s1(3.0, SO3d::Exp(Vec3d(-1.0, 0.5, 0.0)), Vec3d(-2, 0, 1));
  const std::string text = "# segment 0\n" + SegmentText(truth, 0, 90, s0, 0.002) +
                           "# segment 1\n" + SegmentText(truth, 100, 200, s1, 0.002);
  const SegmentedTrajectory estimate = io::ParseSegmentedTrajectory(text, "est.txt");
  TrajectoryEvalOptions options;
  const TrajectoryEvaluation e = EvaluateTrajectory(estimate, truth, "gt.txt", options);
  ASSERT_EQ(e.segments.size(), 2u);
  EXPECT_EQ(e.alignment, "sim3 per segment");
  EXPECT_EQ(e.num_estimated, 190);
  EXPECT_EQ(e.num_associated, 190);
  EXPECT_NEAR(e.segments[0].ate.alignment.scale(), 0.5, 0.01);
  EXPECT_NEAR(e.segments[1].ate.alignment.scale(), 3.0, 0.05);
  const double r0 = e.segments[0].ate.rmse;
  const double r1 = e.segments[1].ate.rmse;
  EXPECT_NEAR(e.ate.rmse, std::sqrt((90 * r0 * r0 + 100 * r1 * r1) / 190), 1e-12);
  EXPECT_EQ(e.ate.count, 190);
  EXPECT_LT(e.ate.rmse, 0.004);
  ASSERT_TRUE(e.segments[0].rpe.has_value());
  EXPECT_EQ(e.rpe_translation.count, 89 + 99);  // consecutive frame pairs inside segments
  EXPECT_NEAR(e.path_length, e.segments[0].ate.path_length + e.segments[1].ate.path_length, 1e-12);

  // One alignment for both cannot explain two scales.
  options.per_segment = false;
  const TrajectoryEvaluation merged = EvaluateTrajectory(estimate, truth, "gt.txt", options);
  ASSERT_EQ(merged.segments.size(), 1u);
  EXPECT_GT(merged.ate.rmse, 50 * e.ate.rmse);
}

TEST(EvaluateTrajectory, SkipsSegmentsTooShortToAlign) {
  const std::vector<io::TimedPose> truth = Truth(100);
  const Sim3d s(2.0, SO3d(), Vec3d::Zero());
  const std::string text = "# segment 0\n" + SegmentText(truth, 0, 2, s, 0.0) + "# segment 1\n" +
                           SegmentText(truth, 10, 100, s, 0.001);
  const TrajectoryEvaluation e = EvaluateTrajectory(io::ParseSegmentedTrajectory(text, "est.txt"),
                                                    truth, "gt.txt", TrajectoryEvalOptions{});
  ASSERT_EQ(e.segments.size(), 1u);
  EXPECT_EQ(e.segments[0].segment, 1);
  EXPECT_EQ(e.skipped_segments, std::vector<int>{0});
  EXPECT_EQ(e.num_associated, 90);
}

TEST(EvaluateTrajectory, TooFewMatchesIsAnErrorNamingTheFiles) {
  const std::vector<io::TimedPose> truth = Truth(50);
  // Timestamps in nanoseconds: nothing matches.
  std::string text;
  for (int i = 0; i < 10; ++i) {
    char line[128];
    std::snprintf(line, sizeof(line), "%.0f 0 0 %d 0 0 0 1\n", (1.0 + i / 30.0) * 1e9, i);
    text += line;
  }
  const SegmentedTrajectory estimate = io::ParseSegmentedTrajectory(text, "est.txt");
  ExpectInputError([&] { EvaluateTrajectory(estimate, truth, "gt.txt", {}); },
                   {"est.txt", "only 0 of 10 poses", "gt.txt", "at least 3"});
  ExpectInputError([&] { EvaluateTrajectory(estimate, {}, "gt.txt", {}); }, {"gt.txt", "no poses"});
  // Matching but collinear: no Sim3.
  std::vector<io::TimedPose> line_truth;
  std::string line_text;
  for (int i = 0; i < 10; ++i) {
    line_truth.push_back({1.0 + i, SE3d(SO3d(), Vec3d(i, 0, 0))});
    line_text += std::to_string(1 + i) + " " + std::to_string(2 * i) + " 0 0 0 0 0 1\n";
  }
  ExpectInputError(
      [&] {
        EvaluateTrajectory(io::ParseSegmentedTrajectory(line_text, "line.txt"), line_truth,
                           "gt.txt", {});
      },
      {"line.txt", "collinear"});
}

TEST(TrajectoryEvalOptions, Validate) {
  TrajectoryEvalOptions o;
  EXPECT_NO_THROW(o.Validate());
  o.alignment = "affine";
  EXPECT_THROW(o.Validate(), InputError);
  o = {};
  o.rpe_delta = 1.5;
  EXPECT_THROW(o.Validate(), InputError);
  o.rpe_unit = "seconds";
  EXPECT_NO_THROW(o.Validate());
  o.rpe_unit = "metres";
  EXPECT_THROW(o.Validate(), InputError);
  o = {};
  o.max_time_difference_s = -1;
  EXPECT_THROW(o.Validate(), InputError);
}

}  // namespace
}  // namespace mgso::eval
