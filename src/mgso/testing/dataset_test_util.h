#pragma once
// Small fixtures for the dataset reader tests: tiny images with a per-frame pattern, a
// camera.txt, and matchers for InputError messages.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "mgso/geometry/quaternion.h"
#include "mgso/geometry/se3.h"
#include "mgso/image/image_io.h"
#include "mgso/testing/expect_error.h"
#include "mgso/util/error.h"

namespace mgso::io::testing {

using mgso::testing::ExpectInputError;

// Colour image whose pixels encode the frame number, so a test can tell frames apart.
inline ImageRgb8 PatternImage(int width, int height, int frame) {
  ImageRgb8 image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      image(x, y, 0) = static_cast<std::uint8_t>(10 * frame);
      image(x, y, 1) = static_cast<std::uint8_t>(x);
      image(x, y, 2) = static_cast<std::uint8_t>(y);
    }
  }
  return image;
}

// Gray image whose pixels encode the frame number (20 · frame + x).
inline ImageU8 GrayPatternImage(int width, int height, int frame) {
  ImageU8 image(width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) image(x, y) = static_cast<std::uint8_t>(20 * frame + x);
  }
  return image;
}

inline void WritePatternImage(const std::filesystem::path& path, int width, int height, int frame) {
  std::filesystem::create_directories(path.parent_path());
  WriteImage(path, PatternImage(width, height, frame));
}

// A pinhole camera.txt for width × height, passed through.
inline std::string PinholeCameraText(int width, int height, double f = 30.0) {
  return "Pinhole " + std::to_string(f) + " " + std::to_string(f) + " " +
         std::to_string((width - 1) / 2.0) + " " + std::to_string((height - 1) / 2.0) + " 0\n" +
         std::to_string(width) + " " + std::to_string(height) + "\nnone\n" + std::to_string(width) +
         " " + std::to_string(height) + "\n";
}

// The first `rows` rows of a pose's 4×4 matrix, row-major on one line with full precision
// (Replica's traj.txt: 4 rows; KITTI's poses.txt: 3).
inline std::string PoseMatrixLine(const SE3d& pose, int rows) {
  const Mat4d m = pose.matrix();
  std::ostringstream line;
  line.precision(17);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < 4; ++c) line << m(r, c) << (r == rows - 1 && c == 3 ? "\n" : " ");
  }
  return line.str();
}

// A distinct, non-trivial pose for each k.
inline SE3d TestPose(double k) {
  const Vec3d axis = Vec3d(0.3, -0.5, 0.8).normalized();
  return SE3d(SO3d::Exp(axis * (0.1 + 0.05 * k)), Vec3d(1.0 + 0.1 * k, -2.0 + 0.02 * k, 0.5));
}

inline void ExpectPoseNear(const SE3d& actual, const SE3d& expected, double tolerance = 1e-9) {
  EXPECT_LE((actual.translation() - expected.translation()).norm(), tolerance)
      << actual.translation().transpose() << " vs " << expected.translation().transpose();
  EXPECT_LE((actual.rotation_matrix() - expected.rotation_matrix()).norm(), tolerance);
}

}  // namespace mgso::io::testing
