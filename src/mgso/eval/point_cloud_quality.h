#pragma once
// How good the keyframes' point clouds are, against ground-truth depth (synthetic sequences,
// RGB-D datasets): points per keyframe and median relative depth error per source, the
// interpolated points' error on planar regions, and coverage. What the bench and the tests
// report for each points.mode.
//
// Scale. A monocular run has its own scale per segment; it is the median over the
// odometry's own points (active and marginalized) of z_true / z_estimated, so that extra and
// interpolated points are judged on the tracking's scale, not fitted themselves.
//
// Definitions:
// - relative error of a point: |s·z − z_true| / z_true at its pixel, with s the segment's
//   scale (the map's error), and the same with s the keyframe's own scale (the median over
//   its active and marginalized points: the error of the keyframe's cloud in itself,
//   without the odometry's scale drift along the sequence); points at pixels without ground
//   truth (z_true ≤ 0) or on a depth edge (image/depth_map.h OnDepthEdge: the true depth
//   varies by more than 3 % in the 5×5 neighbourhood) are not counted;
// - planar: OnDepthPlane (image/depth_map.h: no depth edge, vanishing second differences of
//   the true inverse depth across the 5×5 neighbourhood);
// - coverage of a keyframe: the share of 16×16 pixel cells holding at least one point of
//   any source; reported as the mean over keyframes.

#include <array>
#include <map>
#include <string>
#include <vector>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/image/image.h"
#include "mgso/odometry/odometry_events.h"

namespace mgso::eval {

inline constexpr int kNumPointSources = 4;  // KeyframePoint::Source values

struct SourceQuality {
  long long points = 0;            // all points of this source
  long long evaluated = 0;         // with ground truth, off depth edges
  double per_keyframe = 0.0;       // points / keyframes
  double median_error = 0.0;       // relative, over the evaluated points
  long long planar_evaluated = 0;  // evaluated points on planar regions
  double planar_median_error = 0.0;
  // With each keyframe's own scale.
  double local_median_error = 0.0;
  double local_planar_median_error = 0.0;
};

struct PointCloudQuality {
  int keyframes = 0;
  std::array<SourceQuality, kNumPointSources> sources;  // by KeyframePoint::Source
  double points_per_keyframe = 0.0;                     // all sources
  double coverage = 0.0;                                // mean over keyframes, in [0, 1]
  std::map<int, double> scale;                          // per segment
};

class PointCloudQualityAccumulator {
 public:
  explicit PointCloudQualityAccumulator(PinholeCamera camera) : camera_(std::move(camera)) {}

  // A keyframe's final points and the true depth (metres, 0 unknown) of its frame, in the
  // odometry's (undistorted) camera. InvalidArgument if the depth image's size differs.
  void Add(const odometry::KeyframeFinalEvent& event, const ImageF& true_depth);
  PointCloudQuality Result() const;

 private:
  struct Sample {
    float z = 0;       // estimated depth (the run's scale)
    float z_true = 0;  // metres
    int segment = 0;
    int keyframe = 0;
    std::uint8_t source = 0;
    bool planar = false;
  };
  PinholeCamera camera_;
  std::vector<Sample> samples_;
  std::array<long long, kNumPointSources> counts_{};
  double coverage_sum_ = 0.0;
  int keyframes_ = 0;
};

// A fixed-width table of one or more labelled results (one row per mode and source).
std::string FormatPointCloudQuality(
    const std::vector<std::pair<std::string, PointCloudQuality>>& rows);

}  // namespace mgso::eval
