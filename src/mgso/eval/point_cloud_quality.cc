#include "mgso/eval/point_cloud_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mgso/image/depth_map.h"
#include "mgso/util/error.h"

namespace mgso::eval {
namespace {

constexpr int kCell = 16;

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

void PointCloudQualityAccumulator::Add(const odometry::KeyframeFinalEvent& event,
                                       const ImageF& true_depth) {
  if (true_depth.width() != camera_.width || true_depth.height() != camera_.height) {
    throw InputError("point cloud quality",
                     "depth image of keyframe " + std::to_string(event.keyframe_id) + " is " +
                         std::to_string(true_depth.width()) + "x" +
                         std::to_string(true_depth.height()) + ", the camera " +
                         std::to_string(camera_.width) + "x" + std::to_string(camera_.height));
  }
  const int cells_x = (camera_.width + kCell - 1) / kCell;
  const int cells_y = (camera_.height + kCell - 1) / kCell;
  std::vector<bool> occupied(static_cast<std::size_t>(cells_x * cells_y), false);
  for (const odometry::KeyframePoint& p : event.points) {
    const auto source = static_cast<std::size_t>(p.source);
    if (source >= counts_.size() || !(p.idepth > 0.0f)) continue;
    ++counts_[source];
    const int x = static_cast<int>(std::lround(p.u));
    const int y = static_cast<int>(std::lround(p.v));
    if (x < 0 || y < 0 || x >= camera_.width || y >= camera_.height) continue;
    occupied[static_cast<std::size_t>((y / kCell) * cells_x + x / kCell)] = true;
    const float z_true = true_depth(x, y);
    if (!(z_true > 0.0f) || OnDepthEdge(true_depth, x, y)) continue;
    samples_.push_back({1.0f / p.idepth, z_true, event.segment, event.keyframe_id,
                        static_cast<std::uint8_t>(source), OnDepthPlane(true_depth, x, y)});
  }
  coverage_sum_ += static_cast<double>(std::count(occupied.begin(), occupied.end(), true)) /
                   static_cast<double>(occupied.size());
  ++keyframes_;
}

PointCloudQuality PointCloudQualityAccumulator::Result() const {
  PointCloudQuality q;
  q.keyframes = keyframes_;
  if (keyframes_ == 0) return q;
  q.coverage = coverage_sum_ / keyframes_;
  // Scale per segment from the odometry's own points.
  std::map<int, std::vector<double>> ratios, keyframe_ratios;
  for (const Sample& s : samples_) {
    if (s.source > 1) continue;
    ratios[s.segment].push_back(double{s.z_true} / double{s.z});
    keyframe_ratios[s.keyframe].push_back(double{s.z_true} / double{s.z});
  }
  for (const auto& [segment, r] : ratios) q.scale[segment] = Median(r);
  std::map<int, double> keyframe_scale;
  for (const auto& [keyframe, r] : keyframe_ratios) keyframe_scale[keyframe] = Median(r);
  std::array<std::vector<double>, kNumPointSources> errors, planar, local, local_planar;
  for (const Sample& s : samples_) {
    const auto it = q.scale.find(s.segment);
    const auto kf = keyframe_scale.find(s.keyframe);
    if (it == q.scale.end() || kf == keyframe_scale.end()) continue;
    const double z_true = s.z_true;
    const double e = std::abs(it->second * double{s.z} - z_true) / z_true;
    const double e_local = std::abs(kf->second * double{s.z} - z_true) / z_true;
    errors[s.source].push_back(e);
    local[s.source].push_back(e_local);
    if (s.planar) {
      planar[s.source].push_back(e);
      local_planar[s.source].push_back(e_local);
    }
  }
  long long total = 0;
  for (int k = 0; k < kNumPointSources; ++k) {
    SourceQuality& sq = q.sources[k];
    sq.points = counts_[k];
    total += counts_[k];
    sq.per_keyframe = static_cast<double>(counts_[k]) / keyframes_;
    sq.evaluated = static_cast<long long>(errors[k].size());
    sq.median_error = Median(errors[k]);
    sq.planar_evaluated = static_cast<long long>(planar[k].size());
    sq.planar_median_error = Median(planar[k]);
    sq.local_median_error = Median(local[k]);
    sq.local_planar_median_error = Median(local_planar[k]);
  }
  q.points_per_keyframe = static_cast<double>(total) / keyframes_;
  return q;
}

std::string FormatPointCloudQuality(
    const std::vector<std::pair<std::string, PointCloudQuality>>& rows) {
  static constexpr const char* kNames[kNumPointSources] = {"active", "marginalized", "extra",
                                                           "interpolated"};
  std::string out =
      "| run | keyframes | points/kf | coverage | source | points/kf | median depth error | "
      "on planes | keyframe scale | on planes |\n|---|---|---|---|---|---|---|---|---|---|\n";
  char line[256];
  for (const auto& [label, q] : rows) {
    for (int k = 0; k < kNumPointSources; ++k) {
      const SourceQuality& s = q.sources[k];
      if (s.points == 0) continue;
      std::snprintf(
          line, sizeof(line),
          "| %s | %d | %.0f | %.1f %% | %s | %.0f | %.2f %% | %.2f %% | %.2f %% | %.2f %% |\n",
          label.c_str(), q.keyframes, q.points_per_keyframe, 100.0 * q.coverage, kNames[k],
          s.per_keyframe, 100.0 * s.median_error, 100.0 * s.planar_median_error,
          100.0 * s.local_median_error, 100.0 * s.local_planar_median_error);
      out += line;
    }
  }
  return out;
}

}  // namespace mgso::eval
