#include "mgso/camera/camera_models.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "mgso/testing/numeric_diff.h"

namespace mgso {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Realistic calibrations (pixel units, pixel centres at integers).
// EuRoC MAV cam0 (radial-tangential, DSO's 4-coefficient form), 752×480.
RadTanModel<double> EurocRadTan() {
  RadTanModel<double>::ParamsVector p;
  p << 458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.0;
  return RadTanModel<double>(p);
}
// TUM RGB-D fr1 (OpenCV's five coefficients k1 k2 p1 p2 k3), 640×480.
RadTanModel<double> TumFr1RadTan() {
  RadTanModel<double>::ParamsVector p;
  p << 517.3, 516.5, 318.6, 255.3, 0.2624, -0.9531, -0.0054, 0.0026, 1.1633;
  return RadTanModel<double>(p);
}
// TUM-VI-like equidistant fisheye (≈ 195° diagonal field of view), 512×512.
EquidistantModel<double> FisheyeEquidistant() {
  EquidistantModel<double>::ParamsVector p;
  p << 190.978, 190.973, 254.932, 256.897, 0.0034823894, 0.00071509686, -0.0020532361,
      0.00020293673;
  return EquidistantModel<double>(p);
}
// A milder equidistant fisheye whose whole 752×480 image lies within 90° of the axis.
EquidistantModel<double> MildEquidistant() {
  EquidistantModel<double>::ParamsVector p;
  p << 380.0, 381.0, 375.5, 239.0, -0.012, 0.0051, -0.0031, 0.00052;
  return EquidistantModel<double>(p);
}
// TUM monoVO-like FOV (ATAN) camera, 1280×1024.
FovModel<double> TumMonoFov() {
  FovModel<double>::ParamsVector p;
  p << 0.535719308086809 * 1280, 0.669566858850269 * 1024, 0.493248545285398 * 1280 - 0.5,
      0.500408664348414 * 1024 - 0.5, 0.897966326944875;
  return FovModel<double>(p);
}
PinholeModel<double> SomePinhole() {
  return PinholeModel<double>(PinholeModel<double>::ParamsVector(520.0, 525.0, 319.5, 239.5));
}

// Points spread over the image (by unprojecting a grid of pixels) at several depths, plus
// points on and next to the optical axis.
template <typename Model>
std::vector<Vector3d> TestPoints(const Model& model, int width, int height) {
  std::vector<Vector3d> points = {Vector3d(0.0, 0.0, 1.0), Vector3d(1e-9, -2e-9, 2.0),
                                  Vector3d(1e-5, 3e-6, 0.5)};
  for (int v = 0; v <= 4; ++v) {
    for (int u = 0; u <= 4; ++u) {
      const Vector2d pixel(0.1 * width + 0.8 * width * u / 4.0,
                           0.1 * height + 0.8 * height * v / 4.0);
      Vector3d ray;
      if (!model.Unproject(pixel, &ray)) continue;
      points.emplace_back(ray * (0.7 + 0.3 * (u + v)));
    }
  }
  return points;
}

// Largest |entry| (a plain loop: GCC 12 warns falsely inside Eigen's AVX-512 max reduction).
double MaxAbs(const Eigen::MatrixXd& m) {
  double result = 0.0;
  for (Eigen::Index i = 0; i < m.size(); ++i) result = std::max(result, std::abs(m.data()[i]));
  return result;
}

template <typename Model>
void ExpectJacobiansMatchNumeric(const Model& model, int width, int height) {
  using ParamsVector = typename Model::ParamsVector;
  constexpr int kP = Model::kNumParams;
  const std::vector<Vector3d> points = TestPoints(model, width, height);
  ASSERT_GE(points.size(), 20u) << Model::kName;
  for (const Vector3d& p : points) {
    Vector2d pixel;
    Eigen::Matrix<double, 2, 3> d_point;
    Eigen::Matrix<double, 2, kP> d_params;
    ASSERT_TRUE(model.Project(p, &pixel, &d_point, &d_params)) << p.transpose();

    const Eigen::MatrixXd numeric_point = testing::NumericJacobian(
        [&](const Eigen::VectorXd& q) {
          Vector2d out;
          EXPECT_TRUE(model.Project(Vector3d(q), &out));
          return Eigen::VectorXd(out);
        },
        Eigen::VectorXd(p));
    const Eigen::MatrixXd numeric_params = testing::NumericJacobian(
        [&](const Eigen::VectorXd& params) {
          const Model perturbed{ParamsVector(params)};
          Vector2d out;
          EXPECT_TRUE(perturbed.Project(p, &out));
          return Eigen::VectorXd(out);
        },
        Eigen::VectorXd(model.params()));
    // Entries are O(f) ~ 500; central differences are good to ~1e-7 here.
    const double scale = std::max(1.0, MaxAbs(numeric_point));
    EXPECT_LT(MaxAbs(Eigen::MatrixXd(d_point) - numeric_point), 1e-6 * scale)
        << Model::kName << " at " << p.transpose() << "\nanalytic\n"
        << d_point << "\nnumeric\n"
        << numeric_point;
    const double params_scale = std::max(1.0, MaxAbs(numeric_params));
    EXPECT_LT(MaxAbs(Eigen::MatrixXd(d_params) - numeric_params), 1e-6 * params_scale)
        << Model::kName << " at " << p.transpose() << "\nanalytic\n"
        << d_params << "\nnumeric\n"
        << numeric_params;
  }
}

TEST(CameraModels, PinholeJacobians) { ExpectJacobiansMatchNumeric(SomePinhole(), 640, 480); }
TEST(CameraModels, RadTanJacobians) {
  ExpectJacobiansMatchNumeric(EurocRadTan(), 752, 480);
  ExpectJacobiansMatchNumeric(TumFr1RadTan(), 640, 480);
}
TEST(CameraModels, EquidistantJacobians) {
  ExpectJacobiansMatchNumeric(FisheyeEquidistant(), 512, 512);
  ExpectJacobiansMatchNumeric(MildEquidistant(), 752, 480);
}
TEST(CameraModels, FovJacobians) { ExpectJacobiansMatchNumeric(TumMonoFov(), 1280, 1024); }

TEST(CameraModels, FovJacobiansNearThePinholeLimit) {
  // Both sides of kSmallOmega, where the closed form switches to its series.
  for (const double omega : {1e-7, 5e-6, 2e-5, 1e-3}) {
    FovModel<double>::ParamsVector p;
    p << 500.0, 500.0, 320.0, 240.0, omega;
    ExpectJacobiansMatchNumeric(FovModel<double>(p), 640, 480);
  }
}

template <typename Model>
void ExpectUnprojectInvertsProject(const Model& model, int width, int height) {
  for (const Vector3d& p : TestPoints(model, width, height)) {
    Vector2d pixel;
    ASSERT_TRUE(model.Project(p, &pixel));
    Vector3d ray;
    ASSERT_TRUE(model.Unproject(pixel, &ray)) << Model::kName << " " << pixel.transpose();
    EXPECT_DOUBLE_EQ(ray.z(), 1.0);
    EXPECT_LT((ray - p / p.z()).norm(), 1e-9) << Model::kName << " " << p.transpose();
  }
}

TEST(CameraModels, UnprojectReturnsTheRayOfTheProjectedPoint) {
  ExpectUnprojectInvertsProject(SomePinhole(), 640, 480);
  ExpectUnprojectInvertsProject(EurocRadTan(), 752, 480);
  ExpectUnprojectInvertsProject(TumFr1RadTan(), 640, 480);
  ExpectUnprojectInvertsProject(FisheyeEquidistant(), 512, 512);
  ExpectUnprojectInvertsProject(MildEquidistant(), 752, 480);
  ExpectUnprojectInvertsProject(TumMonoFov(), 1280, 1024);
}

// Every pixel of the image: undistort (Unproject), distort again (Project), compare.
// Returns the number of pixels Unproject rejected.
template <typename Model>
int ExpectRoundTripOverWholeImage(const Model& model, int width, int height) {
  double worst = 0.0;
  int rejected = 0;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Vector2d pixel(u, v);
      Vector3d ray;
      if (!model.Unproject(pixel, &ray)) {
        ++rejected;
        continue;
      }
      Vector2d back;
      if (!model.Project(ray, &back)) {
        ADD_FAILURE() << Model::kName << ": unprojected ray of " << pixel.transpose()
                      << " does not project";
        continue;
      }
      worst = std::max(worst, (back - pixel).norm());
    }
  }
  EXPECT_LT(worst, 1e-3) << Model::kName;
  // The inversion is far better than the requirement.
  EXPECT_LT(worst, 1e-6) << Model::kName;
  return rejected;
}

