#pragma once
// DSO's monocular initializer (CoarseInitializer): from the first frame and the frames that
// follow it, the relative pose (up to scale) and the inverse depths of the first frame's
// points, by coarse-to-fine Levenberg-Marquardt on the photometric error of all points at
// once, with the inverse depths eliminated by their Schur complement.
//
// Method, as DSO:
// - SetFirst (setFirst / makeNN). Level 0 takes DSO's selector at density 0.03·w·h with
//   thresholds ×2. Levels 1..L−1 take DSO's legacy grid-max selection (makePixelStatus /
//   gridMaxSelection): in each c×c cell, among pixels with |∇I| > 7.5 (halved once the cell
//   size reaches 1), the pixels with the largest |∂x|, |∂y|, |∂x − ∂y| and |∂x + ∂y|; the
//   cell size c is re-estimated as c·√(have/want) + 0.7 up to 5 times. Targets are
//   {0.05, 0.15, 0.5, 1} × the level-0 pixel count, as DSO (densities[lvl]·w[0]·h[0]), so
//   levels 2 and up keep essentially every textured pixel. Each point stores the pattern's
//   host intensities, its 10 nearest neighbours on its level and its parent, the nearest
//   point of the next coarser level to (x/2 − 0.25, y/2 − 0.25) (nanoflann).
// - TrackFrame (trackFrame). From the coarsest level down: propagate inverse depths down
//   from the parent level (propagateDown), revive lost points of the coarsest level from
//   their neighbours (resetPoints), then LM on the 6 pose parameters, each point's inverse
//   depth ρ solved in closed form from its 1×1 block (calcResAndGS / doStep): per point
//   H_ρρ' = 1 + H_ρρ, the reduced system (H(1+λ) − H_sc/(1+λ)) δ = −(b − b_sc/(1+λ)) and the
//   back-substitution δρ = −(b_ρ + J_ρξ·δ) / (H_ρρ'(1+λ)), limited to 0.25 px of motion and
//   ρ clamped to [1e-3, 50]. Every pattern pixel is warped with its own Jacobians; residuals
//   are Huber-weighted (k = 9, without DSO's gradient weight, as its initializer); a point
//   whose pattern energy exceeds 20·1152 or that leaves the image drops out of this frame.
//   λ₀ = 0.1, ×0.5 on accept (≥ 1e-4), ×4 on reject (≤ 1e4); a level ends after its
//   iterations, after 2 rejections in a row, or at |δ| < 1e-4 (but see the deviations).
//   Finally parents take the Hessian-weighted mean of their children (propagateUp).
// - Regularization. Until the "snap" every frame starts from t = 0 and ρ = 1, and the
//   alpha energy αW·(Σ(ρ − 1)² + N·|t|²) (αW = 150²) pulls towards that state. Once it would
//   exceed αK·N (αK = 2.5², i.e. an RMS deviation of 1/60 at unit depth) it is capped at
//   that constant, which takes its gradient away; accepting a step in that state snaps the
//   initializer for good. From then on each point's ρ is weakly coupled (weight 1) to
//   ρ_R = 0.2·ρ + 0.8·median of its neighbours' ρ_R (optReg), which is also what
//   propagation and the result use.
// - Success: snapped, and more than frames_after_snap frames tracked after the snapping
//   frame (DSO: frameID > snappedAt + 5).
// - Result (FullSystem::initializeFromInitializer): the level-0 points' ρ_R rescaled to a
//   mean of 1, the translation rescaled to match, randomly subsampled to num_points.
//
// Deviations from DSO:
// - Convergence. DSO ends a level at |δ| < 1e-4 on the pose increment alone. At level 0
//   that happens after one or two steps, while the inverse depths (limited to 0.25 px per
//   step) are still far from converged, so the result keeps the bias of the coarse levels
//   (2×2-mean images of fine texture; from the true state, 30 steps at level 3 alone move
//   the rotation by 0.07°), which the two-view rotation/translation ambiguity then
//   amplifies. Here a level also goes on while an accepted step lowers the energy by more
//   than min_relative_decrease (1 %), and level 0 runs up to 20 steps (DSO: 5). Measured
//   on the synthetic room at the ready frame (4 starts × 4 motions: 1 cm/frame sideways,
//   sideways + up, sideways + forward + rotation, the camera's own path), the median
//   rotation error drops from 0.29° to 0.02°, the translation direction error from 4.1°
//   to 0.4° and the median inverse-depth error from 1.3 % to 0.6 %, for ~25 % more time
//   per frame; 2 of the 16 cases stay in a wrong minimum (0.24–0.29°, 13–21°) either way.
//   iterations = {5, 5, 10, 30, 50} and min_relative_decrease = 0 give DSO's schedule.
//   Before the snap every frame restarts from t = 0, ρ = 1 and only decides whether the
//   snap happens, so those frames run DSO's schedule (iterations_before_snap): about 30 %
//   less time per frame while the initializer waits for a baseline, same result.
// - Speed: the 8 pattern pixels of a point are evaluated at once (one SIMD lane each) and
//   the normal equations accumulate lane-wise in float, flushed into double every 128
//   points (DSO accumulates in SSE floats the same way).
// - Expected failures are a status: kFailed when the first frame has too few points, when
//   the level-0 RMSE of a frame exceeds max_rmse or fewer than min_good_fraction of the
//   level-0 points stay inside the image and below the outlier threshold (e.g. a frame of
//   another scene), or when no snap happened within max_frames_without_snap frames. DSO's
//   initializer has no failure; its system resets on the RMSE of later keyframes.
// - Only good level-0 points (inside the last frame, not outliers) enter the result (DSO
//   takes all), and exactly num_points are kept (DSO keeps each with probability
//   2000/N), drawn from `seed`.
// - Neighbours exclude the point itself (DSO's 10 nearest include it, at distance 0).
// - The translation prior's gradient uses t itself (the exact gradient of N·|t|² for the
//   left update) instead of the translation part of Log(T); DSO's variable scaling is left
//   out (it only conditions the solve: LM's diagonal damping is invariant to it).
// - Affine brightness is fixed, as DSO (fixAffine): a_rel = exposure ratio when both frames
//   have exposure times, else 1; b_rel = 0. So only the 6 pose parameters are solved.
// - A level runs `iterations` LM steps at most (DSO's loop runs one more).
// - Before the snap all inverse depths restart at 1 (DSO resets ρ_R and H_ρρ, and keeps the
//   coarsest level's ρ from the previous frame; the finer ones get ρ_R = 1 from it anyway).
// - Host intensities are read at the integer pixel (DSO interpolates at x + 0.1).
//
// Not thread-safe; owned by the tracking thread.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "mgso/geometry/se3.h"
#include "mgso/odometry/front_end/frame.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/odometry/photometric_residual.h"
#include "mgso/util/thread_pool.h"

