#include "mgso/camera/pinhole_camera.h"

#include <gtest/gtest.h>

#include "mgso/util/error.h"

namespace mgso {
namespace {

const PinholeCamera kCamera{640, 480, 525.0, 520.0, 319.5, 239.5};

TEST(PinholeCamera, KAndProjection) {
  const Eigen::Matrix3d k = kCamera.K();
  EXPECT_EQ(k(0, 0), 525.0);
  EXPECT_EQ(k(1, 1), 520.0);
  EXPECT_EQ(k(0, 2), 319.5);
  EXPECT_EQ(k(1, 2), 239.5);
  EXPECT_EQ(k(2, 2), 1.0);
  EXPECT_EQ(k(0, 1), 0.0);
  EXPECT_TRUE((k * kCamera.KInverse()).isIdentity(1e-12));

  const Eigen::Vector3d p(0.3, -0.2, 2.0);
  const Eigen::Vector2d pixel = kCamera.Project(p);
  EXPECT_DOUBLE_EQ(pixel.x(), 525.0 * 0.15 + 319.5);
  EXPECT_DOUBLE_EQ(pixel.y(), 520.0 * -0.1 + 239.5);
  EXPECT_TRUE(kCamera.Unproject(pixel, 2.0).isApprox(p, 1e-12));
  EXPECT_TRUE(kCamera.Unproject(pixel).isApprox(p / 2.0, 1e-12));
  const Eigen::Vector3d homogeneous = kCamera.K() * p;
  EXPECT_TRUE((homogeneous.head<2>() / homogeneous.z()).isApprox(pixel, 1e-12));

  EXPECT_TRUE(kCamera.InImage({0.0, 0.0}));
  EXPECT_TRUE(kCamera.InImage({639.0, 479.0}));
  EXPECT_FALSE(kCamera.InImage({639.5, 10.0}));
  EXPECT_FALSE(kCamera.InImage({2.0, 10.0}, 3.0));
}

TEST(PinholeCamera, PyramidLevelMapsBlockCentres) {
  // A 2×2-mean pyramid: level-l pixel i averages level-0 pixels [2^l i, 2^l (i + 1) − 1],
  // whose centre is at level-0 coordinate 2^l i + (2^l − 1) / 2. The level-l camera must
  // project any point to level-l coordinate i exactly where level 0 sees that centre.
  for (int level = 0; level <= 4; ++level) {
    const PinholeCamera coarse = kCamera.AtPyramidLevel(level);
    const double scale = 1 << level;
    EXPECT_EQ(coarse.width, 640 >> level);
    EXPECT_EQ(coarse.height, 480 >> level);
    EXPECT_DOUBLE_EQ(coarse.fx, 525.0 / scale);
    for (const double i : {0.0, 1.0, 7.0, 33.0}) {
      const double fine = scale * i + (scale - 1.0) / 2.0;
      const Eigen::Vector3d p = kCamera.Unproject({fine, fine}, 3.0);
      const Eigen::Vector2d at_level = coarse.Project(p);
      EXPECT_NEAR(at_level.x(), i, 1e-12) << "level " << level;
      EXPECT_NEAR(at_level.y(), i, 1e-12) << "level " << level;
    }
  }
  // Level-0 pixels 0 and 1 average into level-1 pixel 0, centred at level-0 coordinate 0.5.
  const PinholeCamera level1 = kCamera.AtPyramidLevel(1);
  EXPECT_DOUBLE_EQ(level1.cx, (319.5 + 0.5) / 2.0 - 0.5);
  EXPECT_DOUBLE_EQ(level1.cy, 119.5);
  EXPECT_NEAR(level1.Project(kCamera.Unproject({0.5, 0.5}, 1.0)).x(), 0.0, 1e-12);
  EXPECT_EQ(kCamera.AtPyramidLevel(0), kCamera);
  EXPECT_THROW(kCamera.AtPyramidLevel(-1), InternalError);
}

TEST(PinholeCamera, ScaledAndResized) {
  const PinholeCamera half = kCamera.Scaled(0.5);
  EXPECT_EQ(half, kCamera.AtPyramidLevel(1));
  const PinholeCamera resized = kCamera.Resized(320, 240);
  EXPECT_EQ(resized, kCamera.AtPyramidLevel(1));
  // Image corners (pixel edges at −0.5 and w − 0.5) stay image corners.
  const PinholeCamera up = kCamera.Scaled(1.5);
  EXPECT_EQ(up.width, 960);
  EXPECT_EQ(up.height, 720);
  const Eigen::Vector3d corner = kCamera.Unproject({639.5, -0.5}, 1.0);
  EXPECT_NEAR(up.Project(corner).x(), 959.5, 1e-12);
  EXPECT_NEAR(up.Project(corner).y(), -0.5, 1e-12);
  const PinholeCamera odd = kCamera.Resized(500, 400);
  EXPECT_NEAR(odd.Project(corner).x(), 499.5, 1e-12);
  EXPECT_NEAR(odd.Project(corner).y(), -0.5, 1e-12);
}

TEST(PinholeCamera, Validate) {
  EXPECT_NO_THROW(kCamera.Validate());
  PinholeCamera bad = kCamera;
  bad.fx = -1.0;
  EXPECT_THROW(bad.Validate(), InputError);
  bad = kCamera;
  bad.fy = 0.0;
  EXPECT_THROW(bad.Validate(), InputError);
  bad = kCamera;
  bad.width = 0;
  EXPECT_THROW(bad.Validate(), InputError);
  bad = kCamera;
  bad.cx = std::nan("");
  EXPECT_THROW(bad.Validate(), InputError);
  try {
    bad.Validate("calib.txt");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_EQ(error.source(), "calib.txt");
  }
}

TEST(PinholeCamera, NumPyramidLevels) {
  EXPECT_EQ(NumPyramidLevels(640, 480), 4);    // 640×480 … 80×60 (4800 <= 5000 px).
  EXPECT_EQ(NumPyramidLevels(752, 480), 5);    // … 94×60, then 47×30: odd width stops.
  EXPECT_EQ(NumPyramidLevels(1280, 1024), 6);  // Capped at 6 levels (40×32).
  EXPECT_EQ(NumPyramidLevels(1920, 1080), 4);  // 240×135: odd height.
  EXPECT_EQ(NumPyramidLevels(641, 480), 1);
  EXPECT_EQ(NumPyramidLevels(640, 481), 1);
  EXPECT_EQ(NumPyramidLevels(100, 50), 1);  // 5000 px is not more than 5000.
  EXPECT_EQ(NumPyramidLevels(102, 50), 2);
  EXPECT_EQ(NumPyramidLevels(640, 480, 3), 3);
  EXPECT_EQ(NumPyramidLevels(640, 480, 6, 100000), 2);
}

}  // namespace
}  // namespace mgso
