#include "mgso/odometry/front_end/initializer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Cholesky>
#include <nanoflann.hpp>

#include "mgso/image/bilinear.h"
#include "mgso/odometry/pattern_lanes.h"
#include "mgso/odometry/pixel_jacobian.h"
#include "mgso/util/error.h"
#include "mgso/util/options.h"
#include "mgso/util/order_statistic.h"
#include "mgso/util/random.h"

namespace mgso::odometry {
namespace {

// nanoflann's view of a level's pixel positions.
struct PixelCloud {
  const std::vector<float>* x;
  const std::vector<float>* y;
  std::size_t kdtree_get_point_count() const { return x->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return dim == 0 ? (*x)[i] : (*y)[i]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using PixelTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PixelCloud>, PixelCloud,
                                        2, std::uint32_t>;

// gridMaxSelection: per cell×cell cell, among pixels with |∇I| > threshold, the pixels
// maximising |∂x|, |∂y|, |∂x − ∂y| and |∂x + ∂y| (up to 4 per cell, so that edges of every
// orientation are represented). Returns the number of marked pixels.
int GridMaxSelection(const ImageGradF& image, int cell, float threshold, int border,
                     std::vector<std::uint8_t>* mask) {
  const int w = image.width();
  const int h = image.height();
  mask->assign(static_cast<std::size_t>(w) * h, 0);
  const float threshold2 = threshold * threshold;
  int count = 0;
  for (int y0 = border; y0 < h - border; y0 += cell) {
    for (int x0 = border; x0 < w - border; x0 += cell) {
      std::array<float, 4> best = {0, 0, 0, 0};
      std::array<int, 4> best_index = {-1, -1, -1, -1};
      for (int y = y0; y < std::min(y0 + cell, h - border); ++y) {
        for (int x = x0; x < std::min(x0 + cell, w - border); ++x) {
          const float gx = image(x, y, 1);
          const float gy = image(x, y, 2);
          if (gx * gx + gy * gy <= threshold2) continue;
          const std::array<float, 4> score = {std::abs(gx), std::abs(gy), std::abs(gx - gy),
                                              std::abs(gx + gy)};
          for (int k = 0; k < 4; ++k) {
            if (score[k] > best[k]) {
              best[k] = score[k];
              best_index[k] = image.Index(x, y);
            }
          }
        }
      }
      for (const int index : best_index) {
        if (index >= 0 && (*mask)[index] == 0) {
          (*mask)[index] = 1;
          ++count;
        }
      }
    }
  }
  return count;
}

// One point's 8 pattern pixels, one per lane (pattern_lanes.h).
using PatternVec = lanes::F8;
using lanes::AllLanes;
using lanes::LaneMax;
using lanes::LaneSum;

// One chunk's share of a Linearization (upper triangle of the normal equations).
struct PartialLinearization {
  Eigen::Matrix<double, 7, 7> normal = Eigen::Matrix<double, 7, 7>::Zero();
  double photometric = 0;
  double good_energy = 0;
  double alpha_sum = 0;
  int num_good = 0;
};
constexpr int kLinearizeChunks = 8;
// A point whose pattern does not move with its depth may step without limit (DSO's 1e10).
constexpr float kUnlimitedStep = 1e10f;

}  // namespace

void InitializerOptions::Validate() const {
  Require(point_density > 0 && point_density <= 1, "odometry.initializer.point_density",
          "must be in (0, 1]");
  Require(threshold_factor > 0, "odometry.initializer.threshold_factor", "must be positive");
  for (double d : coarse_densities) {
    Require(d > 0, "odometry.initializer.coarse_densities", "must be positive");
  }
  Require(coarse_gradient_threshold >= 0, "odometry.initializer.coarse_gradient_threshold",
          "must be non-negative");
  Require(coarse_initial_cell >= 1, "odometry.initializer.coarse_initial_cell",
          "must be at least 1");
  Require(max_levels >= 1 && max_levels <= static_cast<int>(coarse_densities.size()) + 1,
          "odometry.initializer.max_levels", "must be in [1, 1 + size of coarse_densities]");
  Require(neighbours >= 1 && neighbours <= kMaxOrderStatisticValues,
          "odometry.initializer.neighbours", "must be in [1, 16]");
  Require(!iterations.empty(), "odometry.initializer.iterations", "needs at least one level");
  for (int n : iterations)
    Require(n >= 0, "odometry.initializer.iterations", "must be non-negative");
  Require(!iterations_before_snap.empty(), "odometry.initializer.iterations_before_snap",
          "needs at least one level");
  for (int n : iterations_before_snap) {
    Require(n >= 0, "odometry.initializer.iterations_before_snap", "must be non-negative");
  }
  Require(initial_lambda > 0, "odometry.initializer.initial_lambda", "must be positive");
  Require(min_lambda > 0 && min_lambda <= max_lambda, "odometry.initializer.min_lambda",
          "must be positive and at most max_lambda");
  Require(convergence >= 0, "odometry.initializer.convergence", "must be non-negative");
  Require(min_relative_decrease >= 0, "odometry.initializer.min_relative_decrease",
          "must be non-negative");
  Require(max_rejections >= 1, "odometry.initializer.max_rejections", "must be at least 1");
  Require(min_idepth > 0 && min_idepth < max_idepth, "odometry.initializer.min_idepth",
          "must be positive and below max_idepth");
  Require(max_pixel_step > 0, "odometry.initializer.max_pixel_step", "must be positive");
  Require(huber > 0, "odometry.initializer.huber", "must be positive");
  Require(outlier_energy > 0, "odometry.initializer.outlier_energy", "must be positive");
  Require(alpha_weight >= 0, "odometry.initializer.alpha_weight", "must be non-negative");
  Require(alpha_snap > 0, "odometry.initializer.alpha_snap", "must be positive");
  Require(regularization_weight >= 0 && regularization_weight <= 1,
          "odometry.initializer.regularization_weight", "must be in [0, 1]");
  Require(coupling_weight >= 0, "odometry.initializer.coupling_weight", "must be non-negative");
  Require(frames_after_snap >= 0, "odometry.initializer.frames_after_snap", "must be non-negative");
  Require(min_points >= 1, "odometry.initializer.min_points", "must be at least 1");
  Require(max_rmse > 0, "odometry.initializer.max_rmse", "must be positive");
  Require(min_good_fraction >= 0 && min_good_fraction <= 1,
          "odometry.initializer.min_good_fraction", "must be in [0, 1]");
  Require(max_frames_without_snap >= 0, "odometry.initializer.max_frames_without_snap",
          "must be non-negative");
  Require(num_threads >= 0 && num_threads <= kMaxThreads, "odometry.initializer.num_threads",
          "must be in [0, " + std::to_string(kMaxThreads) + "]");
  Require(num_points >= 1, "odometry.initializer.num_points", "must be at least 1");
  selector.Validate("odometry.initializer.selector.");
}

const char* InitializerStatusName(InitializerStatus status) {
  switch (status) {
    case InitializerStatus::kTracking:
      return "tracking";
    case InitializerStatus::kSnapped:
      return "snapped";
    case InitializerStatus::kReady:
      return "ready";
    case InitializerStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

void Initializer::Level::Resize(int n, int k) {
  for (auto* v :
       {&x, &y, &idepth, &idepth_new, &idepth_r, &hessian, &hessian_new, &energy, &energy_new}) {
    v->assign(n, 0.0f);
  }
  type.assign(n, 1);
  host.assign(static_cast<std::size_t>(n) * kPatternSize, 0.0f);
  neighbours.assign(static_cast<std::size_t>(n) * k, -1);
  parent.assign(n, -1);
  good.assign(n, 1);
  good_new.assign(n, 1);
}

Initializer::Initializer(Options options) : options_(std::move(options)) {
  options_.Validate();
  pool_ = std::make_unique<ThreadPool>(options_.num_threads);
}

void Initializer::SetFirst(std::shared_ptr<const PreparedFrame> first) {
  MGSO_CHECK(first != nullptr, "null first frame");
  first_ = std::move(first);
  const FramePyramid& pyramid = first_->pyramid;
  const int num_levels = std::min(pyramid.num_levels(), options_.max_levels);
  MGSO_CHECK(num_levels >= 1, "the first frame has no pyramid");
  levels_.assign(num_levels, Level{});
  SelectLevelZero(pyramid);
  for (int level = 1; level < num_levels; ++level) SelectCoarseLevel(pyramid, level);
  MakeNeighbours();

  int max_points = 0;
  for (const Level& level : levels_) max_points = std::max(max_points, level.size());
  schur_.resize(max_points, kBlockColumns);
  schur_new_.resize(max_points, kBlockColumns);
  schur_rows_.resize(max_points, 7);
  neighbour_scratch_.resize(2 * static_cast<std::size_t>(max_points));

  frame_from_first_ = SE3d();
  snapped_ = false;
  frames_tracked_ = 0;
  snap_frame_ = 0;
  stats_ = InitializerFrameStats{};
  status_ = levels_[0].size() >= options_.min_points ? InitializerStatus::kTracking
                                                     : InitializerStatus::kFailed;
}

void Initializer::AddPoints(Level& level, const ImageGradF& image,
                            const std::vector<Eigen::Vector2i>& pixels,
                            const std::vector<int>& types) {
  level.width = image.width();
  level.height = image.height();
  level.Resize(static_cast<int>(pixels.size()), options_.neighbours);
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const int x = pixels[i].x();
    const int y = pixels[i].y();
    level.x[i] = static_cast<float>(x);
    level.y[i] = static_cast<float>(y);
    level.type[i] = types[i];
    for (int k = 0; k < kPatternSize; ++k) {
      level.host[i * kPatternSize + k] =
          image(x + kResidualPattern[k][0], y + kResidualPattern[k][1], 0);
    }
    level.idepth[i] = level.idepth_new[i] = level.idepth_r[i] = 1.0f;
  }
}

void Initializer::SelectLevelZero(const FramePyramid& pyramid) {
  PixelSelector selector(options_.selector);
  const int target = std::max(
      1,
      static_cast<int>(std::lround(options_.point_density * pyramid.width(0) * pyramid.height(0))));
  const std::vector<SelectedPixel> selected =
      selector.Select(pyramid, target, static_cast<float>(options_.threshold_factor));
  std::vector<Eigen::Vector2i> pixels;
  std::vector<int> types;
  const int w = pyramid.width(0);
  const int h = pyramid.height(0);
  for (const SelectedPixel& p : selected) {
    // The selector's border (4) already keeps the pattern inside; guard smaller settings.
    if (p.x < kPatternPadding || p.y < kPatternPadding || p.x >= w - kPatternPadding ||
        p.y >= h - kPatternPadding) {
      continue;
    }
    pixels.emplace_back(p.x, p.y);
    types.push_back(p.type);
  }
  AddPoints(levels_[0], pyramid.images[0], pixels, types);
}

void Initializer::SelectCoarseLevel(const FramePyramid& pyramid, int level) {
  // makePixelStatus: adapt the cell size until the count is within [0.8, 1.25]·target, the
  // size stops changing, or 5 re-runs; at cell size 1 the threshold is halved once.
  const ImageGradF& image = pyramid.images[level];
  const double target = options_.coarse_densities[level - 1] * pyramid.width(0) * pyramid.height(0);
  std::vector<std::uint8_t> mask;
  int cell = options_.coarse_initial_cell;
  float factor = 1.0f;
  const float threshold = static_cast<float>(options_.coarse_gradient_threshold);
  for (int run = 0;; ++run) {
    const int have = GridMaxSelection(image, cell, threshold * factor, kPatternPadding, &mask);
    const double quotient = have / target;
    const int new_cell = std::max(1, static_cast<int>(cell * std::sqrt(quotient) + 0.7));
    const float old_factor = factor;
    if (new_cell == 1 && cell == 1) factor = 0.5f;
    if ((new_cell == cell && factor == old_factor) || (quotient > 0.8 && 1.0 / quotient > 0.8) ||
        run == 5) {
      break;
    }
    cell = new_cell;
  }
  std::vector<Eigen::Vector2i> pixels;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (mask[image.Index(x, y)] != 0) pixels.emplace_back(x, y);
    }
  }
  AddPoints(levels_[level], image, pixels, std::vector<int>(pixels.size(), 1));
}

// GCC 12 reports a null dereference inside nanoflann's index construction (a
// std::vector::resize inlined from buildIndex), which is a known false positive of
// -Wnull-dereference on libstdc++ containers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif
void Initializer::MakeNeighbours() {
  // makeNN: the K nearest points on the same level (the point itself excluded) and the
  // nearest point of the next level to the point's position there (x_{l+1} = x_l/2 − 0.25).
  const int k = options_.neighbours;
  std::vector<std::unique_ptr<PixelTree>> trees;
  std::vector<PixelCloud> clouds(levels_.size());
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    clouds[l] = PixelCloud{&levels_[l].x, &levels_[l].y};
    // An empty level gets no tree: nanoflann cannot index zero points.
    trees.push_back(levels_[l].size() > 0 ? std::make_unique<PixelTree>(2, clouds[l]) : nullptr);
  }
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    Level& level = levels_[l];
    const PixelTree* parent_tree =
        l + 1 < levels_.size() && levels_[l + 1].size() > 0 ? trees[l + 1].get() : nullptr;
    // The searches only read the trees and each point writes its own rows, so the points
    // are searched on every core with the same result.
    pool_->ForEachChunk(0, level.size(), kLinearizeChunks, [&](int, int begin, int end) {
      std::vector<std::uint32_t> index(k + 1);
      std::vector<float> distance(k + 1);
      for (int i = begin; i < end; ++i) {
        const float query[2] = {level.x[i], level.y[i]};
        const std::size_t found = trees[l]->knnSearch(query, k + 1, index.data(), distance.data());
        int m = 0;
        for (std::size_t j = 0; j < found && m < k; ++j) {
          if (static_cast<int>(index[j]) == i) continue;
          level.neighbours[static_cast<std::size_t>(i) * k + m++] = static_cast<int>(index[j]);
        }
        if (parent_tree != nullptr) {
          const float up[2] = {0.5f * level.x[i] - 0.25f, 0.5f * level.y[i] - 0.25f};
          std::uint32_t parent = 0;
          float parent_distance = 0;
          parent_tree->knnSearch(up, 1, &parent, &parent_distance);
          level.parent[i] = static_cast<int>(parent);
        }
      }
    });
  }
}

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