namespace mgso::odometry {

struct InitializerOptions {
  // Level-0 points: selector target density·w·h with thresholds × threshold_factor
  // (DSO: densities[0] = 0.03, makeMaps(..., 1, false, 2)).
  double point_density = 0.03;
  double threshold_factor = 2.0;
  // Levels 1.. targets as fractions of the level-0 pixel count (DSO's densities[1..4]).
  std::vector<double> coarse_densities = {0.05, 0.15, 0.5, 1.0};
  // makePixelStatus' gradient threshold (minUseGrad_pixsel·0.75 = 7.5) and starting cell.
  double coarse_gradient_threshold = 7.5;
  int coarse_initial_cell = 5;
  int max_levels = 5;  // pyramid levels used (DSO: at most 5, and the frame's count)
  int neighbours = 10;
  // LM steps per level, level 0 first; levels past the list use the last value. DSO's
  // maxIterations are {5, 5, 10, 30, 50}; MGSO gives level 0 20 (see the header comment).
  std::vector<int> iterations = {20, 5, 10, 30, 50};
  // Before the snap (the frame's estimate is discarded at the next frame, which starts
  // again from t = 0, ρ = 1) DSO's schedule, without min_relative_decrease: MGSO's longer
  // one only pays for the estimates that are kept.
  std::vector<int> iterations_before_snap = {5, 5, 10, 30, 50};
  double initial_lambda = 0.1;
  double min_lambda = 1e-4;
  double max_lambda = 1e4;
  double convergence = 1e-4;  // |δ| of the pose increment
  // A level goes on past |δ| < convergence while an accepted step lowers the energy by more
  // than this fraction (MGSO; 0 gives DSO's test).
  double min_relative_decrease = 0.01;
  int max_rejections = 2;  // in a row
  double min_idepth = 1e-3;
  double max_idepth = 50.0;
  double max_pixel_step = 0.25;  // a point's inverse depth step moves it at most this far
  double huber = kHuberThreshold;
  // A point drops out of a frame when its pattern energy exceeds this (20·8·12², DSO's
  // outlierTH·20).
  double outlier_energy = 20.0 * double{kPatternOutlierEnergy};
  double alpha_weight = 150.0 * 150.0;  // alphaW
  double alpha_snap = 2.5 * 2.5;        // alphaK
  double regularization_weight = 0.8;   // regWeight: neighbour median share of ρ_R
  double coupling_weight = 1.0;         // couplingWeight: ρ towards ρ_R after the cap
  int frames_after_snap = 5;            // ready when more frames than this follow the snap
  // Failure (MGSO): see the header comment. max_frames_without_snap = 0 never gives up.
  int min_points = 100;
  double max_rmse = 15.0;
  double min_good_fraction = 0.5;
  int max_frames_without_snap = 100;
  // Result: points kept (all when fewer) and the seed of their subsampling.
  int num_points = 2000;
  std::uint64_t seed = 2718281;
  // Threads of the linearization (0: one per core). Results do not depend on it (fixed
  // chunks added in order). Before a segment starts nothing else in the odometry runs, so
  // the initializer may use every core.
  int num_threads = 0;
  PixelSelectorOptions selector;

