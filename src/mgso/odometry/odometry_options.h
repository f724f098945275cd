#pragma once
// Every setting of the odometry, with DSO's defaults (reference/dso.md); one tree of option
// groups (selection, tracker, keyframe, initializer, trace, activation, window).

#include <string>
#include <vector>

#include "mgso/odometry/affine_brightness.h"
#include "mgso/odometry/back_end/immature_point.h"
#include "mgso/odometry/back_end/window_optimizer.h"
#include "mgso/odometry/front_end/coarse_tracker.h"
#include "mgso/odometry/front_end/initializer.h"
#include "mgso/odometry/front_end/keyframe_policy.h"
#include "mgso/odometry/front_end/pixel_selector.h"
#include "mgso/util/options.h"

namespace mgso::odometry {

struct OdometryOptions {
  // calibrated, free, fixed, or auto (calibrated when the input has a photometric
  // calibration and exposure times, free otherwise).
  std::string photometric_mode = "auto";
  int point_density = 2000;     // active points in the window (setting_desiredPointDensity)
  int immature_density = 1500;  // new candidates per keyframe (setting_desiredImmatureDensity)
  int min_frames = 5;           // keyframes kept in the window at least (setting_minFrames)
  int max_frames = 7;           // window size before one is marginalized (setting_maxFrames)
  double min_points_remaining = 0.05;                    // setting_minPointsRemaining
  double max_log_affine_in_window = 0.7;                 // setting_maxLogAffFacInWindow
  double initial_activation_distance = 2.0;              // currentMinActDist at start
  int min_good_active_residuals = 3;                     // setting_minGoodActiveResForMarg
  int min_good_residuals_for_marginalization = 4;        // setting_minGoodResForMarg
  double min_idepth_hessian_for_marginalization = 50.0;  // setting_minIdepthH_marg
  // Window RMSE above which the initialization is deemed failed, at the 2nd, 3rd and 4th
  // keyframe of a segment (DSO's 20, 13, 9).
  std::vector<double> initialization_failure_rmse = {20.0, 13.0, 9.0};
  // Threaded (MGSO): while a keyframe asked for has not come back from the back end, the
  // tracker tracks against the older reference; once the keyframe rule's flow score against
  // it exceeds this, the tracker waits for the new reference instead of tracking ever
  // farther from the old one (a tracking loss costs a whole new segment). 0: never waits,
  // the default, as DSO's tracker, which only waits for a segment's first reference: on the
  // 2-core Xeon at 2 GHz, 3.0 made the tracker wait 4 times per default sequence (~120 ms
  // each, p95 latency 111-123 ms against 17-22 ms at 0, same ATE and segments).
  double wait_for_keyframe_flow_score = 0.0;
  // Threaded (MGSO): a new segment's first frames wait for the back end's first reference
  // (one window optimization of the two initial keyframes) instead of tracking against the
  // initializer's provisional one, as DSO's tracker does. Measured on the 45-frame 320×240
  // sequence of tests/run_command_test.cc: the frames tracked against the provisional
  // reference came out 0.1–0.55 m off (path 0.35 m, RMSE 14–19 against 3), ATE 11 % of
  // the path against 0.3 % offline; why the provisional reference fails there is open.
  bool wait_for_first_reference = true;
  // Threaded: the scheduling class of the densification's thread (point_stage.h):
  // normal, nice10, nice19 or idle (util/thread_priority.h), so that it takes the CPU time
  // the tracker and the window leave. Measured on the 2-core Xeon at 2 GHz (default
  // sequence, mgso run --realtime, two runs each): idle p95 latency 17-18 ms, in-stream
  // PSNR 24.0-24.5 dB (the mapper, also idle, shares the leftovers); nice10 18-22 ms,
  // 21.9-23.2 dB; same ATE.
  std::string point_thread_priority = "idle";

  PixelSelectorOptions selection;
  CoarseTrackerOptions tracker;
  KeyframePolicyOptions keyframe;
  InitializerOptions initializer;
  TraceOptions trace;
  ActivationOptions activation;
  WindowOptimizerOptions window;

  template <class V>
  void VisitFields(V&& v) {
    v("photometric_mode", photometric_mode);
    v("point_density", point_density);
    v("immature_density", immature_density);
    v("min_frames", min_frames);
    v("max_frames", max_frames);
    v("min_points_remaining", min_points_remaining);
    v("max_log_affine_in_window", max_log_affine_in_window);
    v("initial_activation_distance", initial_activation_distance);
    v("min_good_active_residuals", min_good_active_residuals);
    v("min_good_residuals_for_marginalization", min_good_residuals_for_marginalization);
    v("min_idepth_hessian_for_marginalization", min_idepth_hessian_for_marginalization);
    v("initialization_failure_rmse", initialization_failure_rmse);
    v("wait_for_keyframe_flow_score", wait_for_keyframe_flow_score);
    v("wait_for_first_reference", wait_for_first_reference);
    v("point_thread_priority", point_thread_priority);
    v("selection", selection);
    v("tracker", tracker);
    v("keyframe", keyframe);
    v("initializer", initializer);
    v("trace", trace);
    v("activation", activation);
    v("window", window);
  }
  void Validate() const;
};

// The photometric mode to use for an input.
PhotometricMode ResolvePhotometricMode(const std::string& option, bool calibrated_input);

}  // namespace mgso::odometry