int Initializer::IterationsAt(int level) const {
  const auto& it = frame_before_snap_ ? options_.iterations_before_snap : options_.iterations;
  return it[std::min<std::size_t>(level, it.size() - 1)];
}

void Initializer::ResetToUnitDepth() {
  frame_from_first_.set_translation(Vec3d::Zero());
  for (Level& level : levels_) {
    std::fill(level.idepth.begin(), level.idepth.end(), 1.0f);
    std::fill(level.idepth_new.begin(), level.idepth_new.end(), 1.0f);
    std::fill(level.idepth_r.begin(), level.idepth_r.end(), 1.0f);
    std::fill(level.hessian.begin(), level.hessian.end(), 0.0f);
  }
}

void Initializer::ResetLevel(int l) {
  // resetPoints: energies restart at this level; at the coarsest level, a point lost in an
  // earlier frame comes back with the mean ρ_R of its good neighbours (no parent to ask).
  Level& level = levels_[l];
  std::fill(level.energy.begin(), level.energy.end(), 0.0f);
  level.idepth_new = level.idepth;
  if (l != num_levels() - 1) return;
  const int k = options_.neighbours;
  for (int i = 0; i < level.size(); ++i) {
    if (level.good[i]) continue;
    float sum = 0;
    int n = 0;
    for (int j = 0; j < k; ++j) {
      const int nb = level.neighbours[static_cast<std::size_t>(i) * k + j];
      if (nb < 0 || !level.good[nb]) continue;
      sum += level.idepth_r[nb];
      ++n;
    }
    if (n > 0) {
      level.good[i] = 1;
      level.idepth_r[i] = level.idepth[i] = level.idepth_new[i] = sum / static_cast<float>(n);
    }
  }
}