  template <typename V>
  void VisitFields(V&& v) {
    v("point_density", point_density);
    v("threshold_factor", threshold_factor);
    v("coarse_densities", coarse_densities);
    v("coarse_gradient_threshold", coarse_gradient_threshold);
    v("coarse_initial_cell", coarse_initial_cell);
    v("max_levels", max_levels);
    v("neighbours", neighbours);
    v("iterations", iterations);
    v("iterations_before_snap", iterations_before_snap);
    v("initial_lambda", initial_lambda);
    v("min_lambda", min_lambda);
    v("max_lambda", max_lambda);
    v("convergence", convergence);
    v("min_relative_decrease", min_relative_decrease);
    v("max_rejections", max_rejections);
    v("min_idepth", min_idepth);
    v("max_idepth", max_idepth);
    v("max_pixel_step", max_pixel_step);
    v("huber", huber);
    v("outlier_energy", outlier_energy);
    v("alpha_weight", alpha_weight);
    v("alpha_snap", alpha_snap);
    v("regularization_weight", regularization_weight);
    v("coupling_weight", coupling_weight);
    v("frames_after_snap", frames_after_snap);
    v("min_points", min_points);
    v("max_rmse", max_rmse);
    v("min_good_fraction", min_good_fraction);
    v("max_frames_without_snap", max_frames_without_snap);
    v("num_points", num_points);
    v("seed", seed);
    v("num_threads", num_threads);
    v("selector", selector);
  }
  // Throws InputError naming the option.
  void Validate() const;
};

enum class InitializerStatus {
  kTracking,  // no snap yet (or no frame since SetFirst)
  kSnapped,   // snapped, waiting for frames_after_snap more frames
  kReady,     // Result() may be taken
  kFailed,    // start again with Reset(new first frame)
};
const char* InitializerStatusName(InitializerStatus status);

struct InitialPoint {
  float u = 0;       // level-0 pixel (column)
  float v = 0;       // level-0 pixel (row)
  float idepth = 0;  // normalized so that the result's mean is 1
  int type = 1;      // the selector's type (1, 2 or 4)
};

struct InitializerResult {
  SE3d frame_from_first;  // the last tracked frame from the first, translation rescaled
  std::vector<InitialPoint> points;
};

// Per TrackFrame call: what happened at each level's last evaluation.
struct InitializerFrameStats {
  std::vector<double> rmse;         // per level: sqrt(energy / residuals) of the good points
  std::vector<int> good_points;     // per level
  std::vector<int> total_points;    // per level
  std::vector<int> linearizations;  // per level: evaluations of all its points
  bool snapped_now = false;         // this frame snapped
};

class Initializer {
 public:
  using Options = InitializerOptions;

