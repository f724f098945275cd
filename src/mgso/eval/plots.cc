#include "mgso/eval/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "mgso/eval/image_metrics.h"
#include "mgso/image/opencv_bridge.h"

namespace mgso::eval {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.5;
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kAxis(90, 90, 90);
constexpr Rgb kGroundTruthColor{120, 120, 120};
// Segment colours (matplotlib's tab10, without grey).
constexpr Rgb kPalette[] = {{31, 119, 180},  {214, 39, 40}, {44, 160, 44},   {255, 127, 14},
                            {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {23, 190, 207}};

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(hi >= lo); }
  double span() const { return hi - lo; }
  // A range with room: never zero-width, 4 % margin on each side.
  void Pad() {
    if (empty()) {
      lo = 0.0;
      hi = 1.0;
    }
    if (span() <= 0.0) {
      const double d = std::max(1e-6, 0.05 * std::abs(lo));
      lo -= d;
      hi += d;
    }
    const double m = 0.04 * span();
    lo -= m;
    hi += m;
  }
};

// The 1-2-5 step giving about `target` ticks over the span.
double NiceStep(double span, int target) {
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0, 10.0}) {
    if (f * magnitude >= raw) return f * magnitude;
  }
  return 10.0 * magnitude;
}

std::string TickLabel(double v, double step) {
  if (std::abs(v) < 1e-9 * step) v = 0.0;
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g", v);
  return text;
}

void PutText(cv::Mat& image, const std::string& text, cv::Point at, double scale = kTextScale,
             const cv::Scalar& color = kBlack, int thickness = 1) {
  cv::putText(image, text, at, kFont, scale, color, thickness, cv::LINE_AA);
}

int TextWidth(const std::string& text, double scale = kTextScale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, 1, &baseline).width;
}

void DashedVerticalLine(cv::Mat& image, int x, int y0, int y1, const cv::Scalar& color) {
  for (int y = y0; y < y1; y += 10) cv::line(image, {x, y}, {x, std::min(y + 5, y1)}, color, 1);
}

ImageRgb8 ToRgbImage(const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return FromCvMat<std::uint8_t, 3>(rgb);
}

// Maps data coordinates to pixels of the plot area.
struct Frame {
  cv::Rect area;
  Range x;
  Range y;
  cv::Point ToPixel(double vx, double vy) const {
    const double px = area.x + (vx - x.lo) / x.span() * area.width;
    const double py = area.y + area.height - (vy - y.lo) / y.span() * area.height;
    return {static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py))};
  }
};

Frame MakeFrame(const std::vector<PlotSeries>& series, const PlotOptions& options) {
  Frame f;
  f.area = cv::Rect(78, 56, options.width - 78 - 24, options.height - 56 - 54);
  for (const PlotSeries& s : series) {
    for (double v : s.x) f.x.Add(v);
    for (double v : s.y) f.y.Add(v);
  }
  for (double v : options.vertical_lines) f.x.Add(v);
  f.x.Pad();
  f.y.Pad();
  if (options.equal_aspect) {
    // Grow the range that is tighter so that a metre is the same number of pixels on both.
    const double per_px = std::max(f.x.span() / f.area.width, f.y.span() / f.area.height);
    const double cx = 0.5 * (f.x.lo + f.x.hi);
    const double cy = 0.5 * (f.y.lo + f.y.hi);
    f.x = {cx - 0.5 * per_px * f.area.width, cx + 0.5 * per_px * f.area.width};
    f.y = {cy - 0.5 * per_px * f.area.height, cy + 0.5 * per_px * f.area.height};
  }
  return f;
}

void DrawAxes(cv::Mat& image, const Frame& f, const PlotOptions& options) {
  const double sx = NiceStep(f.x.span(), 8);
  for (double v = std::ceil(f.x.lo / sx) * sx; v <= f.x.hi; v += sx) {
    const cv::Point p = f.ToPixel(v, f.y.lo);
    cv::line(image, {p.x, f.area.y}, {p.x, f.area.y + f.area.height}, kGrid, 1);
    const std::string label = TickLabel(v, sx);
    PutText(image, label, {p.x - TextWidth(label) / 2, f.area.y + f.area.height + 18});
  }
  const double sy = NiceStep(f.y.span(), 6);
  for (double v = std::ceil(f.y.lo / sy) * sy; v <= f.y.hi; v += sy) {
    const cv::Point p = f.ToPixel(f.x.lo, v);
    cv::line(image, {f.area.x, p.y}, {f.area.x + f.area.width, p.y}, kGrid, 1);
    const std::string label = TickLabel(v, sy);
    PutText(image, label, {f.area.x - 6 - TextWidth(label), p.y + 5});
  }
  cv::rectangle(image, f.area, kAxis, 1);
  PutText(image, options.title, {(options.width - TextWidth(options.title, 0.6)) / 2, 24}, 0.6,
          kBlack, 1);
  PutText(image, options.x_label,
          {f.area.x + (f.area.width - TextWidth(options.x_label)) / 2, options.height - 12});
  PutText(image, options.y_label, {8, f.area.y - 8});
}