Initializer::Linearization Initializer::Linearize(int l, const SE3d& frame_from_first,
                                                  const PreparedFrame& frame) {
  Level& level = levels_[l];
  const PinholeCamera& camera = first_->pyramid.cameras[l];
  const ImageGradF& image = frame.pyramid.images[l];
  const float fx = static_cast<float>(camera.fx);
  const float fy = static_cast<float>(camera.fy);
  const float cx = static_cast<float>(camera.cx);
  const float cy = static_cast<float>(camera.cy);
  const Mat3f r_k_inv =
      frame_from_first.rotation_matrix().cast<float>() * camera.KInverse().cast<float>();
  const Vec3f t = frame_from_first.translation().cast<float>();
  const float huber = static_cast<float>(options_.huber);
  const float outlier = static_cast<float>(options_.outlier_energy);
  const float w_max = static_cast<float>(image.width() - 2);
  const float h_max = static_cast<float>(image.height() - 2);
  const int n = level.size();

  // The points in kLinearizeChunks fixed chunks, each summed on its own and the chunks
  // added in order: the result does not depend on the number of threads.
  auto linearize_points = [&](int begin, int end) {
    PartialLinearization part;
    // Σ [J_ξ r]ᵀ[J_ξ r] over the good points' residuals, lane-wise in float (a lane is a
    // pattern pixel) and flushed into double every kFlushPoints points (DSO's accumulator
    // scheme: float is exact enough for a few hundred terms, double keeps the sum of
    // thousands).
    constexpr int kFlushPoints = 128;
    std::array<PatternVec, 28> lanes{};  // upper triangle of the 7×7, row by row
    int unflushed = 0;
    auto flush = [&] {
      int k = 0;
      for (int a = 0; a < 7; ++a) {
        for (int b = a; b < 7; ++b, ++k) {
          part.normal(a, b) += double{LaneSum(lanes[k])};
          lanes[k] = PatternVec{};
        }
      }
      unflushed = 0;
    };
    for (int i = begin; i < end; ++i) {
      if (!level.good[i]) {
        // As DSO, a point already out keeps its last energy so that both sides of the
        // accept test sum over the same points.
        level.good_new[i] = 0;
        level.energy_new[i] = level.energy[i];
        part.photometric += double{level.energy[i]};
        continue;
      }
      const float rho = level.idepth_new[i];
      // The 8 pattern pixels at once: pt = R K⁻¹ x + t ρ.
      const lanes::PatternPoints pt =
          lanes::TransformPattern(r_k_inv, t, level.x[i], level.y[i], rho);
      const PatternVec inv_z = 1.0f / pt.z;
      const PatternVec u = pt.x * inv_z;
      const PatternVec v = pt.y * inv_z;
      const PatternVec ku = fx * u + cx;
      const PatternVec kv = fy * v + cy;
      const PatternVec new_idepth = rho * inv_z;
      const bool inside =
          AllLanes((ku > 1.0f) & (kv > 1.0f) & (ku < w_max) & (kv < h_max) & (new_idepth > 0.0f));
      PatternVec hit{}, hit_dx{}, hit_dy{};
      float energy = outlier + 1.0f;
      PatternVec hw{};
      PatternVec residual{};
      if (inside) {
        for (int k = 0; k < kPatternSize; ++k) {
          float sample[3];
          SampleBilinear(image, ku[k], kv[k], sample);
          hit[k] = sample[0];
          hit_dx[k] = sample[1];
          hit_dy[k] = sample[2];
        }
        PatternVec host;
        std::memcpy(&host, &level.host[static_cast<std::size_t>(i) * kPatternSize], sizeof host);
        residual = hit - a_rel_ * host;
        hw = lanes::HuberWeights(residual, huber);
        energy = LaneSum(hw * residual * residual * (2.0f - hw));
      }
      if (!inside || !(energy <= outlier)) {
        level.good_new[i] = 0;
        level.energy_new[i] = level.energy[i];
        part.photometric += double{level.energy[i]};
        continue;
      }
      const PatternVec sw = lanes::Sqrt(hw);  // IRLS: rows scaled by √hw
      const PatternVec gx = sw * hit_dx * fx;
      const PatternVec gy = sw * hit_dy * fy;
      // ∂(u, v)/∂ρ of pt = R K⁻¹ x + t ρ, in normalized coordinates.
      const PatternVec du_drho = (t.x() - t.z() * u) * inv_z;
      const PatternVec dv_drho = (t.y() - t.z() * v) * inv_z;
      // [J_ξ r] per pixel (left update of frame_from_first: translation, then rotation).
      const std::array<PatternVec, 6> pose = IntensityFromPoseRow(gx, gy, u, v, new_idepth);
      const std::array<PatternVec, 7> row = {pose[0], pose[1], pose[2],      pose[3],
                                             pose[4], pose[5], sw * residual};
      const PatternVec j_rho = gx * du_drho + gy * dv_drho;
      int k = 0;
      for (int a = 0; a < 7; ++a) {
        for (int b = a; b < 7; ++b, ++k) lanes[k] += row[a] * row[b];
      }
      if (++unflushed == kFlushPoints) flush();
      auto s = schur_new_.row(i);
      for (int a = 0; a < 6; ++a) s[kBlockPose + a] = LaneSum(row[a] * j_rho);
      const float h_rho = LaneSum(j_rho * j_rho);
      s[kBlockB] = LaneSum(row[6] * j_rho);
      s[kBlockH] = h_rho;
      // maxstep: the inverse-depth change that moves the pattern's fastest pixel by one pixel.
      const PatternVec pu = du_drho * fx;
      const PatternVec pv = dv_drho * fy;
      const float max_pixels_per_idepth2 = LaneMax(pu * pu + pv * pv);
      s[kBlockMaxStep] =
          max_pixels_per_idepth2 > 0 ? 1.0f / std::sqrt(max_pixels_per_idepth2) : kUnlimitedStep;
      level.good_new[i] = 1;
      level.energy_new[i] = energy;
      level.hessian_new[i] = h_rho;
      part.photometric += double{energy};
      part.good_energy += double{energy};
      ++part.num_good;
      part.alpha_sum += static_cast<double>((rho - 1.0f) * (rho - 1.0f));
    }
    flush();
    return part;
  };
  std::array<PartialLinearization, kLinearizeChunks> parts;
  pool_->ForEachChunk(0, n, kLinearizeChunks,
                      [&](int c, int begin, int end) { parts[c] = linearize_points(begin, end); });
  Linearization out;
  Eigen::Matrix<double, 7, 7> normal = Eigen::Matrix<double, 7, 7>::Zero();
  double alpha_sum = 0;
  for (const PartialLinearization& part : parts) {
    normal += part.normal;
    out.photometric += part.photometric;
    out.good_energy += part.good_energy;
    out.num_good += part.num_good;
    alpha_sum += part.alpha_sum;
  }
  normal.triangularView<Eigen::StrictlyLower>() = normal.transpose();

  // The alpha energy αW·(Σ(ρ − 1)² + N|t|²) and its cap αK·N: past the cap it is constant,
  // so it stops pulling (alphaOpt = 0) and the points are coupled to ρ_R instead.
  const double num_points = n;
  out.alpha = options_.alpha_weight * (alpha_sum + t.cast<double>().squaredNorm() * num_points);
  double alpha_opt = options_.alpha_weight;
  if (out.alpha > options_.alpha_snap * num_points) {
    out.capped = true;
    out.alpha = options_.alpha_snap * num_points;
    alpha_opt = 0;
  }
  const Eigen::Matrix<double, 7, 7> schur = DepthSchurComplement(l, alpha_opt);
  out.H = normal.topLeftCorner<6, 6>();
  out.b = normal.topRightCorner<6, 1>();
  out.H_sc = schur.topLeftCorner<6, 6>();
  out.b_sc = schur.topRightCorner<6, 1>();
  // The translation part of the alpha energy, αW·N·|t|²: gradient αW·N·t for the left
  // update (∂t/∂υ = I), Hessian αW·N·I.
  out.H.diagonal().head<3>().array() += alpha_opt * num_points;
  out.b.head<3>() += alpha_opt * num_points * t.cast<double>();
  return out;
}

