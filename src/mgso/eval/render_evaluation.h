#pragma once
// The paper's rendering protocol (`mgso eval render`, the report): the map is rendered at
// the estimated poses and compared with the input frames, every `every`-th frame of the
// dataset (every fifth in the paper, as other dense SLAM systems evaluate).
//
// - The map is a standard 3DGS .ply in the estimate's world; the pose of frame i is the
//   estimated world_from_cam whose timestamp is nearest the frame's, within
//   max_time_difference_s (frames without one, e.g. before initialization or while lost,
//   are counted and skipped).
// - The reference is the dataset's frame undistorted to the pinhole camera the odometry
//   tracks with (its calibration's output camera; no photometric correction, as the mapper
//   trains on the undistorted colour image), box-downscaled by 1/scale for maps trained at a
//   reduced resolution (the same 2×2 / 4×4 box means as `mgso train --scale`).
// - The render is clamped to [0, 1] and quantized to 8 bits (3DGS evaluates saved PNGs),
//   then PSNR, SSIM (image_metrics.h) and, with weights, LPIPS are measured.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mgso/eval/frame_exposure.h"
#include "mgso/eval/lpips.h"
#include "mgso/eval/trajectory_evaluation.h"
#include "mgso/io/dataset.h"
#include "mgso/splat/gaussians.h"
#include "mgso/splat/renderer.h"

namespace mgso::eval {

struct RenderEvalOptions {
  int every = 5;                         // frames with index % every == 0
  double scale = 1.0;                    // the map's image scale, 1/n (as mgso train --scale)
  double max_time_difference_s = 0.001;  // frame timestamp to estimated pose
  int first_frame = 0;
  int last_frame = -1;  // exclusive; −1: all
  splat::RenderOptions render;

  template <class V>
  void VisitFields(V&& v) {
    v("every", every);
    v("scale", scale);
    v("max_time_difference_s", max_time_difference_s);
    v("first_frame", first_frame);
    v("last_frame", last_frame);
    v("render", render);
  }
  void Validate() const;  // InputError naming "option render_eval.<field>"
  int factor() const;     // 1 / scale
};

struct FrameQuality {
  int index = 0;
  double timestamp = 0.0;
  std::string source;  // the frame's image file
  double psnr = 0.0;   // dB
  double ssim = 0.0;
  std::optional<double> lpips;
};

struct RenderEvaluation {
  std::vector<FrameQuality> frames;  // evaluated, in order
  int candidates = 0;                // frames on the stride
  int without_pose = 0;              // of them, with no estimated pose
  int width = 0;                     // evaluated image size
  int height = 0;
  int num_gaussians = 0;
  double psnr = 0.0;  // means over `frames`
  double ssim = 0.0;
  std::optional<double> lpips;  // absent without weights
  std::string lpips_note;       // the network used, or why LPIPS is absent
};

// Called for each evaluated frame with its render and reference (8-bit, same size).
using RenderFrameCallback =
    std::function<void(const FrameQuality&, const ImageRgb8& render, const ImageRgb8& reference)>;

// lpips may be null (LPIPS absent). With `exposures`, each render gets the exposure whose
// timestamp is nearest its frame's within max_time_difference_s (none: as rendered).
// Throws InputError naming the trajectory when no frame on the stride has an estimated
// pose, and the dataset's errors for unreadable frames.
RenderEvaluation EvaluateRenders(io::Dataset& dataset, const splat::Gaussians& map,
                                 const SegmentedTrajectory& trajectory,
                                 const RenderEvalOptions& options, const Lpips* lpips,
                                 const RenderFrameCallback& on_frame = {},
                                 const std::vector<FrameExposure>* exposures = nullptr);

// The box-downscaled image and camera (pixel centres at integer coordinates:
// c' = (c + ½)/f − ½, f' = f/factor); `mgso train --scale` trains on the same images.
ImageRgb8 BoxDownscale(const ImageRgb8& image, int factor);
PinholeCamera BoxDownscaleCamera(const PinholeCamera& camera, int factor);

// The render at `exposure`, clamped to [0, 1], ×255, rounded (3DGS evaluates saved 8-bit
// images).
ImageRgb8 QuantizeRender(const splat::RenderOutput& output, splat::ColourAffine exposure = {});

// Where a map's size is reported: bytes of the file (MB = 10⁶ bytes) and Gaussians (the
// PLY header's vertex count; the file is not otherwise read).
struct MapSize {
  std::uintmax_t bytes = 0;
  int gaussians = 0;
  double megabytes() const { return static_cast<double>(bytes) / 1e6; }
};
// InputError naming the file if it is missing or has no 'element vertex N' header line.
MapSize ReadMapSize(const std::filesystem::path& map_ply);

}  // namespace mgso::eval