void DrawSeries(cv::Mat& image, const Frame& f, const PlotSeries& s) {
  std::vector<cv::Point> points;
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) points.push_back(f.ToPixel(s.x[i], s.y[i]));
  }
  if (s.markers || points.size() == 1) {
    for (const cv::Point& p : points)
      cv::circle(image, p, s.thickness + 1, Bgr(s.color), -1, cv::LINE_AA);
  } else if (!points.empty()) {
    cv::polylines(image, points, false, Bgr(s.color), s.thickness, cv::LINE_AA);
  }
}

void DrawLegend(cv::Mat& image, const Frame& f, const std::vector<PlotSeries>& series) {
  std::vector<const PlotSeries*> entries;
  for (const PlotSeries& s : series) {
    if (s.label.empty()) continue;
    const bool seen = std::any_of(entries.begin(), entries.end(),
                                  [&](const PlotSeries* e) { return e->label == s.label; });
    if (!seen) entries.push_back(&s);
  }
  if (entries.empty()) return;
  int width = 0;
  for (const PlotSeries* e : entries) width = std::max(width, TextWidth(e->label));
  const cv::Rect box(f.area.x + f.area.width - width - 48, f.area.y + 6, width + 42,
                     static_cast<int>(entries.size()) * 20 + 8);
  cv::rectangle(image, box, cv::Scalar(255, 255, 255), -1);
  cv::rectangle(image, box, kAxis, 1);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const int y = box.y + 16 + 20 * static_cast<int>(k);
    cv::line(image, {box.x + 6, y - 4}, {box.x + 28, y - 4}, Bgr(entries[k]->color), 2,
             cv::LINE_AA);
    PutText(image, entries[k]->label, {box.x + 34, y});
  }
}

// Principal directions of the points, by decreasing spread (columns).
Eigen::Matrix3d PrincipalAxes(const std::vector<Vec3d>& points, Vec3d* mean) {
  *mean = Vec3d::Zero();
  for (const Vec3d& p : points) *mean += p / static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3d& p : points) cov += (p - *mean) * (p - *mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  Eigen::Matrix3d axes = solver.eigenvectors().rowwise().reverse();  // decreasing eigenvalues
  // Deterministic signs: each axis points along the world axis it is closest to.
  for (int k = 0; k < 3; ++k) {
    Eigen::Index largest = 0;
    axes.col(k).cwiseAbs().maxCoeff(&largest);
    if (axes(largest, k) < 0) axes.col(k) = -axes.col(k);
  }
  return axes;
}

// Length unit for an error magnitude: the report reads best in mm for mm-level errors.
void ErrorUnit(double max_error, double* scale, std::string* unit) {
  if (max_error < 0.01) {
    *scale = 1e3;
    *unit = "mm";
  } else if (max_error < 1.0) {
    *scale = 1e2;
    *unit = "cm";
  } else {
    *scale = 1.0;
    *unit = "m";
  }
}

}  // namespace