Eigen::Matrix<double, 7, 7> Initializer::DepthSchurComplement(int l, double alpha_opt) {
  // Each good point's block gets its priors: the pull towards ρ = 1 (alpha_opt) before the
  // cap, the coupling to ρ_R after it; then Σ_points [H_ξρ; b_ρ]·[H_ρξ b_ρ] / (1 + H_ρρ),
  // summed as the Gram matrix of the rows scaled by √(1/(1 + H_ρρ)).
  const Level& level = levels_[l];
  const float alpha_f = static_cast<float>(alpha_opt);
  const float coupling = static_cast<float>(options_.coupling_weight);
  Eigen::Index num_schur = 0;
  for (int i = 0; i < level.size(); ++i) {
    if (!level.good_new[i]) continue;
    auto s = schur_new_.row(i);
    const float rho = level.idepth_new[i];
    s[kBlockB] += alpha_f * (rho - 1.0f);
    s[kBlockH] += alpha_f;
    if (alpha_opt == 0) {
      s[kBlockB] += coupling * (rho - level.idepth_r[i]);
      s[kBlockH] += coupling;
    }
    s[kBlockInverseH] = 1.0f / (1.0f + s[kBlockH]);  // the damped inverse, as DSO
    const double root = std::sqrt(static_cast<double>(s[kBlockInverseH]));
    auto row = schur_rows_.row(num_schur++);
    row.head<6>() = s.segment<6>(kBlockPose).cast<double>() * root;
    row[6] = static_cast<double>(s[kBlockB]) * root;
  }
  const auto srows = schur_rows_.topRows(num_schur);
  return srows.transpose() * srows;
}