TEST(CameraModels, RoundTripOverWholeImage) {
  EXPECT_EQ(ExpectRoundTripOverWholeImage(SomePinhole(), 640, 480), 0);
  EXPECT_EQ(ExpectRoundTripOverWholeImage(EurocRadTan(), 752, 480), 0);
  EXPECT_EQ(ExpectRoundTripOverWholeImage(TumFr1RadTan(), 640, 480), 0);
  EXPECT_EQ(ExpectRoundTripOverWholeImage(MildEquidistant(), 752, 480), 0);
  EXPECT_EQ(ExpectRoundTripOverWholeImage(TumMonoFov(), 1280, 1024), 0);
}

TEST(CameraModels, FisheyeRoundTripRejectsExactlyThePixelsBeyond90Degrees) {
  // The TUM-VI-like fisheye sees more than a hemisphere: its corners have no ray with z > 0.
  const EquidistantModel<double> model = FisheyeEquidistant();
  const double max_theta_d = model.DistortAngle(0.5 * M_PI);
  int beyond = 0;
  for (int v = 0; v < 512; ++v) {
    for (int u = 0; u < 512; ++u) {
      const double xd = (u - model.cx()) / model.fx();
      const double yd = (v - model.cy()) / model.fy();
      if (std::hypot(xd, yd) >= max_theta_d) ++beyond;
    }
  }
  EXPECT_GT(beyond, 1000);
  EXPECT_EQ(ExpectRoundTripOverWholeImage(model, 512, 512), beyond);
}

