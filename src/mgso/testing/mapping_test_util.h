#pragma once
// Test fixtures of the mapper: odometry events built from a synthetic sequence (exact
// poses, depth and images), and small hand-made keyframes. Test-only (links mgso::synth).

#include <cmath>
#include <memory>
#include <vector>

#include "mgso/image/depth_map.h"
#include "mgso/odometry/odometry_events.h"
#include "mgso/synth/sequence.h"
#include "mgso/testing/synth_test_util.h"

namespace mgso::mapping::testing {

// A keyframe of the synthetic sequence: ground-truth pose, image and depth.
struct SyntheticKeyframe {
  int frame = 0;
  SE3d world_from_cam;
  std::shared_ptr<const ImageRgb8> rgb;
  ImageF depth;  // metres, 0 where invalid
};

struct SyntheticSequence {
  PinholeCamera camera;
  std::vector<SyntheticKeyframe> keyframes;
};

// Frames 0, step, 2·step, … (count of them) of the room at width × height, fast scene
// quality, clean camera.
inline SyntheticSequence MakeSyntheticSequence(int count, int step, int width = 160,
                                               int height = 120) {
  synth::SynthOptions options;
  options.scene = "room";
  options.width = width;
  options.height = height;
  options.frames = 300;
  options.seed = 3;
  options.quality = synth::testing::FastQuality();
  const synth::SequenceGenerator generator(options, synth::RenderCacheFromEnvironment());
  SyntheticSequence sequence;
  sequence.camera = generator.camera();
  for (int k = 0; k < count; ++k) {
    const synth::SynthFrame frame = generator.RenderFrame(k * step);
    sequence.keyframes.push_back({k * step, frame.world_from_cam,
                                  std::make_shared<const ImageRgb8>(frame.rgb), frame.depth});
  }
  return sequence;
}

using mgso::OnDepthEdge;  // image/depth_map.h

// Points on a grid of `stride` pixels (offset by `offset`) with their true inverse depth
// and colour, leaving out occlusion edges: an odometry's keyframe points without error.
inline std::vector<odometry::KeyframePoint> GridPoints(const SyntheticKeyframe& keyframe,
                                                       int stride, int offset = 0) {
  std::vector<odometry::KeyframePoint> points;
  const ImageRgb8& rgb = *keyframe.rgb;
  for (int y = offset; y < rgb.height(); y += stride) {
    for (int x = offset; x < rgb.width(); x += stride) {
      const float z = keyframe.depth(x, y);
      if (!(z > 0.05f) || OnDepthEdge(keyframe.depth, x, y)) continue;
      odometry::KeyframePoint p;
      p.u = static_cast<float>(x);
      p.v = static_cast<float>(y);
      p.idepth = 1.0f / z;
      p.idepth_hessian = 1000.0f;
      for (int c = 0; c < 3; ++c) p.rgb[static_cast<std::size_t>(c)] = rgb(x, y, c) / 255.0f;
      points.push_back(p);
    }
  }
  return points;
}

inline odometry::KeyframeEvent KeyframeEventOf(const SyntheticKeyframe& keyframe, int id,
                                               int segment,
                                               std::vector<odometry::KeyframePoint> points) {
  odometry::KeyframeEvent event;
  event.keyframe_id = id;
  event.frame_id = keyframe.frame;
  event.timestamp = keyframe.frame / 30.0;
  event.segment = segment;
  event.world_from_cam = keyframe.world_from_cam;
  event.rgb = keyframe.rgb;
  event.points = std::move(points);
  return event;
}

}  // namespace mgso::mapping::testing