ImageRgb8 LinePlot(const std::vector<PlotSeries>& series, const PlotOptions& options) {
  cv::Mat image(options.height, options.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const Frame f = MakeFrame(series, options);
  DrawAxes(image, f, options);
  for (double v : options.vertical_lines) {
    DashedVerticalLine(image, f.ToPixel(v, 0).x, f.area.y, f.area.y + f.area.height, kAxis);
  }
  cv::Mat plot = image(f.area);
  Frame local = f;
  local.area = cv::Rect(0, 0, f.area.width, f.area.height);
  for (const PlotSeries& s : series) DrawSeries(plot, local, s);  // clipped to the area
  DrawLegend(image, f, series);
  return ToRgbImage(image);
}

ImageRgb8 PlotTrajectoryView(const TrajectoryEvaluation& evaluation, bool top) {
  std::vector<Vec3d> reference;
  for (const SegmentEvaluation& s : evaluation.segments) {
    for (const PosePair& p : s.pairs) reference.push_back(p.reference.translation());
  }
  Vec3d mean;
  const Eigen::Matrix3d axes = PrincipalAxes(reference, &mean);
  const int horizontal = 0;
  const int vertical = top ? 1 : 2;
  std::vector<PlotSeries> series;
  for (std::size_t k = 0; k < evaluation.segments.size(); ++k) {
    const SegmentEvaluation& s = evaluation.segments[k];
    PlotSeries gt{"ground truth", {}, {}, kGroundTruthColor, 2, false};
    PlotSeries est{"estimate (" + evaluation.alignment + ")", {}, {}, kPalette[0], 2, false};
    if (evaluation.segments.size() > 1) {
      est.label = "segment " + std::to_string(s.segment);
      est.color = kPalette[k % std::size(kPalette)];
    }
    for (const PosePair& p : s.pairs) {
      const Vec3d q = axes.transpose() * (p.reference.translation() - mean);
      const Vec3d e = axes.transpose() * (s.ate.alignment * p.estimated.translation() - mean);
      gt.x.push_back(q[horizontal]);
      gt.y.push_back(q[vertical]);
      est.x.push_back(e[horizontal]);
      est.y.push_back(e[vertical]);
    }
    series.push_back(std::move(gt));
    series.push_back(std::move(est));
  }
  PlotOptions options;
  options.width = 700;
  options.height = top ? 620 : 420;
  options.equal_aspect = true;
  options.title = top ? "Trajectory, top view" : "Trajectory, side view";
  options.x_label = "principal axis 1 of the ground truth [m]";
  options.y_label = top ? "principal axis 2 [m]" : "principal axis 3 [m]";
  return LinePlot(series, options);
}

ImageRgb8 PlotTranslationError(const TrajectoryEvaluation& evaluation) {
  double t0 = std::numeric_limits<double>::infinity();
  for (const SegmentEvaluation& s : evaluation.segments) {
    if (!s.pairs.empty()) t0 = std::min(t0, s.pairs.front().timestamp);
  }
  double scale = 1.0;
  std::string unit;
  ErrorUnit(evaluation.ate.max, &scale, &unit);
  std::vector<PlotSeries> series;
  PlotOptions options;
  for (std::size_t k = 0; k < evaluation.segments.size(); ++k) {
    const SegmentEvaluation& s = evaluation.segments[k];
    PlotSeries line{evaluation.segments.size() > 1 ? "segment " + std::to_string(s.segment) : "",
                    {},
                    {},
                    kPalette[k % std::size(kPalette)],
                    2,
                    false};
    for (std::size_t i = 0; i < s.pairs.size(); ++i) {
      line.x.push_back(s.pairs[i].timestamp - t0);
      line.y.push_back(scale * s.ate.errors[i]);
    }
    if (k > 0 && !line.x.empty()) options.vertical_lines.push_back(line.x.front());
    series.push_back(std::move(line));
  }
  char title[160];
  std::snprintf(title, sizeof(title), "Translation error after %s alignment (ATE RMSE %.3g %s)",
                evaluation.alignment.c_str(), scale * evaluation.ate.rmse, unit.c_str());
  options.title = title;
  options.x_label = "time [s]";
  options.y_label = "error [" + unit + "]";
  return LinePlot(series, options);
}

ImageRgb8 ErrorHeatMap(const ImageRgb8& a, const ImageRgb8& b, float max_error) {
  const ImageF error = AbsoluteErrorMap(a, b);
  cv::Mat levels(error.height(), error.width(), CV_8UC1);
  for (int y = 0; y < error.height(); ++y) {
    for (int x = 0; x < error.width(); ++x) {
      levels.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(
          std::lround(255.0f * std::clamp(error(x, y) / max_error, 0.0f, 1.0f)));
    }
  }
  cv::Mat colored;
  cv::applyColorMap(levels, colored, cv::COLORMAP_INFERNO);
  return ToRgbImage(colored);
}

ImageRgb8 RenderComparison(const ImageRgb8& input, const ImageRgb8& render,
                           const std::string& caption, float max_error) {
  RequireSameSize(input, render, "input frame", "render");
  const int w = input.width();
  const int h = input.height();
  constexpr int kCaption = 44;  // two text lines: the caption, then the panel labels
  cv::Mat out(h + kCaption, 3 * w, CV_8UC3, cv::Scalar(255, 255, 255));
  const ImageRgb8 heat = ErrorHeatMap(input, render, max_error);
  const ImageRgb8* panels[3] = {&input, &render, &heat};
  for (int k = 0; k < 3; ++k) {
    cv::Mat bgr;
    cv::cvtColor(AsCvMat(*panels[k]), bgr, cv::COLOR_RGB2BGR);
    bgr.copyTo(out(cv::Rect(k * w, kCaption, w, h)));
  }
  char scale[64];
  std::snprintf(scale, sizeof(scale), "|error|, brightest = %.2f", static_cast<double>(max_error));
  const std::string labels[3] = {"input", "render", scale};
  PutText(out, caption, {6, 18});
  for (int k = 0; k < 3; ++k) PutText(out, labels[k], {k * w + 6, 38});
  return ToRgbImage(out);
}

}  // namespace mgso::eval
