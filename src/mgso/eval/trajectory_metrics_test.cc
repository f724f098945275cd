#include "mgso/eval/trajectory_metrics.h"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/SVD>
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

// ---------------------------------------------------------------------------------------------
// An independent, plain double-precision implementation of the formulas (docs/eval.md), for
// comparison: Umeyama's closed form written out, 4×4 matrices for the relative poses.

struct ReferenceSim3 {
  double s = 1.0;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// Umeyama 1991, eqs. 34–42: target ≈ s R source + t.
ReferenceSim3 PlainUmeyama(const std::vector<Eigen::Vector3d>& source,
                           const std::vector<Eigen::Vector3d>& target, bool with_scale) {
  const double n = static_cast<double>(source.size());
  Eigen::Vector3d mu_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d mu_q = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    mu_p += source[i] / n;
    mu_q += target[i] / n;
  }
  double sigma_p = 0.0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    sigma_p += (source[i] - mu_p).squaredNorm() / n;
    cov += (target[i] - mu_q) * (source[i] - mu_p).transpose() / n;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2, 2) = -1;
  ReferenceSim3 out;
  out.r = svd.matrixU() * s * svd.matrixV().transpose();
  out.s = with_scale ? (svd.singularValues().asDiagonal() * s).trace() / sigma_p : 1.0;
  out.t = mu_q - out.s * out.r * mu_p;
  return out;
}

struct PlainStats {
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};

PlainStats PlainStatistics(std::vector<double> e) {
  PlainStats s;
  const double n = static_cast<double>(e.size());
  for (double v : e) {
    s.rmse += v * v / n;
    s.mean += v / n;
  }
  s.rmse = std::sqrt(s.rmse);
  for (double v : e) s.std += (v - s.mean) * (v - s.mean) / n;
  s.std = std::sqrt(s.std);
  std::sort(e.begin(), e.end());
  s.min = e.front();
  s.max = e.back();
  s.median = e.size() % 2 ? e[e.size() / 2] : 0.5 * (e[e.size() / 2 - 1] + e[e.size() / 2]);
  return s;
}

void ExpectStatsNear(const ErrorStatistics& a, const PlainStats& b, double tolerance) {
  EXPECT_NEAR(a.rmse, b.rmse, tolerance);
  EXPECT_NEAR(a.mean, b.mean, tolerance);
  EXPECT_NEAR(a.median, b.median, tolerance);
  EXPECT_NEAR(a.std, b.std, tolerance);
  EXPECT_NEAR(a.min, b.min, tolerance);
  EXPECT_NEAR(a.max, b.max, tolerance);
}

Eigen::Matrix4d PoseMatrix(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() = t;
  return m;
}

// E = (Q_i⁻¹ Q_j)⁻¹ (P'_i⁻¹ P'_j) with P' = [R_S R_P | s R_S t_P + t_S].
void PlainRpe(const std::vector<PosePair>& pairs, const ReferenceSim3& align,
              const std::vector<std::pair<int, int>>& ids, std::vector<double>* translation,
              std::vector<double>* rotation_deg) {
  auto aligned = [&](const SE3d& p) {
    return PoseMatrix(align.r * p.rotation_matrix(), align.s * align.r * p.translation() + align.t);
  };
  for (const auto& [i, j] : ids) {
    const Eigen::Matrix4d q_rel =
        pairs[i].reference.matrix().inverse() * pairs[j].reference.matrix();
    const Eigen::Matrix4d p_rel =
        aligned(pairs[i].estimated).inverse() * aligned(pairs[j].estimated);
    const Eigen::Matrix4d e = q_rel.inverse() * p_rel;
    translation->push_back(e.topRightCorner<3, 1>().norm());
    const double c = std::clamp((e.topLeftCorner<3, 3>().trace() - 1.0) / 2.0, -1.0, 1.0);
    rotation_deg->push_back(std::acos(c) * 180.0 / std::numbers::pi);
  }
}

// ---------------------------------------------------------------------------------------------

// A wavy, non-planar path with rotations: ground truth for the ATE/RPE tests.
std::vector<io::TimedPose> Wave(int n) {
  std::vector<io::TimedPose> poses;
  for (int i = 0; i < n; ++i) {
    const double a = 0.05 * i;
    io::TimedPose p;
    p.timestamp = 100.0 + i / 30.0;
    p.world_from_cam = SE3d(SO3d::Exp(Vec3d(0.3 * std::sin(a), a, 0.1 * std::cos(2 * a))),
                            Vec3d(2.0 * std::cos(a), 0.4 * std::sin(3 * a), 1.5 * std::sin(a)));
    poses.push_back(p);
  }
  return poses;
}

