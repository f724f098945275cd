#include "mgso/splat/projection.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/splat/covariance.h"
#include "mgso/splat/spherical_harmonics.h"
#include "mgso/testing/numeric_diff.h"
#include "mgso/util/error.h"

namespace mgso::splat {
namespace {

using Eigen::VectorXd;

constexpr int kRest = 3 * ShRestCoefficients(3);  // 45
// x = (position 3, log_scale 3, rotation 4, opacity_logit 1, color 3, sh_rest 45).
constexpr int kNumParamValues = 14 + kRest;

View TestView() {
  View view;
  view.camera.width = 160;
  view.camera.height = 120;
  view.camera.fx = 150.0;
  view.camera.fy = 140.0;
  view.camera.cx = 79.3;
  view.camera.cy = 60.1;
  view.cam_from_world = SE3d(SO3d::Exp(Vec3d(0.1, -0.2, 0.05)), Vec3d(0.2, -0.1, 0.4));
  return view;
}

// A world point at camera coordinates p_cam.
Vec3d WorldPoint(const View& view, const Vec3d& p_cam) {
  return view.cam_from_world.Inverse() * p_cam;
}

GaussianParams<double> ParamsFrom(const VectorXd& x, int sh_degree) {
  GaussianParams<double> p;
  p.position = x.segment<3>(0);
  p.log_scale = x.segment<3>(3);
  p.rotation = x.segment<4>(6);
  p.opacity_logit = x[10];
  p.color = x.segment<3>(11);
  p.sh_rest = sh_degree > 0 ? x.data() + 14 : nullptr;
  return p;
}

VectorXd PackGrad(const GaussianParamsGrad<double>& g, int sh_degree) {
  VectorXd x = VectorXd::Zero(kNumParamValues);
  x.segment<3>(0) = g.position;
  x.segment<3>(3) = g.log_scale;
  x.segment<4>(6) = g.rotation;
  x[10] = g.opacity_logit;
  x.segment<3>(11) = g.color;
  for (int k = 0; k < 3 * ShRestCoefficients(sh_degree); ++k) {
    x[14 + k] = g.sh_rest[static_cast<std::size_t>(k)];
  }
  return x;
}

// A Gaussian of moderate size and opacity at camera point p_cam.
VectorXd RandomGaussian(std::mt19937& rng, const View& view, const Vec3d& p_cam) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  VectorXd x(kNumParamValues);
  x.segment<3>(0) = WorldPoint(view, p_cam);
  for (int k = 0; k < 3; ++k) x[3 + k] = -2.5 + 0.6 * uniform(rng);
  x.segment<4>(6) =
      Vec4d(uniform(rng), uniform(rng), uniform(rng), uniform(rng)) + Vec4d(1.2, 0.0, 0.0, 0.0);
  x[10] = 0.8 * uniform(rng);
  for (int k = 0; k < 3; ++k) x[11 + k] = 0.5 * uniform(rng) + 0.3;
  for (int k = 0; k < kRest; ++k) x[14 + k] = 0.1 * uniform(rng);
  return x;
}

// Weights of the scalar loss L = Σ w·outputs, one output group at a time or all of them.
struct LossWeights {
  Vec2d mean2d = Vec2d::Zero();
  Vec3d conic = Vec3d::Zero();
  double opacity = 0.0;
  Vec3d rgb = Vec3d::Zero();
  double depth = 0.0;

