#pragma once
// The state of the sliding window of keyframes optimized by photometric bundle adjustment
// (DSO's FrameHessian / PointHessian / PointFrameResidual, as plain values).
//
// A keyframe's state is kept relative to its linearization point (First-Estimate
// Jacobians): cam_from_world = Exp(δ_pose) · cam_from_world_fej, a = a_fej + δ_a,
// b = b_fej + δ_b. Geometric Jacobians are evaluated at the linearization points, residuals
// and image gradients at the current state. A point lives in its host keyframe with one
// inverse depth; its residuals (one per other keyframe it is observed in) refer to targets
// by keyframe id.
//
// Owned by the window optimization (mapping) thread.

#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "mgso/geometry/se3.h"
#include "mgso/odometry/affine_brightness.h"
#include "mgso/odometry/back_end/window_system.h"
#include "mgso/odometry/front_end/frame.h"
#include "mgso/odometry/photometric_residual.h"

namespace mgso::odometry {

enum class ResidualState { kIn, kOob, kOutlier };

struct PointResidual {
  int target = -1;  // keyframe id
  ResidualState state = ResidualState::kIn;
  float energy = 0.0f;
  // The centre pixel and inverse depth in the target at the last evaluation (what the
  // tracking reference is built from).
  float projected_u = 0.0f;
  float projected_v = 0.0f;
  float projected_idepth = 0.0f;
};

struct ActivePoint {
  float u = 0.0f;  // host pixel (level 0)
  float v = 0.0f;
  float idepth = 1.0f;
  float idepth_hessian = 0.0f;  // H_dd of the last linearization (data terms only)
  float depth_prior = 0.0f;     // Hessian weight of a prior on the depth step (initializer)
  int type = 1;                 // selector type (1, 2, 4)
  std::array<float, kPatternSize> color{};   // host intensities of the pattern
  std::array<float, kPatternSize> weight{};  // host gradient weights
  std::vector<PointResidual> residuals;
  // Residual states to the newest and second-newest keyframe at the last evaluation
  // (DSO's lastResiduals; target -1 when there is none).
  std::array<int, 2> last_targets = {-1, -1};
  std::array<ResidualState, 2> last_states = {ResidualState::kOob, ResidualState::kOob};

  int NumResidualsIn() const {
    int n = 0;
    for (const PointResidual& r : residuals) n += r.state == ResidualState::kIn ? 1 : 0;
    return n;
  }
};

// An active point hosted at level-0 pixel (u, v) of `host` with the pattern's host
// intensities and gradient weights; false if the pattern leaves the image.
bool MakeActivePoint(const FramePyramid& host, float u, float v, float idepth, int type,
                     ActivePoint* point);

struct Keyframe {
  int id = 0;        // keyframe counter (stable identity)
  int frame_id = 0;  // input frame index
  std::shared_ptr<const PreparedFrame> frame;

  SE3d cam_from_world_fej;  // linearization point (FEJ)
  AffineBrightness brightness_fej;
  Vec8d delta = Vec8d::Zero();  // state − linearization point
  bool gauge_prior = false;     // the segment's first keyframe: pose and brightness pinned

  float energy_threshold = kInitialFrameEnergyThreshold;
  std::vector<ActivePoint> points;
  // Hosted points moved into the prior, with their depth at that moment (they are part of
  // the map the keyframe leaves behind).
  std::vector<ActivePoint> marginalized_points;
  int num_marginalized_points = 0;  // hosted points moved into the prior
  int num_dropped_points = 0;       // hosted points removed
  bool flagged_for_marginalization = false;

  SE3d cam_from_world() const { return SE3d::Exp(delta.head<6>()) * cam_from_world_fej; }
  SE3d world_from_cam() const { return cam_from_world().Inverse(); }
  AffineBrightness brightness() const {
    return {brightness_fej.a + delta[6], brightness_fej.b + delta[7]};
  }
  double exposure() const { return frame->exposure; }
  // Moves the linearization point to the current state (δ = 0).
  void ResetLinearizationPoint() {
    const SE3d current = cam_from_world();
    const AffineBrightness b = brightness();
    cam_from_world_fej = current;
    brightness_fej = b;
    delta.setZero();
  }
};

}  // namespace mgso::odometry