// Noise with no component along the 7 directions a Sim3 can absorb at the identity
// (translation, rotation ω × (q − μ), scale q − μ): the least-squares alignment of q to
// q + n is then exactly the identity (Umeyama's cross-covariance is symmetric, its trace
// unchanged), and the ATE is exactly the noise's RMSE. (Noise on the source side would not
// do: it biases the scale by −Σ|n|² / Σ|p − μ|², errors-in-variables.)
std::vector<Vec3d> NoiseOrthogonalToSim3(const std::vector<Vec3d>& q, double sigma,
                                         std::uint32_t seed) {
  const int n = static_cast<int>(q.size());
  Vec3d mu = Vec3d::Zero();
  for (const Vec3d& p : q) mu += p / n;
  Eigen::MatrixXd basis(3 * n, 7);
  for (int i = 0; i < n; ++i) {
    const Vec3d d = q[i] - mu;
    basis.block<3, 3>(3 * i, 0) = Eigen::Matrix3d::Identity();
    basis.block<3, 3>(3 * i, 3) = -Hat(d);  // ω × d = −[d]× ω
    basis.block<3, 1>(3 * i, 6) = d;
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, sigma);
  Eigen::VectorXd v(3 * n);
  for (int k = 0; k < 3 * n; ++k) v[k] = normal(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(basis);
  const Eigen::MatrixXd q_basis = qr.householderQ() * Eigen::MatrixXd::Identity(3 * n, 7);
  v -= q_basis * (q_basis.transpose() * v);
  std::vector<Vec3d> noise(n);
  for (int i = 0; i < n; ++i) noise[i] = v.segment<3>(3 * i);
  return noise;
}

struct NoisyEstimate {
  std::vector<PosePair> pairs;
  Sim3d reference_from_estimate;  // the truth the alignment must find
  double noise_rmse = 0.0;
  std::vector<Vec3d> noise;
};

// The estimate is S⁻¹ · ground truth (with rotation noise); the reference positions carry the
// position noise n, orthogonal to what a Sim3 absorbs: reference ≈ S · estimate exactly in
// the least-squares sense and e_i = |n_i|.
NoisyEstimate MakeNoisyEstimate(const std::vector<io::TimedPose>& truth, const Sim3d& s,
                                double sigma, double rotation_sigma) {
  NoisyEstimate out;
  out.reference_from_estimate = s;
  std::vector<Vec3d> positions;
  for (const io::TimedPose& p : truth) positions.push_back(p.world_from_cam.translation());
  out.noise = NoiseOrthogonalToSim3(positions, sigma, 11);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, rotation_sigma);
  const Sim3d inverse = s.Inverse();
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    sum_sq += out.noise[i].squaredNorm();
    const SO3d noisy_rotation = truth[i].world_from_cam.rotation() *
                                SO3d::Exp(Vec3d(normal(rng), normal(rng), normal(rng)));
    PosePair pair;
    pair.timestamp = truth[i].timestamp;
    pair.reference = SE3d(truth[i].world_from_cam.rotation(), positions[i] + out.noise[i]);
    pair.estimated = SE3d(inverse.rotation() * noisy_rotation, inverse * positions[i]);
    out.pairs.push_back(pair);
  }
  out.noise_rmse = std::sqrt(sum_sq / static_cast<double>(truth.size()));
  return out;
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

// The estimate is the ground truth seen through a random similarity, plus noise the
// alignment cannot absorb: Sim3 ATE gives back the similarity and exactly the noise's RMSE,
// and every statistic equals the plain implementation's to 1e-9.
TEST(ComputeAte, RecoversRandomSim3AndExactNoiseRmse) {
  const std::vector<io::TimedPose> truth = Wave(300);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 4; ++trial) {
    const Sim3d s(std::exp(2.0 * u(rng)), SO3d::Exp(Vec3d(3 * u(rng), 3 * u(rng), 3 * u(rng))),
                  Vec3d(10 * u(rng), 10 * u(rng), 10 * u(rng)));
    const NoisyEstimate estimate = MakeNoisyEstimate(truth, s, 0.003, 0.002);
    const std::optional<AteResult> ate = ComputeAte(estimate.pairs, AlignmentType::kSim3);
    ASSERT_TRUE(ate.has_value());
    EXPECT_EQ(ate->num_poses, 300);
    EXPECT_NEAR(ate->alignment.scale(), s.scale(), 1e-9 * s.scale());
    EXPECT_LT((ate->alignment.rotation_matrix() - s.rotation_matrix()).norm(), 1e-9);
    EXPECT_LT((ate->alignment.translation() - s.translation()).norm(), 1e-9);
    EXPECT_NEAR(ate->rmse, estimate.noise_rmse, 1e-9);
    // Each error is |n_i|.
    for (std::size_t i = 0; i < estimate.noise.size(); ++i) {
      ASSERT_NEAR(ate->errors[i], estimate.noise[i].norm(), 1e-9);
    }

    // The plain implementation of the same formulas.
    std::vector<Eigen::Vector3d> p;
    std::vector<Eigen::Vector3d> q;
    for (const PosePair& pair : estimate.pairs) {
      p.push_back(pair.estimated.translation());
      q.push_back(pair.reference.translation());
    }
    const ReferenceSim3 plain = PlainUmeyama(p, q, true);
    std::vector<double> errors;
    for (std::size_t i = 0; i < p.size(); ++i) {
      errors.push_back((plain.s * plain.r * p[i] + plain.t - q[i]).norm());
    }
    const PlainStats stats = PlainStatistics(errors);
    EXPECT_NEAR(ate->alignment.scale(), plain.s, 1e-9 * plain.s);
    EXPECT_NEAR(ate->rmse, stats.rmse, 1e-9);
    EXPECT_NEAR(ate->mean, stats.mean, 1e-9);
    EXPECT_NEAR(ate->median, stats.median, 1e-9);
    EXPECT_NEAR(ate->std, stats.std, 1e-9);
    EXPECT_NEAR(ate->min, stats.min, 1e-9);
    EXPECT_NEAR(ate->max, stats.max, 1e-9);
  }
}