void Initializer::ComputeStep(int l, double lambda, const Eigen::Matrix<double, 6, 1>& increment) {
  // doStep: back-substitution of each point's inverse depth, limited in pixels.
  Level& level = levels_[l];
  const Eigen::Matrix<float, 6, 1> inc = increment.cast<float>();
  const float damping = static_cast<float>(1.0 / (1.0 + lambda));
  const float max_pixel_step = static_cast<float>(options_.max_pixel_step);
  const float lo = static_cast<float>(options_.min_idepth);
  const float hi = static_cast<float>(options_.max_idepth);
  for (int i = 0; i < level.size(); ++i) {
    if (!level.good[i]) continue;
    const auto s = schur_.row(i);
    const float b = s[kBlockB] + s.segment<6>(kBlockPose).dot(inc);
    const float max_step = max_pixel_step * s[kBlockMaxStep];
    const float step = std::clamp(-b * s[kBlockInverseH] * damping, -max_step, max_step);
    level.idepth_new[i] = std::clamp(level.idepth[i] + step, lo, hi);
  }
}

void Initializer::ApplyStep(int l) {
  Level& level = levels_[l];
  for (int i = 0; i < level.size(); ++i) {
    if (!level.good[i]) {
      level.idepth[i] = level.idepth_new[i] = level.idepth_r[i];
      continue;
    }
    level.energy[i] = level.energy_new[i];
    level.good[i] = level.good_new[i];
    level.idepth[i] = level.idepth_new[i];
    level.hessian[i] = level.hessian_new[i];
  }
  std::swap(schur_, schur_new_);
}

