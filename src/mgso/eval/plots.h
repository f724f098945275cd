#pragma once
// The report's figures as images (OpenCV drawing; write them with WriteImage as PNG):
// line plots with axes, ticks and a legend; the trajectory against the aligned ground truth
// from above and from the side; renders beside the input frames with an error heat map.
// Labels are ASCII (OpenCV's Hershey fonts have no other glyphs).

#include <cstdint>
#include <string>
#include <vector>

#include "mgso/eval/trajectory_evaluation.h"
#include "mgso/image/image.h"

namespace mgso::eval {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

struct PlotSeries {
  std::string label;  // series with the same label share one legend entry
  std::vector<double> x;
  std::vector<double> y;
  Rgb color;
  int thickness = 2;
  bool markers = false;  // a dot per point instead of a polyline
};

struct PlotOptions {
  int width = 900;
  int height = 560;
  std::string title;
  std::string x_label;
  std::string y_label;
  bool equal_aspect = false;           // one scale for both axes (maps, trajectories)
  std::vector<double> vertical_lines;  // dashed markers at these x (e.g. segment starts)
};

ImageRgb8 LinePlot(const std::vector<PlotSeries>& series, const PlotOptions& options);

// The estimated positions after alignment (S·p_i, one polyline per segment) and the
// associated ground-truth positions q_i, projected on two principal axes of the ground truth
// (so that the views do not depend on which world axis is up): `top` uses the two
// directions of largest spread (the floor for a camera moving at roughly constant height),
// otherwise the largest and the smallest (a side view). Axes in metres, centred on the
// ground truth's mean.
ImageRgb8 PlotTrajectoryView(const TrajectoryEvaluation& evaluation, bool top);

// ATE e_i over time (seconds from the first pose), one series per segment.
ImageRgb8 PlotTranslationError(const TrajectoryEvaluation& evaluation);

// Per pixel |a − b| (mean over channels) on the inferno colour map, black at 0 and pale yellow at
// max_error (intensities in [0, 1]).
ImageRgb8 ErrorHeatMap(const ImageRgb8& a, const ImageRgb8& b, float max_error = 0.25f);

// input | render | heat map, under a caption line. InputError if the sizes differ.
ImageRgb8 RenderComparison(const ImageRgb8& input, const ImageRgb8& render,
                           const std::string& caption, float max_error = 0.25f);

}  // namespace mgso::eval