TEST(ComputeAte, Se3AndNoneMatchThePlainImplementation) {
  const std::vector<io::TimedPose> truth = Wave(120);
  const Sim3d s(1.0, SO3d::Exp(Vec3d(0.3, -1.2, 0.4)), Vec3d(1.0, 2.0, -3.0));
  const NoisyEstimate estimate = MakeNoisyEstimate(truth, s, 0.01, 0.0);
  std::vector<Eigen::Vector3d> p;
  std::vector<Eigen::Vector3d> q;
  for (const PosePair& pair : estimate.pairs) {
    p.push_back(pair.estimated.translation());
    q.push_back(pair.reference.translation());
  }
  const std::optional<AteResult> se3 = ComputeAte(estimate.pairs, AlignmentType::kSE3);
  ASSERT_TRUE(se3.has_value());
  const ReferenceSim3 plain = PlainUmeyama(p, q, false);
  std::vector<double> errors;
  for (std::size_t i = 0; i < p.size(); ++i)
    errors.push_back((plain.r * p[i] + plain.t - q[i]).norm());
  EXPECT_DOUBLE_EQ(se3->alignment.scale(), 1.0);
  EXPECT_NEAR(se3->rmse, PlainStatistics(errors).rmse, 1e-9);
  EXPECT_NEAR(se3->rmse, estimate.noise_rmse, 1e-9);  // scale 1: SE3 finds the truth too

  const std::optional<AteResult> none = ComputeAte(estimate.pairs, AlignmentType::kNone);
  ASSERT_TRUE(none.has_value());
  errors.clear();
  for (std::size_t i = 0; i < p.size(); ++i) errors.push_back((p[i] - q[i]).norm());
  EXPECT_NEAR(none->rmse, PlainStatistics(errors).rmse, 1e-9);
  EXPECT_GT(none->rmse, 100 * estimate.noise_rmse);
}

TEST(ComputeAte, NeedsThreePoses) {
  std::vector<PosePair> pairs(2);
  EXPECT_FALSE(ComputeAte(pairs, AlignmentType::kSim3).has_value());
}

TEST(ComputeAte, CollinearPositionsHaveNoSim3) {
  std::vector<PosePair> pairs(10);
  for (int i = 0; i < 10; ++i) {
    pairs[i].estimated = SE3d(SO3d(), Vec3d(i, 0, 0));
    pairs[i].reference = SE3d(SO3d(), Vec3d(2 * i, 0, 0));
  }
  EXPECT_FALSE(ComputeAte(pairs, AlignmentType::kSim3).has_value());
  EXPECT_TRUE(ComputeAte(pairs, AlignmentType::kNone).has_value());
}