  // Validates the options (InputError).
  explicit Initializer(Options options = {});

  // Starts over from this frame (DSO's setFirst). The status is kTracking, or kFailed when
  // the frame has fewer than min_points level-0 points.
  void SetFirst(std::shared_ptr<const PreparedFrame> first);
  // Same as SetFirst: the system calls it after a failure.
  void Reset(std::shared_ptr<const PreparedFrame> first) { SetFirst(std::move(first)); }

  // Aligns the next frame (DSO's trackFrame) and returns the new status. After kFailed,
  // returns kFailed without work until Reset.
  InitializerStatus TrackFrame(const PreparedFrame& frame);

  InitializerStatus status() const { return status_; }
  bool ready() const { return status_ == InitializerStatus::kReady; }
  bool snapped() const { return snapped_; }
  // Frames tracked after the snapping frame (0 for the snapping frame itself).
  int frames_since_snap() const { return snapped_ ? frames_tracked_ - snap_frame_ : 0; }
  int frames_tracked() const { return frames_tracked_; }
  const InitializerFrameStats& last_frame_stats() const { return stats_; }

  // The current estimate, at the initializer's own scale (ρ starting at 1).
  const SE3d& frame_from_first() const { return frame_from_first_; }
  const PreparedFrame& first() const { return *first_; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  int num_points(int level) const { return levels_[level].size(); }

  // The good level-0 points with their ρ_R at the initializer's own scale (that of
  // frame_from_first()), all of them, in selection order.
  std::vector<InitialPoint> Points() const;
  // The good level-0 points, subsampled to num_points with `seed` (Options::seed by
  // default), their ρ_R scaled by s so that the kept points' mean is 1 and the pose's
  // translation by 1/s to match (ρ ← s·ρ shrinks the scene by s: t·ρ is unchanged).
  InitializerResult Result() const { return Result(options_.seed); }
  InitializerResult Result(std::uint64_t seed) const;

  const Options& options() const { return options_; }

 private:
  // One pyramid level's points, structure of arrays.
  struct Level {
    int width = 0;
    int height = 0;
    std::vector<float> x, y;                   // [N] pixel at this level
    std::vector<int> type;                     // [N] selector type (level 0)
    std::vector<float> host;                   // [N, 8] pattern intensities in the first frame
    std::vector<int> neighbours;               // [N, K] indices on this level, −1 = none
    std::vector<int> parent;                   // [N] index on the next level, −1 at the top
    std::vector<float> idepth, idepth_new;     // [N] ρ
    std::vector<float> idepth_r;               // [N] ρ_R (DSO's iR)
    std::vector<float> hessian, hessian_new;   // [N] photometric H_ρρ (lastHessian)
    std::vector<float> energy, energy_new;     // [N] pattern energy
    std::vector<std::uint8_t> good, good_new;  // [N]
    int size() const { return static_cast<int>(x.size()); }
    void Resize(int n, int k);
  };

  // A linearization of one level (calcResAndGS): the reduced system's parts and energies.
  struct Linearization {
    Eigen::Matrix<double, 6, 6> H, H_sc;
    Eigen::Matrix<double, 6, 1> b, b_sc;
    double photometric = 0;  // Σ energy (bad points with their last energy, as DSO)
    double alpha = 0;        // the (capped) alpha energy
    bool capped = false;     // alpha energy at its cap: a step accepted here snaps
    int num_good = 0;
    double good_energy = 0;  // Σ energy of the good points (for the RMSE)
  };

  void SelectLevelZero(const FramePyramid& pyramid);
  void SelectCoarseLevel(const FramePyramid& pyramid, int level);
  void AddPoints(Level& level, const ImageGradF& image, const std::vector<Eigen::Vector2i>& px,
                 const std::vector<int>& types);
  void MakeNeighbours();

  Linearization Linearize(int level, const SE3d& frame_from_first, const PreparedFrame& frame);
  // Linearize's depth elimination: adds each good point's priors to its block and returns
  // the Schur complement's [H_sc b_sc; · ·] (7×7).
  Eigen::Matrix<double, 7, 7> DepthSchurComplement(int level, double alpha_opt);
  // ResetLevel, then LM on the pose and this level's inverse depths.
  void OptimizeLevel(int level, int iterations, const PreparedFrame& frame, SE3d* pose);
  void ComputeStep(int level, double lambda, const Eigen::Matrix<double, 6, 1>& increment);
  void ApplyStep(int level);
  // calcEC: coupling energies (old, new) once snapped.
  Eigen::Vector2d CouplingEnergy(int level) const;
  void SmoothDepths(int level);   // optReg
  void PropagateUp(int level);    // level → level + 1
  void PropagateDown(int level);  // level → level − 1
  void ResetLevel(int level);     // resetPoints
  void ResetToUnitDepth();
  int IterationsAt(int level) const;  // for the frame being tracked (before/after the snap)
  void Fail() { status_ = InitializerStatus::kFailed; }

  Options options_;
  std::shared_ptr<const PreparedFrame> first_;
  std::vector<Level> levels_;
  SE3d frame_from_first_;
  InitializerStatus status_ = InitializerStatus::kFailed;
  bool snapped_ = false;
  int frames_tracked_ = 0;
  int snap_frame_ = 0;
  InitializerFrameStats stats_;
  float a_rel_ = 1.0f;             // exposure ratio of the frame being tracked
  bool frame_before_snap_ = true;  // the frame being tracked started before the snap

  // Scratch of the level being optimized, sized to the largest level: one row per point,
  // its columns named by kBlock*, the point's block of the depth Schur complement.
  static constexpr int kBlockPose = 0;      // 6 columns: H_ρξ = Σ J_ρ·J_ξ
  static constexpr int kBlockB = 6;         // b_ρ (with the priors)
  static constexpr int kBlockH = 7;         // H_ρρ (with the priors)
  static constexpr int kBlockInverseH = 8;  // 1 / (1 + H_ρρ), the damped inverse (DSO)
  static constexpr int kBlockMaxStep = 9;   // the ρ change that moves the fastest pixel 1 px
  static constexpr int kBlockColumns = 10;
  using SchurRows = Eigen::Matrix<float, Eigen::Dynamic, kBlockColumns, Eigen::RowMajor>;
  SchurRows schur_, schur_new_;                          // [N, kBlockColumns]
  Eigen::Matrix<double, Eigen::Dynamic, 7> schur_rows_;  // [N, 7]: J_ρξ, b_ρ by √(1/H')
  std::vector<float> neighbour_scratch_;
  std::unique_ptr<ThreadPool> pool_;
};

}  // namespace mgso::odometry
