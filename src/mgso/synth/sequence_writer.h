#pragma once
// Writes a synthetic sequence to a folder in one of four dataset layouts, which MGSO's
// dataset readers (and the original tools) load:
//
//   tum      rgb/<t>.png, depth/<t>.png (16-bit, 5000 per metre), rgb.txt, depth.txt
//            ("timestamp path" lines after '#' comments), groundtruth.txt (TUM trajectory,
//            world_from_cam), camera.txt (DSO format: the exact pinhole, no undistortion).
//   dso      images/%05d.png, times.txt ("id timestamp exposure_ms"), camera.txt,
//            groundtruth.txt, depth/%05d.png (5000 per metre).
//   replica  results/frame%06d.jpg, results/depth%06d.png (16-bit, 6553.5 per metre),
//            traj.txt (a row-major 4×4 world_from_cam per line), camera.txt.
//   kitti    image_2/%06d.png, calib.txt (P0..P3 = K [I | 0]), times.txt (seconds),
//            poses.txt (a row-major 3×4 world_from_cam per line); no depth, no camera.txt.
//
// Every layout also holds synth_config.yaml (the effective options, seed included), and,
// when enabled, pcalib.txt (DSO's inverse response) and vignette.png (16-bit).
//
// Order of writing: synth_config.yaml first (it marks the folder as a synth output), then
// the images, then the calibration, the ground truth and last the index files (rgb.txt,
// depth.txt, times.txt, traj.txt): an interrupted run leaves a folder without its index,
// which the readers reject, and which a new run may overwrite.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "mgso/image/image.h"
#include "mgso/synth/render_cache.h"
#include "mgso/synth/synth_options.h"

namespace mgso::synth {

// TUM RGB-D's depth scale (and 6553.5 for Replica): value = round(scale · z).
inline constexpr double kTumDepthScale = 5000.0;
inline constexpr double kReplicaDepthScale = 6553.5;

// 16-bit depth: round(scale · z), 0 where z <= 0 or the value would not fit.
ImageU16 EncodeDepth(const ImageF& depth_m, double scale);

// Called after each frame is written: (frames done, total).
using ProgressCallback = std::function<void(int, int)>;

// Generates and writes the sequence. Throws InputError if `folder` exists, is not empty and
// is not a previous synth output (it has no synth_config.yaml), or on any write failure. A
// previous synth output is replaced: the files and folders a synth run writes are removed
// first, anything else is left alone.
// `cache` (optional, render_cache.h) keeps the scene's bake and the frames for the next run.
void WriteSequence(const std::filesystem::path& folder, const SynthOptions& options,
                   const ProgressCallback& progress = {},
                   std::shared_ptr<const RenderCache> cache = nullptr);

// The checks and clean-up WriteSequence does before writing (exposed for tests).
void PrepareOutputFolder(const std::filesystem::path& folder);

}  // namespace mgso::synth