Eigen::Vector2d Initializer::CouplingEnergy(int l) const {
  if (!snapped_) return Eigen::Vector2d::Zero();
  const Level& level = levels_[l];
  Eigen::Vector2d e = Eigen::Vector2d::Zero();
  for (int i = 0; i < level.size(); ++i) {
    if (!level.good_new[i]) continue;
    const double r_old = level.idepth[i] - level.idepth_r[i];
    const double r_new = level.idepth_new[i] - level.idepth_r[i];
    e += Eigen::Vector2d(r_old * r_old, r_new * r_new);
  }
  return options_.coupling_weight * e;
}

void Initializer::SmoothDepths(int l) {
  // optReg: ρ_R = (1 − w)·ρ + w·median of the good neighbours' ρ_R (with more than two of
  // them). Before the snap ρ_R is the regularizer's target, 1. Evaluated from the previous
  // ρ_R of all points (DSO updates in place, so its result depends on the point order).
  Level& level = levels_[l];
  if (!snapped_) {
    std::fill(level.idepth_r.begin(), level.idepth_r.end(), 1.0f);
    return;
  }
  const int k = options_.neighbours;
  const float w = static_cast<float>(options_.regularization_weight);
  const float* previous = neighbour_scratch_.data();
  std::copy(level.idepth_r.begin(), level.idepth_r.end(), neighbour_scratch_.begin());
  // Every point reads only `previous`, so the chunks run in parallel with the same result.
  pool_->ForEachChunk(0, level.size(), kLinearizeChunks, [&](int, int begin, int end) {
    float values[kMaxOrderStatisticValues];
    for (int i = begin; i < end; ++i) {
      if (!level.good[i]) continue;
      int m = 0;
      for (int j = 0; j < k; ++j) {
        const int nb = level.neighbours[static_cast<std::size_t>(i) * k + j];
        if (nb < 0 || !level.good[nb]) continue;
        values[m++] = previous[nb];
      }
      if (m <= 2) continue;
      // The median as std::nth_element(values, values + m/2, values + m) leaves it (DSO).
      // The fused multiply-add is spelled out so that the rounding does not depend on what
      // the compiler contracts (this is the order it chose with nth_element inline).
      const float median = ValueOfRank(values, m, m / 2);
      level.idepth_r[i] = std::fma(1.0f - w, level.idepth[i], w * median);
    }
  });
}