TEST(ComputeErrorStatistics, NumpyDefinitions) {
  const ErrorStatistics s = ComputeErrorStatistics({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std (numpy.std, ddof = 0)
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(ComputeErrorStatistics({5.0, 1.0, 3.0}).median, 3.0);
  EXPECT_EQ(ComputeErrorStatistics({}).count, 0);
}

TEST(PathLength, SumsSegments) {
  EXPECT_DOUBLE_EQ(PathLength({Vec3d(0, 0, 0), Vec3d(3, 4, 0), Vec3d(3, 4, 2)}), 7.0);
  EXPECT_DOUBLE_EQ(PathLength({}), 0.0);
}

TEST(RpePairIndices, FramesAndSeconds) {
  std::vector<PosePair> pairs(10);
  for (int i = 0; i < 10; ++i) pairs[i].timestamp = 0.1 * i;
  pairs[6].timestamp = 0.64;  // a late frame

  using Ids = std::vector<std::pair<int, int>>;
  // evo's consecutive pairs: ids 0, 3, 6, 9.
  EXPECT_EQ(RpePairIndices(pairs, {3.0, DeltaUnit::kFrames, false}), (Ids{{0, 3}, {3, 6}, {6, 9}}));
  EXPECT_EQ(RpePairIndices(pairs, {8.0, DeltaUnit::kFrames, true}), (Ids{{0, 8}, {1, 9}}));
  // Seconds (tolerance 10 % of 0.3 = 0.03): 0 → 0.3 is frame 3; 3 → 0.6 has none (0.64 is
  // 0.04 away), so the chain restarts at 4: 4 → 0.7 is frame 7; 7 → 1.0 has none.
  EXPECT_EQ(RpePairIndices(pairs, {0.3, DeltaUnit::kSeconds, false}), (Ids{{0, 3}, {4, 7}}));
  // All pairs, 0.2 s (tolerance 0.02): 4 → 0.6 and 6 → 0.84 have no partner.
  const Ids all = RpePairIndices(pairs, {0.2, DeltaUnit::kSeconds, true});
  EXPECT_EQ(all, (Ids{{0, 2}, {1, 3}, {2, 4}, {3, 5}, {5, 7}, {7, 9}}));
}

// RPE after the Sim3 alignment: position noise n gives translation errors |R_j⁻¹(n_i − n_j)|
// = |n_j − n_i| without rotation noise; with rotation noise, every error equals the
// plain 4×4-matrix implementation to 1e-9.
TEST(ComputeRpe, MatchesKnownNoiseAndThePlainImplementation) {
  const std::vector<io::TimedPose> truth = Wave(200);
  const Sim3d s(0.25, SO3d::Exp(Vec3d(-0.7, 2.0, 0.3)), Vec3d(-4.0, 1.0, 0.5));
  {
    const NoisyEstimate estimate = MakeNoisyEstimate(truth, s, 0.004, 0.0);
    const std::optional<RpeResult> rpe =
        ComputeRpe(estimate.pairs, s, {1.0, DeltaUnit::kFrames, true});
    ASSERT_TRUE(rpe.has_value());
    ASSERT_EQ(rpe->translation.count, 199);
    for (int i = 0; i < 199; ++i) {
      ASSERT_NEAR(rpe->translation_errors[i], (estimate.noise[i + 1] - estimate.noise[i]).norm(),
                  1e-9);
      ASSERT_NEAR(rpe->rotation_errors_deg[i], 0.0, 1e-6);
    }
  }
  const NoisyEstimate estimate = MakeNoisyEstimate(truth, s, 0.004, 0.01);
  const std::optional<AteResult> ate = ComputeAte(estimate.pairs, AlignmentType::kSim3);
  ASSERT_TRUE(ate.has_value());
  for (const RpeOptions& options :
       {RpeOptions{1.0, DeltaUnit::kFrames, false}, RpeOptions{10.0, DeltaUnit::kFrames, true},
        RpeOptions{1.0, DeltaUnit::kSeconds, false}, RpeOptions{0.5, DeltaUnit::kSeconds, true}}) {
    const std::optional<RpeResult> rpe = ComputeRpe(estimate.pairs, ate->alignment, options);
    ASSERT_TRUE(rpe.has_value());
    ReferenceSim3 align;
    align.s = ate->alignment.scale();
    align.r = ate->alignment.rotation_matrix();
    align.t = ate->alignment.translation();
    std::vector<double> translation;
    std::vector<double> rotation;
    PlainRpe(estimate.pairs, align, RpePairIndices(estimate.pairs, options), &translation,
             &rotation);
    ASSERT_EQ(rpe->translation_errors.size(), translation.size());
    for (std::size_t k = 0; k < translation.size(); ++k) {
      ASSERT_NEAR(rpe->translation_errors[k], translation[k], 1e-9);
      ASSERT_NEAR(rpe->rotation_errors_deg[k], rotation[k], 1e-9);
    }
    ExpectStatsNear(rpe->translation, PlainStatistics(translation), 1e-9);
    ExpectStatsNear(rpe->rotation_deg, PlainStatistics(rotation), 1e-9);
    // Rotation noise of 0.01 rad per axis on each pose: relative errors near
    // √2·√3·0.57° ≈ 1.4° (RMSE).
    EXPECT_GT(rpe->rotation_deg.rmse, 0.8);
    EXPECT_LT(rpe->rotation_deg.rmse, 2.0);
  }
  // A delta longer than the trajectory has no pairs.
  EXPECT_FALSE(ComputeRpe(estimate.pairs, ate->alignment, {500.0, DeltaUnit::kFrames, false}));
}

}  // namespace
}  // namespace mgso::eval
