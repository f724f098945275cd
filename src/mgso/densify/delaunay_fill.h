#pragma once
// Delaunay interpolation of a keyframe's point cloud (MGSO paper, SLAM module: "we
// implemented an interpolation method that estimates point locations in low-gradient regions
// based on nearby tracked pixels ... Delaunay triangulation ... using tracked pixels as
// vertices. The depth of each interpolated point is calculated as the average depth of the
// triangle's vertices").
//
// Method:
// - The valid input pixels (finite position, finite inverse depth > 0; exact duplicates of a
//   position keep the first) are triangulated in the image plane.
// - A triangle is rejected when an edge is longer than max_edge_px (it bridges an untracked
//   gap too wide to trust) or when its vertex inverse depths differ by more than the ratio
//   max_depth_ratio (it spans a depth discontinuity, where the surface is not one plane).
// - Border anchors (optional, on by default) extend the triangulation to the image edge.
// - Each accepted triangle is rasterised on a regular grid of spacing grid_spacing_px (level-0
//   pixels, grid point (i, j) at pixel (round(i·s), round(j·s))). A grid point is filled when
//   its pixel's |∇I| is below the selector's threshold (see max_gradient: where DSO's selector
//   places no points), when no input point lies in its grid cell (Chebyshev distance ≤ s/2), and
//   when no earlier triangle filled it (points on a shared edge go to the first triangle).
// - Its inverse depth is the mean of the three vertex inverse depths (the paper's choice,
//   in inverse depth as DSO's points carry it), or optionally the barycentric interpolation,
//   which is exact on planes: a plane's inverse depth is affine in pixel coordinates.
//
// Output order is deterministic: triangles in DelaunayTriangles' canonical order, and within
// a triangle the grid points in row-major order.

#include <array>
#include <string>
#include <vector>

#include "mgso/image/image.h"

namespace mgso::densify {

// A keyframe pixel with depth: an active or extra point of the keyframe.
struct DepthPixel {
  float u = 0;       // level-0 column
  float v = 0;       // level-0 row
  float idepth = 0;  // inverse depth (1/m or the map's scale); ≤ 0 or non-finite: ignored
};

struct InterpolatedPoint {
  float u = 0;       // level-0 column (a pixel centre)
  float v = 0;       // level-0 row
  float idepth = 0;  // interpolated inverse depth
  // Index into DelaunayTriangles(WithBorderAnchors(points, …), backend) of the same input.
  int triangle = 0;
  // In [0, 1]: (1 − L/max_edge_px) · (1 − (r − 1)/(max_depth_ratio − 1)), with L the
  // triangle's longest edge and r the ratio of its largest to smallest vertex inverse depth,
  // halved for triangles with a border anchor.
  // Small, fronto-parallel triangles are where the mean is closest to the true depth; long
  // edges and steep depth slopes are where it is furthest off.
  float confidence = 0;
};

enum class TriangulationBackend {
  kOpenCv,  // cv::Subdiv2D (floating-point predicates, bounding super-triangle)
  kCgal,    // CGAL::Delaunay_triangulation_2 with exact predicates (EPICK)
};

struct DelaunayFillOptions {
  // Spacing of the fill grid, level-0 pixels.
  double grid_spacing_px = 4.0;
  // Fill only where |∇I| (intensity units, [0, 255]) is below this, added to the median |∇I|
  // of the pixel's 32×32 block (averaged over the 3×3 neighbouring blocks) when
  // block_relative_gradient is set. That is DSO's pixel selector threshold (block median
  // plus setting_minGradHistAdd = 7): below it no pixel is selected at level 0, so tracking
  // cannot place a point there and the interpolation is the only source. Absolute (7 alone)
  // leaves out weakly textured surfaces (carpet, wood) whose selected points did not converge.
  double max_gradient = 7.0;
  bool block_relative_gradient = true;
  // Triangles with an edge longer than this (level-0 pixels) are rejected; 400 px is 5/8 of
  // a 640-pixel-wide image (scale it with the resolution): wide enough to span the blank
  // walls of a room, which the barycentric interpolation fills exactly when they are planar.
  // With the paper's mean rule, keep triangles small (80 px) instead.
  double max_edge_px = 400.0;
  // Triangles whose largest vertex inverse depth exceeds the smallest by more than this
  // factor span a depth discontinuity and are rejected (a slanted floor's triangles reach
  // ×1.3–1.5 without one; with the mean rule use 1.25).
  double max_depth_ratio = 1.5;
  // Anchors along the image border, this far apart (level-0 pixels; 0: none), extend the
  // triangulation from the points' convex hull to the image edge: untextured walls and
  // ceilings reaching the border have no tracked pixel near it. Each anchor takes the
  // inverse depth of the plane fitted to its 12 nearest input points (within max_edge_px,
  // else there is no anchor; the nearest point's when the fit is poor), and
  // its triangles pass the same tests; their points have half the confidence.
  double border_anchor_spacing_px = 40.0;
  // "opencv" or "cgal" (see TriangulationBackend); CGAL is faster and exact (bench).
  std::string backend = "cgal";
  // "barycentric" (exact on planes: a plane's inverse depth is affine in the pixel
  // coordinates) or "mean" (the paper: the mean of the vertex inverse depths, constant per
  // triangle, which is off by up to half the depth spread on slanted surfaces; the paper's
  // setting is mean with max_edge_px 80, max_depth_ratio 1.25, no border anchors and
  // absolute gradients).
  std::string interpolation = "barycentric";

