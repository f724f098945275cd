#include "mgso/io/trajectory.h"

#include <cmath>

#include <gtest/gtest.h>

#include "mgso/testing/expect_error.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::io {
namespace {

using mgso::testing::ExpectInputError;

TEST(TumTrajectory, ParsesOrderTxyzQxyzw) {
  // A 90° rotation about z: q = (x 0, y 0, z sin45, w cos45).
  const std::string text =
      "# timestamp tx ty tz qx qy qz qw\n"
      "1.5 1 2 3 0 0 0.7071067811865476 0.7071067811865476\n";
  const auto poses = ParseTumTrajectory(text, "gt.txt");
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_DOUBLE_EQ(poses[0].timestamp, 1.5);
  EXPECT_EQ(poses[0].world_from_cam.translation(), Vec3d(1, 2, 3));
  // world_from_cam maps the camera x axis onto world y.
  const Vec3d x_in_world = poses[0].world_from_cam.rotation() * Vec3d(1, 0, 0);
  EXPECT_NEAR((x_in_world - Vec3d(0, 1, 0)).norm(), 0.0, 1e-12);
}

TEST(TumTrajectory, WriteReadRoundTrip) {
  mgso::testing::ScopedTempDir dir;
  std::vector<TimedPose> poses;
  for (int i = 0; i < 5; ++i) {
    poses.push_back({1403715273.262143 + 0.05 * i,
                     SE3d::Exp((Vec6d() << 0.1 * i, -0.2, 0.3, 0.4, -0.1 * i, 0.2).finished())});
  }
  WriteTumTrajectory(dir.path() / "traj.txt", poses, "estimated");
  const auto back = ReadTumTrajectory(dir.path() / "traj.txt");
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].timestamp, poses[i].timestamp);  // full double precision
    EXPECT_LT((back[i].world_from_cam.translation() - poses[i].world_from_cam.translation()).norm(),
              1e-8);
    EXPECT_LT((back[i].world_from_cam.Inverse() * poses[i].world_from_cam).Log().norm(), 1e-7);
  }
}

TEST(TumTrajectory, MalformedLinesNameFileAndLine) {
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      ParseTumTrajectory(text, "traj.txt");
      FAIL() << "no error for: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("1 2 3\n", "traj.txt:1:");
  expect_error("# c\n1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "traj.txt:3:");  // repeated time
  expect_error("2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "back in time");
  expect_error("1 0 0 0 0 0 0 0\n", "quaternion");
  expect_error("1 0 0 x 0 0 0 1\n", "'x' is not a number");
}

TEST(ParseSegmentedTrajectory, SplitsAtSegmentLines) {
  const std::string text =
      "# timestamp tx ty tz qx qy qz qw\n"
      "# segment 0\n"
      "1.0 0 0 0 0 0 0 1\n"
      "1.1 1 0 0 0 0 0 1\n"
      "# segment 1\n"
      "# another comment\n"
      "1.5 2 0 0 0 0 0 2\n"
      "\n"
      "1.6 3 0 0 0 0 0 1\n";
  const SegmentedTrajectory t = ParseSegmentedTrajectory(text, "traj.txt");
  ASSERT_EQ(t.segments.size(), 2u);
  EXPECT_EQ(t.segments[0].id, 0);
  EXPECT_EQ(t.segments[1].id, 1);
  EXPECT_EQ(t.segments[0].poses.size(), 2u);
  EXPECT_EQ(t.segments[1].poses.size(), 2u);
  EXPECT_EQ(t.size(), 4);
  EXPECT_NEAR(t.segments[1].poses[0].world_from_cam.unit_quaternion().w(), 1.0, 1e-15);
  EXPECT_EQ(t.AllPoses().size(), 4u);
  // Without segment lines: one segment, id 0.
  EXPECT_EQ(ParseSegmentedTrajectory("1 0 0 0 0 0 0 1\n", "x").segments.size(), 1u);
}

TEST(ParseSegmentedTrajectory, MalformedInputNamesFileAndLine) {
  ExpectInputError([] { ParseSegmentedTrajectory("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", "t.txt"); },
                   {"t.txt:2", "expected 8 numbers", "got 7"});
  ExpectInputError([] { ParseSegmentedTrajectory("1 0 0 0 0 0 0 1\n2 0 x 0 0 0 0 1\n", "t.txt"); },
                   {"t.txt:2", "'x' is not a number"});
  ExpectInputError([] { ParseSegmentedTrajectory("1 0 0 0 0 0 0 0\n", "t.txt"); },
                   {"t.txt:1", "quaternion"});
  ExpectInputError([] { ParseSegmentedTrajectory("2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "t.txt"); },
                   {"t.txt:2", "back in time"});
  ExpectInputError([] { ParseSegmentedTrajectory("# segment one\n1 0 0 0 0 0 0 1\n", "t.txt"); },
                   {"t.txt:1", "# segment <integer>"});
  ExpectInputError([] { ParseSegmentedTrajectory("# only comments\n\n", "t.txt"); },
                   {"t.txt", "no poses"});
}

TEST(FormatSegmentedTrajectory, ReadsBackWithItsSegmentsAndShortestTimestamps) {
  SegmentedTrajectory t;
  t.segments.push_back({0, {{1.0, SE3d()}, {1.0333333333333334, SE3d()}}});
  t.segments.push_back({3, {{1305031102.175304, SE3d(SO3d(), Vec3d(0.5, -1, 2))}}});
  const std::string text = FormatSegmentedTrajectory(t, "header");
  EXPECT_EQ(text.rfind("# header\n# segment 0\n1 0 0 0 0 0 0 1\n", 0), 0u) << text;
  EXPECT_NE(text.find("\n1305031102.175304 0.5 -1 2 "), std::string::npos) << text;
  const SegmentedTrajectory back = ParseSegmentedTrajectory(text, "t.txt");
  ASSERT_EQ(back.segments.size(), 2u);
  EXPECT_EQ(back.segments[1].id, 3);
  // Timestamps read back exactly (shortest round trip), whatever their digits.
  EXPECT_EQ(back.segments[0].poses[1].timestamp, 1.0333333333333334);
  EXPECT_EQ(back.segments[1].poses[0].timestamp, 1305031102.175304);
}

}  // namespace
}  // namespace mgso::io