// Hand-computed values (see the formulas in camera_models.h), so a wrong formula fails.
TEST(CameraModels, RadTanKnownValue) {
  RadTanModel<double>::ParamsVector p;
  p << 1.0, 1.0, 0.0, 0.0, -0.28, 0.07, 0.001, -0.002, 0.01;
  // r² = 0.13, ρ = 1 − 0.28·0.13 + 0.07·0.13² + 0.01·0.13³ = 0.96480497;
  // xd = 0.3ρ + 2·0.001·0.3·(−0.2) − 0.002·(0.13 + 0.18) = 0.288701491,
  // yd = −0.2ρ + 0.001·(0.13 + 0.08) + 2·(−0.002)·0.3·(−0.2) = −0.192510994.
  Vector2d distorted;
  ASSERT_TRUE(RadTanModel<double>(p).Distort(Vector2d(0.3, -0.2), &distorted));
  EXPECT_NEAR(distorted.x(), 0.288701491, 1e-12);
  EXPECT_NEAR(distorted.y(), -0.192510994, 1e-12);

  // Through K: fx = 400, cx = 300.
  p[0] = 400.0;
  p[1] = 410.0;
  p[2] = 300.0;
  p[3] = 200.0;
  Vector2d pixel;
  ASSERT_TRUE(RadTanModel<double>(p).Project(Vector3d(0.6, -0.4, 2.0), &pixel));
  EXPECT_NEAR(pixel.x(), 400.0 * 0.288701491 + 300.0, 1e-9);
  EXPECT_NEAR(pixel.y(), 410.0 * -0.192510994 + 200.0, 1e-9);
}

TEST(CameraModels, EquidistantKnownValue) {
  EquidistantModel<double>::ParamsVector p;
  p << 1.0, 1.0, 0.0, 0.0, 0.01, -0.02, 0.003, -0.0005;
  // r = 0.75, θ = atan(0.75) = 0.6435011088, θd = θ(1 + 0.01θ² − 0.02θ⁴ + 0.003θ⁶ − 0.0005θ⁸)
  // = 0.6440865546, (xd, yd) = θd/r · (0.6, 0.45).
  Vector2d distorted;
  ASSERT_TRUE(EquidistantModel<double>(p).Distort(Vector2d(0.6, 0.45), &distorted));
  EXPECT_NEAR(distorted.x(), 0.5152692436551689, 1e-12);
  EXPECT_NEAR(distorted.y(), 0.3864519327413767, 1e-12);
}

TEST(CameraModels, FovKnownValue) {
  FovModel<double>::ParamsVector p;
  p << 1.0, 1.0, 0.0, 0.0, 0.9;
  // r = √0.41, rd = atan(2r tan 0.45) / 0.9, (xd, yd) = rd/r · (0.5, −0.4).
  Vector2d distorted;
  ASSERT_TRUE(FovModel<double>(p).Distort(Vector2d(0.5, -0.4), &distorted));
  EXPECT_NEAR(distorted.x(), 0.48066183037550997, 1e-12);
  EXPECT_NEAR(distorted.y(), -0.384529464300408, 1e-12);
}