  double Loss(const ProjectedGaussian<double>& p) const {
    return mean2d.dot(p.mean2d) + conic.dot(p.conic) + opacity * p.opacity + rgb.dot(p.rgb) +
           depth * p.depth;
  }
  ProjectedGaussianGrad<double> AsGrad() const { return {mean2d, conic, opacity, rgb, depth}; }
};

std::vector<LossWeights> WeightSets(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(0.5, 1.5);
  // Conic entries are ~1/σ² px: scaled up so that their terms are not lost.
  LossWeights mean, conic, opacity, rgb, depth, all;
  mean.mean2d = {uniform(rng), -uniform(rng)};
  conic.conic = {30.0 * uniform(rng), -60.0 * uniform(rng), 30.0 * uniform(rng)};
  opacity.opacity = uniform(rng);
  rgb.rgb = {uniform(rng), -uniform(rng), uniform(rng)};
  depth.depth = uniform(rng);
  all = {mean.mean2d, conic.conic, opacity.opacity, rgb.rgb, depth.depth};
  return {mean, conic, opacity, rgb, depth, all};
}

void ExpectNear(const VectorXd& analytic, const VectorXd& numeric, double tolerance,
                const std::string& what) {
  ASSERT_EQ(analytic.size(), numeric.size());
  const double scale = std::max(1e-3, numeric.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < analytic.size(); ++i) {
    EXPECT_NEAR(analytic[i], numeric[i], tolerance * scale) << what << ", entry " << i;
  }
}

// The VJP of the whole per-Gaussian projection against central differences, in double.
void CheckProjectionVjp(const ProjectionCamera<double>& camera, const ProjectionOptions& options,
                        int sh_degree, const VectorXd& x, std::mt19937& rng) {
  ProjectedGaussian<double> projected;
  ASSERT_TRUE(ProjectGaussian(camera, options, sh_degree, ParamsFrom(x, sh_degree), &projected));
  ASSERT_TRUE((projected.rgb.array() > 1e-3).all()) << "at the colour clamp";
  const std::vector<LossWeights> weight_sets = WeightSets(rng);
  const char* names[] = {"mean2d", "conic", "opacity", "rgb", "depth", "all"};
  for (std::size_t s = 0; s < weight_sets.size(); ++s) {
    const LossWeights& w = weight_sets[s];
    const auto loss = [&](const VectorXd& xs) {
      ProjectedGaussian<double> p;
      EXPECT_TRUE(ProjectGaussian(camera, options, sh_degree, ParamsFrom(xs, sh_degree), &p));
      return w.Loss(p);
    };
    GaussianParamsGrad<double> grad;
    ProjectGaussianVjp(camera, options, sh_degree, ParamsFrom(x, sh_degree), w.AsGrad(), &grad);
    VectorXd numeric = testing::NumericGradient(loss, x);
    numeric.tail(kRest - 3 * ShRestCoefficients(sh_degree)).setZero();  // unused at low degree
    ExpectNear(PackGrad(grad, sh_degree), numeric, 1e-6,
               std::string(names[s]) + " at degree " + std::to_string(sh_degree));
  }
}

// ---------------------------------------------------------------------------------------

TEST(ProjectionOptions, DefaultsAreValidAndEveryFieldIsListed) {
  ProjectionOptions options;
  EXPECT_NO_THROW(options.Validate());
  std::set<std::string> names;
  options.VisitFields([&](std::string_view name, auto&) { names.insert(std::string(name)); });
  EXPECT_EQ(names, (std::set<std::string>{"near_plane", "far_plane", "dilation", "fov_clamp",
                                          "opacity_aware_extent", "min_alpha"}));
}

TEST(ProjectionOptions, ValidateNamesTheBadField) {
  const std::vector<std::pair<std::string, std::function<void(ProjectionOptions&)>>> cases = {
      {"near_plane", [](ProjectionOptions& o) { o.near_plane = 0.0f; }},
      {"far_plane", [](ProjectionOptions& o) { o.far_plane = 0.005f; }},
      {"dilation", [](ProjectionOptions& o) { o.dilation = -0.1f; }},
      {"fov_clamp", [](ProjectionOptions& o) { o.fov_clamp = 0.0f; }},
      {"min_alpha", [](ProjectionOptions& o) { o.min_alpha = 1.0f; }},
  };
  for (const auto& [field, spoil] : cases) {
    ProjectionOptions options;
    spoil(options);
    try {
      options.Validate();
      ADD_FAILURE() << field << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("option splat.render.projection." + field),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(ProjectionStages, CovarianceToCameraVjpMatchesFiniteDifferences) {
  const Mat3d w = SO3d::Exp(Vec3d(0.3, -0.5, 0.2)).matrix();
  Mat3d v;
  v << 0.3, -1.0, 0.2, 0.5, 0.9, -0.4, 0.1, 0.7, -0.6;
  const auto loss = [&](const VectorXd& x) {
    const Mat3d sigma = Eigen::Map<const Mat3d>(x.data());
    return v.cwiseProduct(CovarianceToCamera(w, sigma)).sum();
  };
  Mat3d sigma;
  sigma << 2.0, 0.3, -0.1, 0.3, 1.0, 0.2, -0.1, 0.2, 0.5;
  const Mat3d analytic = CovarianceToCameraVjp(w, v);
  const VectorXd numeric =
      testing::NumericGradient(loss, Eigen::Map<const VectorXd>(sigma.data(), 9));
  ExpectNear(Eigen::Map<const VectorXd>(analytic.data(), 9), numeric, 1e-8, "W Σ Wᵀ");
}

TEST(ProjectionStages, ConicVjpMatchesFiniteDifferencesWithFullOffDiagonalGradient) {
  // Σ₂ = [[a, b], [b, c]] as three values; the loss uses the full ∂L/∂B convention.
  const Vec3d v_conic(0.7, -1.9, 1.2);
  const auto loss = [&](const VectorXd& x) {
    Mat2d cov;
    cov << x[0], x[1], x[1], x[2];
    Vec3d conic;
    EXPECT_TRUE(CovarianceToConic(cov, &conic));
    return v_conic.dot(conic);
  };
  const Vec3d abc(3.0, 0.8, 2.0);
  Mat2d cov;
  cov << abc[0], abc[1], abc[1], abc[2];
  Vec3d conic;
  ASSERT_TRUE(CovarianceToConic(cov, &conic));
  Mat2d inverse;
  inverse << conic[0], conic[1], conic[1], conic[2];
  EXPECT_LT((inverse * cov - Mat2d::Identity()).norm(), 1e-14);
  const Mat2d v = CovarianceToConicVjp(conic, v_conic);
  // b sits in both off-diagonal entries: its derivative is the sum of theirs.
  ExpectNear(Vec3d(v(0, 0), v(0, 1) + v(1, 0), v(1, 1)), testing::NumericGradient(loss, abc), 1e-8,
             "conic");
  Mat2d singular;
  singular << 1.0, 1.0, 1.0, 1.0;
  EXPECT_FALSE(CovarianceToConic(singular, &conic));
}

// Σ_c (symmetric, 6 values) and c for PerspectiveProject's finite differences.
VectorXd PackPointAndCovariance(const Vec3d& p, const Mat3d& s) {
  VectorXd x(9);
  x << p, s(0, 0), s(0, 1), s(0, 2), s(1, 1), s(1, 2), s(2, 2);
  return x;
}

Mat3d UnpackCovariance(const VectorXd& x) {
  Mat3d s;
  s << x[3], x[4], x[5], x[4], x[6], x[7], x[5], x[7], x[8];
  return s;
}

void CheckPerspectiveVjp(const ProjectionCamera<double>& camera, const Vec3d& p_cam) {
  Mat3d cov_cam;
  cov_cam << 0.04, 0.01, -0.005, 0.01, 0.03, 0.002, -0.005, 0.002, 0.05;
  const Vec2d v_mean(0.8, -1.3);
  Mat2d v_cov;
  v_cov << 0.6, -0.9, 0.3, 1.1;  // non-symmetric on purpose
  const auto loss = [&](const VectorXd& x) {
    const PerspectiveProjection<double> p =
        PerspectiveProject(camera, Vec3d(x.head<3>()), UnpackCovariance(x));
    return v_mean.dot(p.mean2d) + v_cov.cwiseProduct(p.covariance2d).sum();
  };
  Vec3d v_p;
  Mat3d v_s;
  PerspectiveProjectVjp(camera, p_cam, cov_cam, v_mean, v_cov, &v_p, &v_s);
  VectorXd analytic(9);
  analytic << v_p, v_s(0, 0), v_s(0, 1) + v_s(1, 0), v_s(0, 2) + v_s(2, 0), v_s(1, 1),
      v_s(1, 2) + v_s(2, 1), v_s(2, 2);
  ExpectNear(analytic, testing::NumericGradient(loss, PackPointAndCovariance(p_cam, cov_cam)), 1e-7,
             "persp_proj");
}

TEST(ProjectionStages, PerspectiveVjpMatchesFiniteDifferences) {
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(TestView(), {});
  CheckPerspectiveVjp(camera, Vec3d(0.3, -0.2, 2.0));
}

TEST(ProjectionStages, PerspectiveVjpMatchesFiniteDifferencesOnClampedRays) {
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(TestView(), {});
  // x/z beyond +clamp_x, y/z beyond −clamp_y, and both.
  const double z = 2.0;
  for (const Vec3d& p :
       {Vec3d(1.5 * camera.clamp_x * z, 0.1, z), Vec3d(0.2, -1.4 * camera.clamp_y * z, z),
        Vec3d(-2.0 * camera.clamp_x * z, 1.6 * camera.clamp_y * z, z)}) {
    CheckPerspectiveVjp(camera, p);
  }
}

TEST(ProjectionStages, ClampedRayFreezesTheJacobian) {
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(TestView(), {});
  const Mat3d cov = Mat3d::Identity() * 0.01;
  const double z = 2.0;
  const double x1 = 2.0 * camera.clamp_x * z;
  const double x2 = 3.0 * camera.clamp_x * z;
  // Beyond the clamp, moving sideways changes the mean but not the 2D covariance.
  const PerspectiveProjection<double> a = PerspectiveProject(camera, Vec3d(x1, 0.0, z), cov);
  const PerspectiveProjection<double> b = PerspectiveProject(camera, Vec3d(x2, 0.0, z), cov);
  EXPECT_LT((a.covariance2d - b.covariance2d).norm(), 1e-15);
  EXPECT_NEAR(b.mean2d[0] - a.mean2d[0], camera.fx * (x2 - x1) / z, 1e-9);
}

TEST(ProjectionStages, FusedForwardMatchesTheStages) {
  const View view = TestView();
  const ProjectionOptions options;
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(view, options);
  std::mt19937 rng(24);
  for (const Vec3d& p_cam : {Vec3d(0.1, -0.05, 1.5), Vec3d(-0.4, 0.3, 2.5),
                             Vec3d(2.0 * camera.clamp_x * 0.5, 0.0, 0.5)}) {
    VectorXd x = RandomGaussian(rng, view, p_cam);
    x.segment<3>(3) = Vec3d(-1.0, -1.5, -0.8);  // large enough to stay visible when clamped
    const GaussianParams<double> params = ParamsFrom(x, 3);
    ProjectedGaussian<double> fused;
    ASSERT_TRUE(ProjectGaussian(camera, options, 3, params, &fused));

    const Vec3d c = camera.rotation * params.position + camera.translation;
    const Mat3d covariance_cam = CovarianceToCamera(
        camera.rotation, QuatScaleToCovariance(params.rotation, params.log_scale));
    const PerspectiveProjection<double> staged = PerspectiveProject(camera, c, covariance_cam);
    Vec3d conic;
    ASSERT_TRUE(CovarianceToConic(Mat2d(staged.covariance2d + options.dilation * Mat2d::Identity()),
                                  &conic));
    EXPECT_LT((fused.mean2d - staged.mean2d).norm(), 1e-10);
    EXPECT_LT((fused.conic - conic).norm(), 1e-12 * conic.norm());
    const Vec3d rgb = ShColor(3, ViewDirection(params.position, camera.centre), params.color.data(),
                              params.sh_rest);
    EXPECT_LT((fused.rgb - rgb).norm(), 1e-12);
    EXPECT_NEAR(fused.depth, c.z(), 1e-12);
    EXPECT_NEAR(fused.opacity, 1.0 / (1.0 + std::exp(-x[10])), 1e-15);
  }
}

// ---------------------------------------------------------------------------------------

TEST(ProjectionVjp, MatchesFiniteDifferencesAtDegreeZeroAndThree) {
  const View view = TestView();
  const ProjectionOptions options;
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(view, options);
  std::mt19937 rng(21);
  for (int sh_degree : {0, 3}) {
    for (const Vec3d& p_cam :
         {Vec3d(0.1, -0.05, 1.5), Vec3d(-0.4, 0.3, 2.5), Vec3d(0.6, 0.4, 3.0)}) {
      CheckProjectionVjp(camera, options, sh_degree, RandomGaussian(rng, view, p_cam), rng);
    }
  }
}

TEST(ProjectionVjp, MatchesFiniteDifferencesOnAClampedRay) {
  const View view = TestView();
  const ProjectionOptions options;
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(view, options);
  std::mt19937 rng(22);
  // Beyond the clamp in x (about 0.15 W outside the image), large enough to reach into it.
  const double z = 2.0;
  const Vec3d p_cam(1.15 * camera.clamp_x * z, 0.1, z);
  VectorXd x = RandomGaussian(rng, view, p_cam);
  x.segment<3>(3) = Vec3d(-0.3, -0.4, -0.2);  // σ ≈ 0.7 m: radius ≫ 24 px
  ASSERT_GT(p_cam[0] / p_cam[2], camera.clamp_x);
  CheckProjectionVjp(camera, options, 3, x, rng);
}

TEST(ProjectionVjp, MatchesFiniteDifferencesWithEigenvalueExtent) {
  const View view = TestView();
  ProjectionOptions options;
  options.opacity_aware_extent = false;
  options.dilation = 0.1f;
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(view, options);
  std::mt19937 rng(23);
  CheckProjectionVjp(camera, options, 2, RandomGaussian(rng, view, Vec3d(0.2, 0.1, 1.8)), rng);
}

// ---------------------------------------------------------------------------------------
// The map-wide functions.

Gaussians RandomMap(int n, int sh_degree, const View& view, std::mt19937& rng) {
  Gaussians g = Gaussians::Zeros(n, sh_degree);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int rest = 3 * ShRestCoefficients(sh_degree);
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 + 3.0 * (uniform(rng) + 1.0);
    // Mostly inside the view, some outside.
    const Vec3d p_cam(0.7 * z * uniform(rng), 0.55 * z * uniform(rng), z);
    const VectorXd x = RandomGaussian(rng, view, p_cam);
    for (int k = 0; k < 3; ++k) {
      g.position[3 * i + k] = static_cast<float>(x[k]);
      g.log_scale[3 * i + k] = static_cast<float>(x[3 + k]);
      g.color[3 * i + k] = static_cast<float>(x[11 + k]);
    }
    for (int k = 0; k < 4; ++k) g.rotation[4 * i + k] = static_cast<float>(x[6 + k]);
    g.opacity_logit[i] = static_cast<float>(x[10]);
    for (int k = 0; k < rest; ++k) g.sh_rest[rest * i + k] = static_cast<float>(x[14 + k]);
  }
  return g;
}

VectorXd RowAsDouble(const Gaussians& g, int i) {
  VectorXd x = VectorXd::Zero(kNumParamValues);
  for (int k = 0; k < 3; ++k) {
    x[k] = g.position[3 * i + k];
    x[3 + k] = g.log_scale[3 * i + k];
    x[11 + k] = g.color[3 * i + k];
  }
  for (int k = 0; k < 4; ++k) x[6 + k] = g.rotation[4 * i + k];
  x[10] = g.opacity_logit[i];
  const int rest = 3 * ShRestCoefficients(g.sh_degree);
  for (int k = 0; k < rest; ++k) x[14 + k] = g.sh_rest[rest * i + k];
  return x;
}

TEST(ProjectionForward, AgreesWithTheDoubleKernel) {
  const View view = TestView();
  const ProjectionOptions options;
  std::mt19937 rng(31);
  const Gaussians g = RandomMap(300, 3, view, rng);
  ProjectedGaussians out;
  ProjectGaussians(g, view, options, &out);
  ASSERT_EQ(out.size(), 300);
  EXPECT_EQ(out.width, 160);
  EXPECT_EQ(out.height, 120);
  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(view, options);
  int visible = 0;
  for (int i = 0; i < g.size(); ++i) {
    const VectorXd x = RowAsDouble(g, i);
    ProjectedGaussian<double> p;
    const bool kept = ProjectGaussian(camera, options, 3, ParamsFrom(x, 3), &p);
    const bool culled = out.radius[2 * i] == 0 && out.radius[2 * i + 1] == 0;
    ASSERT_EQ(kept, !culled) << "row " << i;
    if (!kept) continue;
    ++visible;
    EXPECT_NEAR(out.mean2d[2 * i], p.mean2d[0], 1e-3);
    EXPECT_NEAR(out.mean2d[2 * i + 1], p.mean2d[1], 1e-3);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(out.conic[3 * i + k], p.conic[k], 1e-4 * std::abs(p.conic[0] + p.conic[2]));
      EXPECT_NEAR(out.rgb[3 * i + k], p.rgb[k], 1e-5);
    }
    EXPECT_NEAR(out.opacity[i], p.opacity, 1e-6);
    EXPECT_NEAR(out.depth[i], p.depth, 1e-5);
    EXPECT_NEAR(out.radius[2 * i], p.radius[0], 1);
    EXPECT_NEAR(out.radius[2 * i + 1], p.radius[1], 1);
  }
  EXPECT_GT(visible, 150);
  EXPECT_LT(visible, 300);  // some are outside the image
}

TEST(ProjectionForward, MeanMatchesPinholeProjection) {
  const View view = TestView();
  std::mt19937 rng(32);
  const Gaussians g = RandomMap(200, 0, view, rng);
  ProjectedGaussians out;
  ProjectGaussians(g, view, {}, &out);
  int checked = 0;
  for (int i = 0; i < g.size(); ++i) {
    if (out.radius[2 * i] == 0) continue;
    const Vec3d p_world(g.position[3 * i], g.position[3 * i + 1], g.position[3 * i + 2]);
    const Vec3d p_cam = view.cam_from_world * p_world;
    const Vec2d pixel = view.camera.Project(p_cam);
    EXPECT_NEAR(out.mean2d[2 * i], pixel.x(), 2e-3);
    EXPECT_NEAR(out.mean2d[2 * i + 1], pixel.y(), 2e-3);
    EXPECT_NEAR(out.depth[i], p_cam.z(), 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(ProjectionForward, AxisAlignedGaussianOnTheOpticalAxis) {
  View view = TestView();
  view.cam_from_world = SE3d();
  Gaussians g = Gaussians::Zeros(1, 0);
  const double s = 0.05, z = 2.0;
  const auto log_s = static_cast<float>(std::log(s));
  g.position = {0.0f, 0.0f, static_cast<float>(z)};
  g.log_scale = {log_s, log_s, log_s};
  g.rotation = {1.0f, 0.0f, 0.0f, 0.0f};
  g.opacity_logit = {0.0f};  // o = 0.5
  ProjectionOptions options;
  options.opacity_aware_extent = false;
  ProjectedGaussians out;
  ProjectGaussians(g, view, options, &out);
  const double a = std::pow(150.0 * s / z, 2) + 0.3;  // (fx σ / z)² + dilation
  const double c = std::pow(140.0 * s / z, 2) + 0.3;
  EXPECT_NEAR(out.mean2d[0], 79.3, 1e-5);
  EXPECT_NEAR(out.mean2d[1], 60.1, 1e-5);
  EXPECT_NEAR(out.conic[0], 1.0 / a, 1e-6);
  EXPECT_NEAR(out.conic[1], 0.0, 1e-7);
  EXPECT_NEAR(out.conic[2], 1.0 / c, 1e-6);
  EXPECT_FLOAT_EQ(out.opacity[0], 0.5f);
  EXPECT_FLOAT_EQ(out.rgb[0], 0.5f);
  EXPECT_EQ(out.radius[0], static_cast<int>(std::ceil(3.0 * std::sqrt(a))));
  EXPECT_EQ(out.radius[1], out.radius[0]);
}

TEST(ProjectionForward, CullsBehindNearFarOutsideLowOpacityAndDegenerate) {
  View view = TestView();
  view.cam_from_world = SE3d();
  ProjectionOptions options;
  options.far_plane = 50.0f;
  // Rows: visible, behind, too near, too far, outside the image, too transparent,
  // and (with no dilation, below) a covariance that underflows to det = 0.
  const std::vector<Vec3f> positions = {
      {0.0f, 0.0f, 2.0f},  {0.0f, 0.0f, -2.0f}, {0.0f, 0.0f, 0.005f}, {0.0f, 0.0f, 60.0f},
      {-3.0f, 0.0f, 2.0f}, {0.0f, 0.0f, 2.0f},  {0.1f, 0.1f, 2.0f}};
  const int n = static_cast<int>(positions.size());
  Gaussians g = Gaussians::Zeros(n, 1);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      g.position[3 * i + k] = positions[i][k];
      g.log_scale[3 * i + k] = std::log(0.02f);
      g.color[3 * i + k] = 0.5f;
    }
    g.rotation[4 * i] = 1.0f;
    g.opacity_logit[i] = 1.0f;
  }
  g.opacity_logit[5] = -7.0f;  // o ≈ 0.0009 < 1/255
  for (int k = 0; k < 3; ++k) g.log_scale[3 * 6 + k] = -60.0f;
  options.dilation = 0.0f;
  ProjectedGaussians out;
  ProjectGaussians(g, view, options, &out);
  EXPECT_GT(out.radius[0], 0);
  EXPECT_GT(out.radius[1], 0);
  for (int i = 1; i < n; ++i) {
    EXPECT_EQ(out.radius[2 * i], 0) << "row " << i;
    EXPECT_EQ(out.radius[2 * i + 1], 0) << "row " << i;
    EXPECT_EQ(out.opacity[i], 0.0f) << "row " << i;
    EXPECT_EQ(out.conic[3 * i], 0.0f) << "row " << i;
  }
  // The culled rows get no gradient, the visible one does.
  ProjectedGradients grads;
  grads.Resize(n);
  std::fill(grads.mean2d.begin(), grads.mean2d.end(), 1.0f);
  std::fill(grads.opacity.begin(), grads.opacity.end(), 1.0f);
  Gaussians param_grads = Gaussians::ZerosLike(g);
  ProjectGaussiansBackward(g, view, options, out, grads, &param_grads);
  EXPECT_NE(param_grads.position[0], 0.0f);
  EXPECT_NE(param_grads.opacity_logit[0], 0.0f);
  for (int i = 1; i < n; ++i) {
    EXPECT_EQ(param_grads.opacity_logit[i], 0.0f) << "row " << i;
    EXPECT_EQ(param_grads.position[3 * i], 0.0f) << "row " << i;
  }
}

TEST(ProjectionForward, OutsideImageCullingUsesTheExtent) {
  View view = TestView();
  view.cam_from_world = SE3d();
  Gaussians g = Gaussians::Zeros(2, 0);
  // Both centres left of the image; only the wide one reaches in.
  g.position = {-1.2f, 0.0f, 2.0f, -1.2f, 0.0f, 2.0f};
  g.log_scale = {std::log(0.02f), std::log(0.02f), std::log(0.02f),
                 std::log(0.4f),  std::log(0.4f),  std::log(0.4f)};
  g.rotation = {1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f};
  g.opacity_logit = {2.0f, 2.0f};
  ProjectedGaussians out;
  ProjectGaussians(g, view, {}, &out);
  ASSERT_LT(out.mean2d[2], 0.0f);
  EXPECT_EQ(out.radius[0], 0);
  EXPECT_GT(out.radius[2], 0);
  EXPECT_GE(out.mean2d[2] + static_cast<float>(out.radius[2]), 0.0f);
}

TEST(ProjectionForward, OpacityAwareRadiusIsTheSigmaBoxAndSmallerThanTheEigenvalueOne) {
  View view = TestView();
  view.cam_from_world = SE3d();
  Gaussians g = Gaussians::Zeros(2, 0);
  // Elongated along a diagonal of the image, so that λ_max ≫ Σ₂_xx, Σ₂_yy / 2; and faint.
  const float half_angle = 0.3927f;  // 45° about the optical axis
  for (int i = 0; i < 2; ++i) {
    g.position[3 * i + 2] = 2.0f;
    g.log_scale[3 * i] = std::log(0.2f);
    g.log_scale[3 * i + 1] = std::log(0.01f);
    g.log_scale[3 * i + 2] = std::log(0.01f);
    g.rotation[4 * i] = std::cos(half_angle);
    g.rotation[4 * i + 3] = std::sin(half_angle);
  }
  g.opacity_logit = {-2.944f, 3.0f};  // o ≈ 0.05 and 0.95
  ProjectionOptions aware;
  ProjectionOptions eigen;
  eigen.opacity_aware_extent = false;
  ProjectedGaussians a, e;
  ProjectGaussians(g, view, aware, &a);
  ProjectGaussians(g, view, eigen, &e);
  for (int i = 0; i < 2; ++i) {
    // Σ₂'s diagonal from the conic: a = C / det(conic), c = A / det(conic).
    const double A = a.conic[3 * i], B = a.conic[3 * i + 1], C = a.conic[3 * i + 2];
    const double det = A * C - B * B;
    const double o = a.opacity[i];
    const double k = std::min(3.33, std::sqrt(2.0 * std::log(255.0 * o)));
    EXPECT_EQ(a.radius[2 * i], static_cast<int>(std::ceil(k * std::sqrt(C / det))));
    EXPECT_EQ(a.radius[2 * i + 1], static_cast<int>(std::ceil(k * std::sqrt(A / det))));
    EXPECT_LT(a.radius[2 * i], e.radius[2 * i]) << "row " << i;
    EXPECT_LT(a.radius[2 * i + 1], e.radius[2 * i + 1]) << "row " << i;
    EXPECT_EQ(e.radius[2 * i], e.radius[2 * i + 1]);
  }
  // Fainter: a smaller box.
  EXPECT_LT(a.radius[0], a.radius[2]);
}

// The cheap cull bound never culls what the projection keeps: Gaussians of every size and
// anisotropy in and around the view (behind it, beyond the ray clamp, grazing the image
// border), in both extent modes.
TEST(ProjectionForward, CulledForSureOnlyForCulledGaussians) {
  const View view = TestView();
  std::mt19937 rng(37);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (const bool aware : {true, false}) {
    ProjectionOptions options;
    options.opacity_aware_extent = aware;
    const ProjectionCamera<double> camera = MakeProjectionCamera<double>(view, options);
    int culled_for_sure = 0, kept = 0, kept_outside_image = 0;
    for (int i = 0; i < 20000; ++i) {
      const double z = i % 10 == 0 ? 0.5 * uniform(rng) : 0.3 + 4.0 * std::abs(uniform(rng));
      const Vec3d p_cam(1.6 * z * uniform(rng), 1.4 * z * uniform(rng), z);
      VectorXd x = RandomGaussian(rng, view, p_cam);
      const double big = std::log(0.002) + 6.0 * std::abs(uniform(rng));  // 2 mm .. 0.8 m
      x[3] = big;
      x[4] = big - 4.0 * std::abs(uniform(rng));  // up to e⁴ : 1 anisotropy
      x[5] = big - 4.0 * std::abs(uniform(rng));
      x[10] = 6.0 * uniform(rng);  // opacity 0.0025 .. 0.9975
      const GaussianParams<double> params = ParamsFrom(x, 0);
      ProjectedGaussian<double> out;
      const bool visible = ProjectGaussian(camera, options, 0, params, &out);
      const bool sure = CulledForSure(camera, options, params.position, params.log_scale);
      ASSERT_FALSE(visible && sure) << "row " << i << " kept but culled for sure";
      culled_for_sure += sure;
      kept += visible;
      kept_outside_image += visible && (out.mean2d[0] < 0 || out.mean2d[0] > 159 ||
                                        out.mean2d[1] < 0 || out.mean2d[1] > 119);
    }
    // The bound culls a good share, and grazing Gaussians (centre outside, box inside) occur.
    EXPECT_GT(culled_for_sure, 5000) << "aware " << aware;
    EXPECT_GT(kept, 3000) << "aware " << aware;
    EXPECT_GT(kept_outside_image, 300) << "aware " << aware;
  }
}

TEST(ProjectionForward, DegreeZeroMatchesDegreeThreeWithZeroBands) {
  const View view = TestView();
  std::mt19937 rng(33);
  Gaussians g3 = RandomMap(100, 3, view, rng);
  std::fill(g3.sh_rest.begin(), g3.sh_rest.end(), 0.0f);
  Gaussians g0 = g3;
  g0.sh_degree = 0;
  g0.sh_rest.clear();
  ProjectedGaussians p0, p3;
  ProjectGaussians(g0, view, {}, &p0);
  ProjectGaussians(g3, view, {}, &p3);
  EXPECT_EQ(p0.rgb, p3.rgb);
  EXPECT_EQ(p0.conic, p3.conic);
  EXPECT_EQ(p0.radius, p3.radius);
}

ProjectedGradients RandomGradients(int n, std::mt19937& rng) {
  ProjectedGradients grads;
  grads.Resize(n);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  for (auto* v : {&grads.mean2d, &grads.opacity, &grads.rgb, &grads.depth}) {
    for (float& x : *v) x = uniform(rng);
  }
  for (float& x : grads.conic) x = 30.0f * uniform(rng);
  return grads;
}

// ProjectGaussiansBackward on map g against the double kernel row by row, and adding onto
// what the gradients already hold. Returns the number of rows that were not culled. With
// conic_only, the gradients reach only the conic, so that the position's gradient is the
// part that flows through the EWA Jacobian (otherwise swamped by the mean's).
int ExpectBackwardAgreesWithTheDoubleKernel(const Gaussians& g, std::mt19937& rng,
                                            bool conic_only = false) {
  const View view = TestView();
  const ProjectionOptions options;
  const int n = g.size();
  const int degree = g.sh_degree;
  ProjectedGaussians projected;
  ProjectGaussians(g, view, options, &projected);
  ProjectedGradients grads = RandomGradients(n, rng);
  if (conic_only) {
    for (auto* v : {&grads.mean2d, &grads.opacity, &grads.rgb, &grads.depth}) {
      std::fill(v->begin(), v->end(), 0.0f);
    }
  }
  Gaussians once = Gaussians::ZerosLike(g);
  ProjectGaussiansBackward(g, view, options, projected, grads, &once);
  Gaussians twice = once;
  ProjectGaussiansBackward(g, view, options, projected, grads, &twice);

  const ProjectionCamera<double> camera = MakeProjectionCamera<double>(view, options);
  int visible = 0;
  for (int i = 0; i < n; ++i) {
    const bool culled = projected.radius[2 * i] == 0 && projected.radius[2 * i + 1] == 0;
    VectorXd expected = VectorXd::Zero(kNumParamValues);
    if (!culled) {
      ++visible;
      const VectorXd x = RowAsDouble(g, i);
      ProjectedGaussianGrad<double> grad;
      grad.mean2d = {grads.mean2d[2 * i], grads.mean2d[2 * i + 1]};
      grad.conic = {grads.conic[3 * i], grads.conic[3 * i + 1], grads.conic[3 * i + 2]};
      grad.opacity = grads.opacity[i];
      grad.rgb = {grads.rgb[3 * i], grads.rgb[3 * i + 1], grads.rgb[3 * i + 2]};
      grad.depth = grads.depth[i];
      GaussianParamsGrad<double> v;
      ProjectGaussianVjp(camera, options, degree, ParamsFrom(x, degree), grad, &v);
      expected = PackGrad(v, degree);
    }
    const VectorXd actual = RowAsDouble(once, i);
    const VectorXd doubled = RowAsDouble(twice, i);
    // Per parameter group, relative to the group's magnitude (float against double).
    const int offsets[] = {0, 3, 6, 10, 11, 14, kNumParamValues};
    for (int p = 0; p < 6; ++p) {
      const int begin = offsets[p], size = offsets[p + 1] - offsets[p];
      const double scale = std::max(1e-6, expected.segment(begin, size).cwiseAbs().maxCoeff());
      EXPECT_LT((actual.segment(begin, size) - expected.segment(begin, size)).cwiseAbs().maxCoeff(),
                2e-3 * scale)
          << "row " << i << ", group " << p << ", degree " << degree;
      EXPECT_LT((doubled.segment(begin, size) - 2.0 * actual.segment(begin, size)).norm(),
                1e-6 * scale)
          << "row " << i << ", group " << p << ", degree " << degree;
    }
  }
  return visible;
}

TEST(ProjectionBackward, AgreesWithTheDoubleKernelAndAccumulates) {
  std::mt19937 rng(34);
  const Gaussians g = RandomMap(300, 3, TestView(), rng);
  EXPECT_GT(ExpectBackwardAgreesWithTheDoubleKernel(g, rng), 200);
}

// Degree 0 takes the SIMD path (16 rows at a time): a row count that leaves a partial last
// block, and rows at its branches: rays beyond the clamp whose extent still reaches the
// image, a zero quaternion, colours at the clamp, culled rows between visible ones.
TEST(ProjectionBackward, SimdPathAgreesWithTheDoubleKernelAtItsBranches) {
  const View view = TestView();
  std::mt19937 rng(36);
  Gaussians g = RandomMap(301, 0, view, rng);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const auto set_row = [&](int i, const Vec3d& p_cam, float log_scale) {
    const Vec3d p = WorldPoint(view, p_cam);
    for (int k = 0; k < 3; ++k) {
      g.position[3 * i + k] = static_cast<float>(p[k]);
      g.log_scale[3 * i + k] = log_scale + 0.3f * static_cast<float>(uniform(rng));
    }
  };
  // clamp_x = 1.3 · 160 / (2 · 150) ≈ 0.69, clamp_y = 1.3 · 120 / (2 · 140) ≈ 0.56.
  for (int i = 0; i < 24; ++i) {
    const double z = 2.0 + uniform(rng);
    const double sx = (i % 2 == 0 ? 1.0 : -1.0) * (0.75 + 0.1 * std::abs(uniform(rng)));
    const double sy = (i % 4 < 2 ? 0.2 : 0.62) * (i % 3 == 0 ? -1.0 : 1.0);
    set_row(10 * i + 3, Vec3d(sx * z, sy * z, z), std::log(0.3f));
  }
  for (int k = 0; k < 4; ++k) g.rotation[4 * 7 + k] = 0.0f;                // zero quaternion
  for (int k = 0; k < 3; ++k) g.color[3 * 8 + k] = k == 1 ? -2.0f : 0.3f;  // green clamped
  set_row(9, Vec3d(0.0, 0.0, -1.0), std::log(0.05f));                      // behind: culled
  ProjectedGaussians projected;
  ProjectGaussians(g, view, {}, &projected);
  int clamped_visible = 0;
  for (int i = 0; i < 24; ++i) clamped_visible += projected.radius[2 * (10 * i + 3)] > 0;
  EXPECT_GT(clamped_visible, 8) << "too few clamped rays reach the image";
  ASSERT_GT(projected.radius[2 * 7], 0);
  ASSERT_GT(projected.radius[2 * 8], 0);
  ASSERT_EQ(projected.radius[2 * 9], 0);
  EXPECT_GT(ExpectBackwardAgreesWithTheDoubleKernel(g, rng), 200);
  EXPECT_GT(ExpectBackwardAgreesWithTheDoubleKernel(g, rng, /*conic_only=*/true), 200);
}

TEST(ProjectionThreads, PoolGivesIdenticalResults) {
  const View view = TestView();
  const ProjectionOptions options;
  std::mt19937 rng(35);
  const int n = 20000;
  for (const int degree : {0, 1}) {
    const Gaussians g = RandomMap(n, degree, view, rng);
    ThreadPool pool(2);
    ProjectedGaussians serial, parallel;
    ProjectGaussians(g, view, options, &serial);
    ProjectGaussians(g, view, options, &parallel, &pool);
    EXPECT_EQ(serial.mean2d, parallel.mean2d);
    EXPECT_EQ(serial.conic, parallel.conic);
    EXPECT_EQ(serial.rgb, parallel.rgb);
    EXPECT_EQ(serial.radius, parallel.radius);
    const ProjectedGradients grads = RandomGradients(n, rng);
    Gaussians a = Gaussians::ZerosLike(g);
    Gaussians b = Gaussians::ZerosLike(g);
    ProjectGaussiansBackward(g, view, options, serial, grads, &a);
    ProjectGaussiansBackward(g, view, options, serial, grads, &b, &pool);
    for (int p = 0; p < kNumParams; ++p) {
      EXPECT_EQ(a.Data(static_cast<Param>(p)), b.Data(static_cast<Param>(p)))
          << "param " << p << ", degree " << degree;
    }
  }
}

}  // namespace
}  // namespace mgso::splat
