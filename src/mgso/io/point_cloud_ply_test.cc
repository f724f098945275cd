#include "mgso/io/point_cloud_ply.h"

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "mgso/io/config.h"
#include "mgso/testing/expect_error.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso::io {
namespace {

namespace fs = std::filesystem;

class PointCloudPlyTest : public ::testing::Test {
 protected:
  mgso::testing::ScopedTempDir temp_;
  const fs::path dir_ = temp_.path();
};

std::vector<CloudPoint> SamplePoints() {
  std::vector<CloudPoint> points;
  for (int i = 0; i < 5; ++i) {
    CloudPoint p;
    p.position = Vec3f(0.5f * static_cast<float>(i), -1.25f, 3.0f + static_cast<float>(i));
    p.rgb = {static_cast<std::uint8_t>(10 * i), 200, 255};
    p.source = static_cast<std::uint8_t>(i % 4);
    p.keyframe = i == 0 ? -1 : 1000 + i;
    p.confidence = 0.125f * static_cast<float>(i);
    points.push_back(p);
  }
  return points;
}

void ExpectSame(const CloudPoint& a, const CloudPoint& b) {
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.keyframe, b.keyframe);
  EXPECT_EQ(a.confidence, b.confidence);
}

TEST_F(PointCloudPlyTest, BinaryRoundTripIsExact) {
  const std::vector<CloudPoint> points = SamplePoints();
  WritePointCloudPly(dir_ / "points.ply", points);
  // The documented layout: header, then 24 bytes per vertex.
  const std::string data = ReadTextFile(dir_ / "points.ply");
  const std::size_t header_end = data.find("end_header\n") + 11;
  EXPECT_EQ(data.size() - header_end, 24 * points.size());
  EXPECT_NE(data.find("element vertex 5\n"), std::string::npos);

  const std::vector<CloudPoint> read = ReadPointCloudPly(dir_ / "points.ply");
  ASSERT_EQ(read.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) ExpectSame(read[i], points[i]);
}

TEST_F(PointCloudPlyTest, EmptyCloudRoundTrips) {
  WritePointCloudPly(dir_ / "empty.ply", {});
  EXPECT_TRUE(ReadPointCloudPly(dir_ / "empty.ply").empty());
}

TEST_F(PointCloudPlyTest, ReadsAsciiWithOtherPropertyOrder) {
  WriteTextFileAtomic(dir_ / "ascii.ply",
                      "ply\nformat ascii 1.0\nelement vertex 2\nproperty uchar red\n"
                      "property double z\nproperty float x\nproperty float y\n"
                      "property uchar green\nproperty uchar blue\nend_header\n"
                      "7 3.5 1 2 8 9\n255 -1 0 0 0 0\n");
  const std::vector<CloudPoint> read = ReadPointCloudPly(dir_ / "ascii.ply");
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].position, Vec3f(1, 2, 3.5f));
  EXPECT_EQ(read[0].rgb, (std::array<std::uint8_t, 3>{7, 8, 9}));
  EXPECT_EQ(read[1].position, Vec3f(0, 0, -1));
  EXPECT_EQ(read[1].keyframe, -1);  // absent properties keep their defaults
}

// The reader's InputError names the file and the problem.
void ExpectInputError(const fs::path& path, const std::string& problem) {
  mgso::testing::ExpectInputError([&] { ReadPointCloudPly(path); }, {path.string(), problem});
}

TEST_F(PointCloudPlyTest, MalformedFilesNameTheFileAndTheProblem) {
  WriteTextFileAtomic(dir_ / "magic.ply", "off\n");
  ExpectInputError(dir_ / "magic.ply", "not a PLY file");

  WritePointCloudPly(dir_ / "short.ply", SamplePoints());
  std::string data = ReadTextFile(dir_ / "short.ply");
  data.resize(data.size() - 10);
  WriteTextFileAtomic(dir_ / "short.ply", data);
  ExpectInputError(dir_ / "short.ply", "shorter than its 5 vertices");

  WriteTextFileAtomic(dir_ / "huge.ply",
                      "ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\n"
                      "property float x\nproperty float y\nproperty float z\nend_header\n");
  ExpectInputError(dir_ / "huge.ply", "shorter than its");

  WriteTextFileAtomic(dir_ / "noz.ply",
                      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                      "property float y\nend_header\n1 2\n");
  ExpectInputError(dir_ / "noz.ply", "no property 'z'");

  WriteTextFileAtomic(dir_ / "type.ply",
                      "ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n");
  ExpectInputError(dir_ / "type.ply", "unknown property type 'half'");

  WriteTextFileAtomic(dir_ / "incomplete.ply",
                      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n1 2 3\n4 5\n");
  ExpectInputError(dir_ / "incomplete.ply", "vertex 1 has 2 values for 3 properties");

  // A 5- and a 7-number line make 12 numbers, as two good lines do: still malformed.
  WriteTextFileAtomic(dir_ / "tokens.ply",
                      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                      "property float y\nproperty float z\nproperty uchar red\n"
                      "property uchar green\nproperty uchar blue\nend_header\n"
                      "1 2 3 4 5\n6 7 8 9 10 11 12\n");
  ExpectInputError(dir_ / "tokens.ply", "vertex 0 has 5 values for 6 properties");

  WriteTextFileAtomic(dir_ / "nan_ascii.ply",
                      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n1 nan 3\n");
  ExpectInputError(dir_ / "nan_ascii.ply", "nan_ascii.ply:8: 'nan' is not a number");

  std::vector<CloudPoint> points = SamplePoints();
  points.back().position.y() = std::numeric_limits<float>::infinity();
  WritePointCloudPly(dir_ / "inf.ply", points);
  ExpectInputError(dir_ / "inf.ply", "vertex " + std::to_string(points.size() - 1) +
                                         ": property y is not a finite number");

  WriteTextFileAtomic(dir_ / "bigendian.ply",
                      "ply\nformat binary_big_endian 1.0\nelement vertex 0\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n");
  ExpectInputError(dir_ / "bigendian.ply", "unsupported PLY format");

  ExpectInputError(dir_ / "missing.ply", "");
}

}  // namespace
}  // namespace mgso::io