TEST(CameraModels, RadTanMatchesOpenCv) {
  const RadTanModel<double> model = TumFr1RadTan();
  const auto& q = model.params();
  const cv::Matx33d k(q[0], 0, q[2], 0, q[1], q[3], 0, 0, 1);
  const std::vector<double> distortion = {q[4], q[5], q[6], q[7], q[8]};
  std::vector<cv::Point3d> points;
  for (const Vector3d& p : TestPoints(model, 640, 480)) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> projected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, distortion, projected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Vector2d pixel;
    ASSERT_TRUE(model.Project(Vector3d(points[i].x, points[i].y, points[i].z), &pixel));
    EXPECT_NEAR(pixel.x(), projected[i].x, 1e-9);
    EXPECT_NEAR(pixel.y(), projected[i].y, 1e-9);
  }
}

TEST(CameraModels, EquidistantMatchesOpenCvFisheye) {
  const EquidistantModel<double> model = MildEquidistant();
  const auto& q = model.params();
  const cv::Matx33d k(q[0], 0, q[2], 0, q[1], q[3], 0, 0, 1);
  const cv::Vec4d distortion(q[4], q[5], q[6], q[7]);
  std::vector<cv::Point3d> points;
  for (const Vector3d& p : TestPoints(model, 752, 480)) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> projected;
  cv::fisheye::projectPoints(points, projected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k,
                             distortion);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Vector2d pixel;
    ASSERT_TRUE(model.Project(Vector3d(points[i].x, points[i].y, points[i].z), &pixel));
    EXPECT_NEAR(pixel.x(), projected[i].x, 1e-8);
    EXPECT_NEAR(pixel.y(), projected[i].y, 1e-8);
  }
}

TEST(CameraModels, ProjectRejectsPointsBehindOrOnTheCamera) {
  Vector2d pixel;
  EXPECT_FALSE(SomePinhole().Project(Vector3d(0.1, 0.2, 0.0), &pixel));
  EXPECT_FALSE(EurocRadTan().Project(Vector3d(0.1, 0.2, -1.0), &pixel));
  EXPECT_FALSE(FisheyeEquidistant().Project(Vector3d(1.0, 0.0, -0.1), &pixel));
  EXPECT_FALSE(TumMonoFov().Project(Vector3d(0.0, 0.0, 1e-9), &pixel));
  EXPECT_FALSE(SomePinhole().Project(Vector3d(0.0, 0.0, std::nan("")), &pixel));
}

TEST(CameraModels, RadTanRejectsPointsBeyondTheFold) {
  // r ρ(r) = r − 0.5 r³ is increasing up to r² = 1/1.5.
  RadTanModel<double>::ParamsVector p;
  p << 500.0, 500.0, 320.0, 240.0, -0.5, 0.0, 0.0, 0.0, 0.0;
  const RadTanModel<double> model(p);
  EXPECT_NEAR(model.max_valid_radius(), std::sqrt(1.0 / 1.5), 1e-9);
  Vector2d pixel;
  EXPECT_TRUE(model.Project(Vector3d(0.8, 0.0, 1.0), &pixel));
  EXPECT_FALSE(model.Project(Vector3d(0.83, 0.0, 1.0), &pixel));
  // A pixel beyond the largest distorted radius has no preimage.
  const double max_distorted = std::sqrt(1.0 / 1.5) * (1.0 - 0.5 / 1.5);
  Vector3d ray;
  EXPECT_TRUE(model.Unproject(Vector2d(320.0 + 500.0 * 0.99 * max_distorted, 240.0), &ray));
  EXPECT_FALSE(model.Unproject(Vector2d(320.0 + 500.0 * 1.01 * max_distorted, 240.0), &ray));
  // Realistic calibrations do not fold.
  EXPECT_TRUE(std::isinf(EurocRadTan().max_valid_radius()));
  EXPECT_TRUE(std::isinf(TumFr1RadTan().max_valid_radius()));
}

TEST(CameraModels, FovUnprojectRejectsPixelsBeyondItsFieldOfView) {
  FovModel<double>::ParamsVector p;
  p << 100.0, 100.0, 0.0, 0.0, 1.2;
  const FovModel<double> model(p);
  // rd ω must stay below π/2: rd < 1.309.
  Vector3d ray;
  EXPECT_TRUE(model.Unproject(Vector2d(130.0, 0.0), &ray));
  EXPECT_FALSE(model.Unproject(Vector2d(131.0, 0.0), &ray));
}