  template <typename V>
  void VisitFields(V&& v) {
    v("grid_spacing_px", grid_spacing_px);
    v("max_gradient", max_gradient);
    v("block_relative_gradient", block_relative_gradient);
    v("max_edge_px", max_edge_px);
    v("max_depth_ratio", max_depth_ratio);
    v("border_anchor_spacing_px", border_anchor_spacing_px);
    v("backend", backend);
    v("interpolation", interpolation);
  }
  // Throws InputError naming "points.delaunay.<field>".
  void Validate() const;
  // The backend named by `backend` (Validate first).
  TriangulationBackend Backend() const;
};

// Vertex indices into the input vector, ordered so that the smallest comes first and the
// orientation (b − a) × (c − a) is positive in (u, v).
using Triangle = std::array<int, 3>;

// The Delaunay triangulation of the valid points (see above), sorted lexicographically. Fewer
// than three distinct points, or all collinear: no triangles. With cocircular points (common
// on the integer pixel grid) the triangulation is not unique and the backends may choose
// different diagonals. On generic input both give the same triangles (cv::Subdiv2D's
// super-triangle is pushed far out so that it does not cut off thin hull triangles).
std::vector<Triangle> DelaunayTriangles(const std::vector<DepthPixel>& points,
                                        TriangulationBackend backend);

// `points` followed by the border anchors (DelaunayFillOptions::border_anchor_spacing_px):
// image-border pixels at that spacing (corners included), each with the inverse depth
// extrapolated from the plane of its nearest valid points. Validates the options.
std::vector<DepthPixel> WithBorderAnchors(const std::vector<DepthPixel>& points, int width,
                                          int height, const DelaunayFillOptions& options);

// Counts of one DelaunayFill call, for logs and tests.
struct DelaunayFillStats {
  int triangles = 0;             // all Delaunay triangles
  int rejected_long_edge = 0;    // edge longer than max_edge_px
  int rejected_depth_ratio = 0;  // vertex inverse depths beyond max_depth_ratio
  int skipped_gradient = 0;      // grid points inside accepted triangles with |∇I| too high
  int skipped_occupied = 0;      // grid points holding an input point or filled already
};

// Interpolated points in the low-gradient regions between `points`. `level0` is level 0 of
// the keyframe's FramePyramid (I, ∂I/∂x, ∂I/∂y). Validates the options (InputError).
std::vector<InterpolatedPoint> DelaunayFill(const std::vector<DepthPixel>& points,
                                            const ImageGradF& level0,
                                            const DelaunayFillOptions& options,
                                            DelaunayFillStats* stats = nullptr);

}  // namespace mgso::densify