void Initializer::PropagateUp(int l) {
  // propagateUp: each parent takes the H_ρρ-weighted mean of its good children's ρ_R.
  const Level& child = levels_[l];
  Level& parent = levels_[l + 1];
  float* sum = neighbour_scratch_.data();
  float* weight = sum + parent.size();
  std::fill(sum, sum + 2 * parent.size(), 0.0f);
  for (int i = 0; i < child.size(); ++i) {
    if (!child.good[i] || child.parent[i] < 0) continue;
    sum[child.parent[i]] += child.idepth_r[i] * child.hessian[i];
    weight[child.parent[i]] += child.hessian[i];
  }
  for (int j = 0; j < parent.size(); ++j) {
    if (weight[j] > 0) {
      parent.idepth[j] = parent.idepth_r[j] = sum[j] / weight[j];
      parent.good[j] = 1;
    }
  }
  SmoothDepths(l + 1);
}

void Initializer::PropagateDown(int l) {
  // propagateDown: a lost child takes its parent's ρ_R; a good one the mean of its own
  // (weight 2·H) and its parent's (weight H), when the parent is informative (H ≥ 0.1).
  const Level& parent = levels_[l];
  Level& child = levels_[l - 1];
  for (int i = 0; i < child.size(); ++i) {
    const int p = child.parent[i];
    if (p < 0 || !parent.good[p] || parent.hessian[p] < 0.1f) continue;
    float value = parent.idepth_r[p];
    if (!child.good[i]) {
      child.good[i] = 1;
      child.hessian[i] = 0;
    } else {
      const float hc = 2.0f * child.hessian[i];
      value = (child.idepth_r[i] * hc + parent.idepth_r[p] * parent.hessian[p]) /
              (hc + parent.hessian[p]);
    }
    child.idepth_r[i] = child.idepth[i] = child.idepth_new[i] = value;
  }
  SmoothDepths(l - 1);
}

void Initializer::OptimizeLevel(int l, int iterations, const PreparedFrame& frame, SE3d* pose) {
  ResetLevel(l);
  Linearization current = Linearize(l, *pose, frame);
  ++stats_.linearizations[l];
  ApplyStep(l);
  double lambda = options_.initial_lambda;
  int rejections = 0;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const double inv_damping = 1.0 / (1.0 + lambda);
    Eigen::Matrix<double, 6, 6> h = current.H;
    h.diagonal() *= 1.0 + lambda;
    h -= current.H_sc * inv_damping;
    const Eigen::Matrix<double, 6, 1> b = current.b - current.b_sc * inv_damping;
    Eigen::Matrix<double, 6, 1> increment = -h.ldlt().solve(b);
    if (!increment.allFinite()) increment.setZero();
    const SE3d candidate_pose = SE3d::Exp(increment) * *pose;
    ComputeStep(l, lambda, increment);
    Linearization candidate = Linearize(l, candidate_pose, frame);
    ++stats_.linearizations[l];
    const Eigen::Vector2d coupling = CouplingEnergy(l);
    const double energy_old = current.photometric + current.alpha + coupling[0];
    const double energy_new = candidate.photometric + candidate.alpha + coupling[1];
    const bool accept = energy_old > energy_new;
    // MGSO: a level also goes on while accepted steps still lower the energy markedly; DSO's
    // pose-only test ends level 0 after one or two steps while the inverse depths, limited
    // to 0.25 px per step, are far from converged.
    const bool improving = accept && !frame_before_snap_ &&
                           energy_old - energy_new > options_.min_relative_decrease * energy_old;
    if (accept) {
      if (candidate.capped) snapped_ = true;
      current = candidate;
      *pose = candidate_pose;
      ApplyStep(l);
      SmoothDepths(l);
      lambda = std::max(lambda * 0.5, options_.min_lambda);
      rejections = 0;
    } else {
      ++rejections;
      lambda = std::min(lambda * 4.0, options_.max_lambda);
    }
    if ((!(increment.norm() > options_.convergence) && !improving) ||
        rejections >= options_.max_rejections) {
      break;
    }
  }
  stats_.good_points[l] = current.num_good;
  stats_.total_points[l] = levels_[l].size();
  stats_.rmse[l] = current.num_good > 0
                       ? std::sqrt(current.good_energy / (kPatternSize * current.num_good))
                       : std::numeric_limits<double>::infinity();
}