TEST(CameraModels, FovIsContinuousAtThePinholeLimit) {
  Vector2d previous = Vector2d::Zero();
  for (const double omega : {0.0, 1e-7, 9.9e-6, 1.01e-5, 1e-4}) {
    FovModel<double>::ParamsVector p;
    p << 500.0, 500.0, 320.0, 240.0, omega;
    Vector2d pixel;
    ASSERT_TRUE(FovModel<double>(p).Project(Vector3d(0.5, -0.3, 1.0), &pixel));
    if (omega == 0.0) {
      EXPECT_NEAR(pixel.x(), 570.0, 1e-12);
      EXPECT_NEAR(pixel.y(), 90.0, 1e-12);
    } else {
      EXPECT_LT((pixel - previous).norm(), 1e-5);
    }
    previous = pixel;
    Vector3d ray;
    ASSERT_TRUE(FovModel<double>(p).Unproject(pixel, &ray));
    EXPECT_LT((ray - Vector3d(0.5, -0.3, 1.0)).norm(), 1e-12) << omega;
  }
}

TEST(CameraModels, CameraVariantHelpers) {
  const std::vector<double> radtan8 = {458.654, 457.296, 367.215, 248.375,
                                       -0.28,   0.07,    0.0002,  1.8e-05};
  std::optional<CameraModel> model = MakeCameraModel("radtan", radtan8);
  ASSERT_TRUE(model.has_value());
  const Camera camera{*model, 752, 480};
  EXPECT_EQ(ModelName(camera), "RadTan");
  std::vector<double> expected = radtan8;
  expected.push_back(0.0);  // k3
  EXPECT_EQ(Params(camera), expected);
  EXPECT_EQ(Intrinsics(camera), Eigen::Vector4d(458.654, 457.296, 367.215, 248.375));
  EXPECT_FALSE(IsPinhole(camera));

  Vector2d pixel;
  ASSERT_TRUE(Project(camera, Vector3d(0.1, 0.2, 1.5), &pixel));
  Vector3d ray;
  ASSERT_TRUE(Unproject(camera, pixel, &ray));
  EXPECT_LT((ray - Vector3d(0.1, 0.2, 1.5) / 1.5).norm(), 1e-10);
  EXPECT_TRUE(InImage(camera, Vector2d(0.0, 479.0)));
  EXPECT_FALSE(InImage(camera, Vector2d(751.01, 0.0)));
  EXPECT_FALSE(InImage(camera, Vector2d(-0.01, 0.0)));

  const std::vector<double> four = {500.0, 500.0, 320.0, 240.0};
  const std::vector<double> eight = {500.0, 500.0, 320.0, 240.0, 0.1, 0.0, 0.0, 0.0};
  const std::vector<double> five = {500.0, 500.0, 320.0, 240.0, 0.9};
  EXPECT_EQ(ModelName({*MakeCameraModel("Pinhole", four), 640, 480}), "Pinhole");
  EXPECT_TRUE(IsPinhole({*MakeCameraModel("Pinhole", four), 640, 480}));
  EXPECT_EQ(ModelName({*MakeCameraModel("KannalaBrandt", eight), 640, 480}), "EquiDistant");
  EXPECT_EQ(ModelName({*MakeCameraModel("EquiDistant", eight), 640, 480}), "EquiDistant");
  EXPECT_EQ(ModelName({*MakeCameraModel("FOV", five), 640, 480}), "FOV");
  EXPECT_FALSE(MakeCameraModel("Pinhole", five).has_value());
  EXPECT_FALSE(MakeCameraModel("FOV", four).has_value());
  EXPECT_FALSE(MakeCameraModel("DoubleSphere", five).has_value());
}

TEST(CameraModels, WorksWithFloat) {
  PinholeModel<float> pinhole(PinholeModel<float>::ParamsVector(500.f, 500.f, 320.f, 240.f));
  Eigen::Vector2f pixel;
  ASSERT_TRUE(pinhole.Project(Eigen::Vector3f(0.1f, 0.2f, 2.0f), &pixel));
  EXPECT_FLOAT_EQ(pixel.x(), 345.f);
  RadTanModel<float>::ParamsVector p;
  p << 458.654f, 457.296f, 367.215f, 248.375f, -0.2834f, 0.07396f, 0.0002f, 1.8e-5f, 0.0f;
  const RadTanModel<float> radtan(p);
  Eigen::Vector3f ray;
  ASSERT_TRUE(radtan.Unproject(Eigen::Vector2f(10.f, 470.f), &ray));
  ASSERT_TRUE(radtan.Project(ray, &pixel));
  EXPECT_LT((pixel - Eigen::Vector2f(10.f, 470.f)).norm(), 1e-2f);
}

}  // namespace
}  // namespace mgso
