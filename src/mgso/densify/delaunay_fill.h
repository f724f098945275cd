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
// - Each accepted triangle is rasterised on a regular grid of spacing grid_spacing_px (level-0
//   pixels, grid point (i, j) at pixel (round(i·s), round(j·s))). A grid point is filled when
//   its pixel's |∇I| is below max_gradient (a flat region, where DSO's selector places no
//   points), when no input point lies in its grid cell (Chebyshev distance ≤ s/2), and when
//   no earlier triangle filled it (points on a shared edge go to the first triangle).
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
  int triangle = 0;  // index into DelaunayTriangles(points, backend) of the same input
  // In [0, 1]: (1 − L/max_edge_px) · (1 − (r − 1)/(max_depth_ratio − 1)), with L the
  // triangle's longest edge and r the ratio of its largest to smallest vertex inverse depth.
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
  // Fill only where |∇I| (intensity units, [0, 255]) is below this. 7 is DSO's
  // setting_minGradHistAdd, the floor of the pixel selector's threshold (block median of
  // |∇I| plus 7): below it no pixel is ever selected at level 0, so tracking cannot place a
  // point there and the interpolation is the only source.
  double max_gradient = 7.0;
  // Triangles with an edge longer than this (level-0 pixels) are rejected; 80 px is 1/8 of
  // a 640-pixel-wide image; scale it with the resolution.
  double max_edge_px = 80.0;
  // Triangles whose largest vertex inverse depth exceeds the smallest by more than this
  // factor span a depth discontinuity and are rejected.
  double max_depth_ratio = 1.25;
  // "opencv" or "cgal" (see TriangulationBackend); CGAL is faster and exact (bench).
  std::string backend = "cgal";
  // "mean" (the paper: mean of the vertex inverse depths) or "barycentric".
  std::string interpolation = "mean";

  template <typename V>
  void VisitFields(V&& v) {
    v("grid_spacing_px", grid_spacing_px);
    v("max_gradient", max_gradient);
    v("max_edge_px", max_edge_px);
    v("max_depth_ratio", max_depth_ratio);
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