InitializerStatus Initializer::TrackFrame(const PreparedFrame& frame) {
  if (status_ == InitializerStatus::kFailed) return status_;
  MGSO_CHECK(first_ != nullptr, "TrackFrame() before SetFirst()");
  MGSO_CHECK(frame.pyramid.num_levels() >= num_levels() &&
                 frame.pyramid.width(0) == first_->pyramid.width(0) &&
                 frame.pyramid.height(0) == first_->pyramid.height(0),
             "frame and first frame pyramids differ");
  // Affine brightness fixed (fixAffine): only the exposure ratio, when both are known.
  a_rel_ = first_->has_exposure && frame.has_exposure
               ? static_cast<float>(frame.exposure / first_->exposure)
               : 1.0f;
  // Before the snap each frame starts from the regularizer's state (t = 0, ρ = 1).
  if (!snapped_) ResetToUnitDepth();

  const int top = num_levels() - 1;
  stats_ = InitializerFrameStats{};
  stats_.rmse.assign(num_levels(), std::numeric_limits<double>::quiet_NaN());
  stats_.good_points.assign(num_levels(), 0);
  stats_.total_points.assign(num_levels(), 0);
  stats_.linearizations.assign(num_levels(), 0);
  SE3d pose = frame_from_first_;
  const bool was_snapped = snapped_;
  frame_before_snap_ = !snapped_;
  for (int l = top; l >= 0; --l) {
    if (l < top) PropagateDown(l + 1);
    OptimizeLevel(l, IterationsAt(l), frame, &pose);
  }
  frame_from_first_ = pose;
  for (int l = 0; l < top; ++l) PropagateUp(l);

  ++frames_tracked_;
  if (snapped_ && !was_snapped) {
    snap_frame_ = frames_tracked_;
    stats_.snapped_now = true;
  }
  const double good_fraction =
      levels_[0].size() > 0 ? static_cast<double>(stats_.good_points[0]) / levels_[0].size() : 0;
  if (!(stats_.rmse[0] <= options_.max_rmse) || good_fraction < options_.min_good_fraction) {
    Fail();
  } else if (snapped_) {
    status_ = frames_since_snap() > options_.frames_after_snap ? InitializerStatus::kReady
                                                               : InitializerStatus::kSnapped;
  } else if (options_.max_frames_without_snap > 0 &&
             frames_tracked_ >= options_.max_frames_without_snap) {
    Fail();
  } else {
    status_ = InitializerStatus::kTracking;
  }
  return status_;
}

std::vector<InitialPoint> Initializer::Points() const {
  MGSO_CHECK(first_ != nullptr, "Points() before SetFirst()");
  const Level& level = levels_[0];
  std::vector<InitialPoint> points;
  for (int i = 0; i < level.size(); ++i) {
    if (level.good[i]) points.push_back({level.x[i], level.y[i], level.idepth_r[i], level.type[i]});
  }
  return points;
}

InitializerResult Initializer::Result(std::uint64_t seed) const {
  const std::vector<InitialPoint> all = Points();
  InitializerResult result;
  // Exactly min(num_points, have) points, by selection sampling (Knuth's algorithm S), which
  // keeps them in selection order.
  const std::size_t want = std::min<std::size_t>(options_.num_points, all.size());
  result.points.reserve(want);
  SplitMix64 rng(seed);
  for (std::size_t j = 0; j < all.size() && result.points.size() < want; ++j) {
    if (rng.Below(all.size() - j) < want - result.points.size()) result.points.push_back(all[j]);
  }
  double sum = 0;
  for (const InitialPoint& p : result.points) sum += double{p.idepth};
  // ρ ← s·ρ with s = 1/mean shrinks the scene by s, so the translation is divided by s.
  const double scale = result.points.empty() ? 1.0 : static_cast<double>(want) / sum;
  for (InitialPoint& p : result.points) p.idepth = static_cast<float>(double{p.idepth} * scale);
  result.frame_from_first = frame_from_first_;
  result.frame_from_first.set_translation(frame_from_first_.translation() / scale);
  return result;
}

}  // namespace mgso::odometry
