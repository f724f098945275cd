#include "mgso/densify/delaunay_fill.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>

#include <opencv2/imgproc.hpp>

// CGAL's headers trip the project's strict warnings (shadowed names, float promotions and
// unused parameters inside CGAL and Boost); they are not ours to fix, so they are silenced
// for these includes only. CGAL is included in this file alone (compile time).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wpedantic"
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#pragma GCC diagnostic pop

#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::densify {

void DelaunayFillOptions::Validate() const {
  Require(std::isfinite(grid_spacing_px) && grid_spacing_px >= 1.0,
          "points.delaunay.grid_spacing_px", "must be at least 1 pixel");
  Require(std::isfinite(max_gradient) && max_gradient > 0.0, "points.delaunay.max_gradient",
          "must be positive");
  Require(std::isfinite(max_edge_px) && max_edge_px > 0.0, "points.delaunay.max_edge_px",
          "must be positive");
  Require(std::isfinite(max_depth_ratio) && max_depth_ratio >= 1.0,
          "points.delaunay.max_depth_ratio", "must be at least 1");
  Require(std::isfinite(border_anchor_spacing_px) &&
              (border_anchor_spacing_px == 0.0 || border_anchor_spacing_px >= 4.0),
          "points.delaunay.border_anchor_spacing_px", "must be 0 (off) or at least 4 pixels");
  Require(backend == "opencv" || backend == "cgal", "points.delaunay.backend",
          "must be \"opencv\" or \"cgal\", not \"" + backend + "\"");
  Require(interpolation == "mean" || interpolation == "barycentric",
          "points.delaunay.interpolation",
          "must be \"mean\" or \"barycentric\", not \"" + interpolation + "\"");
}

TriangulationBackend DelaunayFillOptions::Backend() const {
  return backend == "opencv" ? TriangulationBackend::kOpenCv : TriangulationBackend::kCgal;
}

namespace {

bool IsValid(const DepthPixel& p) {
  return std::isfinite(p.u) && std::isfinite(p.v) && std::isfinite(p.idepth) && p.idepth > 0;
}

// Indices of the valid points, in input order, without exact duplicates of a position (the
// first occurrence stays): both backends then see the same vertex set.
std::vector<int> DistinctValidPoints(const std::vector<DepthPixel>& points) {
  std::vector<int> order;
  order.reserve(points.size());
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (IsValid(points[i])) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const DepthPixel& pa = points[a];
    const DepthPixel& pb = points[b];
    if (pa.u != pb.u) return pa.u < pb.u;
    if (pa.v != pb.v) return pa.v < pb.v;
    return a < b;
  });
  const auto same_position = [&](int a, int b) {
    return points[a].u == points[b].u && points[a].v == points[b].v;
  };
  order.erase(std::unique(order.begin(), order.end(), same_position), order.end());
  std::sort(order.begin(), order.end());
  return order;
}

double Cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

// (b − a) × (c − a) in double: exact for pixel coordinates below 2^24.
double Orientation(const DepthPixel& a, const DepthPixel& b, const DepthPixel& c) {
  const double au = a.u, av = a.v, bu = b.u, bv = b.v, cu = c.u, cv = c.v;
  return Cross(bu - au, bv - av, cu - au, cv - av);
}

// Smallest index first, positive orientation: one spelling per triangle, for sorting and
// comparing backends.
Triangle Canonical(Triangle t, const std::vector<DepthPixel>& points) {
  if (Orientation(points[t[0]], points[t[1]], points[t[2]]) < 0) std::swap(t[1], t[2]);
  const int first = static_cast<int>(std::min_element(t.begin(), t.end()) - t.begin());
  std::rotate(t.begin(), t.begin() + first, t.end());
  return t;
}

// cv::Subdiv2D with access to its quad-edge store, so that triangles come out as vertex ids
// (getTriangleList gives only coordinates) and freed edges are skipped.
class IndexedSubdiv2D : public cv::Subdiv2D {
 public:
  using cv::Subdiv2D::Subdiv2D;

  // Calls emit(a, b, c) with the vertex ids of each triangle of inserted vertices (the
  // super-triangle's vertices 1–3 left out), once per triangle; as getTriangleList.
  template <typename Emit>
  void ForEachTriangle(int first_vertex, Emit&& emit) const {
    const int total = static_cast<int>(qedges.size()) * 4;
    std::vector<std::uint8_t> visited(total, 0);
    for (int e = 4; e < total; e += 2) {
      if (visited[e] || qedges[e >> 2].next[0] <= 0) continue;  // seen, or a freed edge
      const int eb = getEdge(e, NEXT_AROUND_LEFT);
      const int ec = getEdge(eb, NEXT_AROUND_LEFT);
      const int a = edgeOrg(e);
      const int b = edgeOrg(eb);
      const int c = edgeOrg(ec);
      if (a < first_vertex || b < first_vertex || c < first_vertex) continue;
      visited[e] = visited[eb] = visited[ec] = 1;
      emit(a, b, c);
    }
  }
};

std::vector<Triangle> TriangulateOpenCv(const std::vector<DepthPixel>& points,
                                        const std::vector<int>& vertices) {
  float min_u = points[vertices[0]].u, max_u = min_u;
  float min_v = points[vertices[0]].v, max_v = min_v;
  for (int i : vertices) {
    min_u = std::min(min_u, points[i].u);
    max_u = std::max(max_u, points[i].u);
    min_v = std::min(min_v, points[i].v);
    max_v = std::max(max_v, points[i].v);
  }
  // Subdiv2D needs every point strictly inside its rectangle, and puts its super-triangle's
  // vertices 3 rectangle sizes away: near enough to cut off thin Delaunay triangles on the
  // convex hull (17 of 3977 for 2000 random points in 640×480). A rectangle 100 extents
  // wider leaves none there (measured), while coordinates stay far below float precision
  // limits (~10^5 px, a float's step there is 1/128 px, only the far vertices live there).
  constexpr float kHullMargin = 100.0f;
  const float margin = 1.0f + kHullMargin * std::max(max_u - min_u, max_v - min_v);
  const int x0 = static_cast<int>(std::floor(min_u - margin));
  const int y0 = static_cast<int>(std::floor(min_v - margin));
  const cv::Rect rect(x0, y0, static_cast<int>(std::ceil(max_u + margin)) + 1 - x0,
                      static_cast<int>(std::ceil(max_v + margin)) + 1 - y0);
  IndexedSubdiv2D subdiv(rect);
  constexpr int kFirstVertex = 4;  // id 0 is unused, 1–3 are the super-triangle
  std::vector<int> point_of_vertex;
  point_of_vertex.reserve(vertices.size() + kFirstVertex);
  point_of_vertex.assign(kFirstVertex, -1);
  for (int i : vertices) {
    const int id = subdiv.insert(cv::Point2f(points[i].u, points[i].v));
    // A point Subdiv2D finds on an existing vertex (within its tolerance) returns that id.
    if (id >= static_cast<int>(point_of_vertex.size())) point_of_vertex.resize(id + 1, -1);
    if (point_of_vertex[id] < 0) point_of_vertex[id] = i;
  }
  std::vector<Triangle> triangles;
  triangles.reserve(2 * vertices.size());
  subdiv.ForEachTriangle(kFirstVertex, [&](int a, int b, int c) {
    triangles.push_back({point_of_vertex[a], point_of_vertex[b], point_of_vertex[c]});
  });
  return triangles;
}

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using DataStructure = CGAL::Triangulation_data_structure_2<VertexBase>;
using CgalDelaunay = CGAL::Delaunay_triangulation_2<Kernel, DataStructure>;

std::vector<Triangle> TriangulateCgal(const std::vector<DepthPixel>& points,
                                      const std::vector<int>& vertices) {
  std::vector<std::pair<Kernel::Point_2, int>> sites;
  sites.reserve(vertices.size());
  for (int i : vertices) sites.emplace_back(Kernel::Point_2(points[i].u, points[i].v), i);
  CgalDelaunay delaunay;
  delaunay.insert(sites.begin(), sites.end());  // spatially sorted bulk insertion
  std::vector<Triangle> triangles;
  if (delaunay.dimension() < 2) return triangles;  // collinear
  triangles.reserve(delaunay.number_of_faces());
  for (const auto face : delaunay.finite_face_handles()) {
    triangles.push_back(
        {face->vertex(0)->info(), face->vertex(1)->info(), face->vertex(2)->info()});
  }
  return triangles;
}

// Pixel distances: no overflow to guard against, so no std::hypot (several times slower).
float Distance(const DepthPixel& a, const DepthPixel& b) {
  const float du = a.u - b.u, dv = a.v - b.v;
  return std::sqrt(du * du + dv * dv);
}

// The fill grid over the image: grid point (i, j) at pixel (round(i·s), round(j·s)).
class FillGrid {
 public:
  FillGrid(int width, int height, double spacing)
      : spacing_(spacing),
        cols_(static_cast<int>(std::floor((width - 1) / spacing)) + 1),
        rows_(static_cast<int>(std::floor((height - 1) / spacing)) + 1),
        taken_(static_cast<std::size_t>(cols_) * rows_, 0) {}

  int cols() const { return cols_; }
  int rows() const { return rows_; }
  int Pixel(int index) const { return static_cast<int>(std::lround(index * spacing_)); }
  // Grid indices whose pixel may lie in [lo, hi] (one pixel of slack for the rounding).
  int FirstIndex(double lo) const {
    return std::max(0, static_cast<int>(std::ceil((lo - 1) / spacing_)));
  }
  int LastIndex(double hi, int count) const {
    return std::min(count - 1, static_cast<int>(std::floor((hi + 1) / spacing_)));
  }
  std::uint8_t& Taken(int i, int j) { return taken_[std::size_t(j) * cols_ + i]; }

  // Marks the grid point whose cell (Chebyshev distance ≤ s/2) holds the pixel.
  void MarkOccupied(float u, float v) {
    const long i = std::lround(static_cast<double>(u) / spacing_);
    const long j = std::lround(static_cast<double>(v) / spacing_);
    if (i >= 0 && j >= 0 && i < cols_ && j < rows_) taken_[std::size_t(j) * cols_ + i] = 1;
  }

 private:
  double spacing_;
  int cols_;
  int rows_;
  std::vector<std::uint8_t> taken_;  // [rows, cols]
};

struct TriangleCheck {
  bool long_edge = false;
  bool depth_jump = false;
  double longest_edge = 0;
  double depth_ratio = 1;
};

TriangleCheck CheckTriangle(const DepthPixel& a, const DepthPixel& b, const DepthPixel& c,
                            const DelaunayFillOptions& options) {
  TriangleCheck check;
  check.longest_edge = std::max({Distance(a, b), Distance(b, c), Distance(c, a)});
  check.depth_ratio =
      std::max({a.idepth, b.idepth, c.idepth}) / std::min({a.idepth, b.idepth, c.idepth});
  check.long_edge = check.longest_edge > options.max_edge_px;
  check.depth_jump = check.depth_ratio > options.max_depth_ratio;
  return check;
}

float Confidence(const TriangleCheck& check, const DelaunayFillOptions& options) {
  const double size = 1.0 - check.longest_edge / options.max_edge_px;
  const double slope = options.max_depth_ratio > 1.0
                           ? 1.0 - (check.depth_ratio - 1.0) / (options.max_depth_ratio - 1.0)
                           : 1.0;
  return static_cast<float>(std::clamp(size * slope, 0.0, 1.0));
}

// Squared |∇I| thresholds per 32×32 block: max_gradient, plus (block_relative_gradient) the
// block's median |∇I| (histogram of int |∇I| clipped at 48, as DSO's selector), averaged
// over the 3×3 neighbouring blocks.
class GradientThresholds {
 public:
  static constexpr int kBlock = 32;
  static constexpr int kBins = 49;

  GradientThresholds(const ImageGradF& image, const DelaunayFillOptions& options)
      : cols_((image.width() + kBlock - 1) / kBlock),
        rows_((image.height() + kBlock - 1) / kBlock) {
    std::vector<double> median(static_cast<std::size_t>(cols_ * rows_), 0.0);
    if (options.block_relative_gradient) {
      for (int by = 0; by < rows_; ++by) {
        for (int bx = 0; bx < cols_; ++bx) median[Index(bx, by)] = BlockMedian(image, bx, by);
      }
    }
    squared_.assign(median.size(), 0.0f);
    for (int by = 0; by < rows_; ++by) {
      for (int bx = 0; bx < cols_; ++bx) {
        double sum = 0.0;
        int n = 0;
        for (int y = std::max(0, by - 1); y <= std::min(rows_ - 1, by + 1); ++y) {
          for (int x = std::max(0, bx - 1); x <= std::min(cols_ - 1, bx + 1); ++x) {
            sum += median[Index(x, y)];
            ++n;
          }
        }
        const double t = sum / n + options.max_gradient;
        squared_[Index(bx, by)] = static_cast<float>(t * t);
      }
    }
  }

  float Squared(int x, int y) const { return squared_[Index(x / kBlock, y / kBlock)]; }

 private:
  std::size_t Index(int bx, int by) const { return static_cast<std::size_t>(by * cols_ + bx); }

  static double BlockMedian(const ImageGradF& image, int bx, int by) {
    std::array<int, kBins> histogram{};
    int n = 0;
    for (int y = by * kBlock; y < std::min(image.height(), (by + 1) * kBlock); ++y) {
      for (int x = bx * kBlock; x < std::min(image.width(), (bx + 1) * kBlock); ++x) {
        const float gx = image(x, y, 1), gy = image(x, y, 2);
        const float g = std::sqrt(gx * gx + gy * gy);  // bounded gradients: no std::hypot
        ++histogram[static_cast<std::size_t>(std::min(kBins - 1, static_cast<int>(g)))];
        ++n;
      }
    }
    int count = 0;
    for (int b = 0; b < kBins; ++b) {
      count += histogram[static_cast<std::size_t>(b)];
      if (2 * count >= n) return b + 0.5;
    }
    return kBins - 0.5;
  }

  int cols_;
  int rows_;
  std::vector<float> squared_;  // [rows, cols]
};

struct FillContext {
  const ImageGradF& image;
  const DelaunayFillOptions& options;
  bool barycentric;
  const GradientThresholds& thresholds;
  FillGrid& grid;
  DelaunayFillStats& stats;
  std::vector<InterpolatedPoint>& out;
};

// Fills the grid points inside one accepted (positively oriented) triangle.
void RasterizeTriangle(const DepthPixel& a, const DepthPixel& b, const DepthPixel& c, int triangle,
                       float confidence, FillContext& ctx) {
  const double area2 = Orientation(a, b, c);
  if (!(area2 > 1e-9)) return;
  const float mean = (a.idepth + b.idepth + c.idepth) / 3.0f;
  const double inside_tolerance = -1e-9;
  const int j0 = ctx.grid.FirstIndex(std::min({a.v, b.v, c.v}));
  const int j1 = ctx.grid.LastIndex(std::max({a.v, b.v, c.v}), ctx.grid.rows());
  const int i0 = ctx.grid.FirstIndex(std::min({a.u, b.u, c.u}));
  const int i1 = ctx.grid.LastIndex(std::max({a.u, b.u, c.u}), ctx.grid.cols());
  for (int j = j0; j <= j1; ++j) {
    const int y = ctx.grid.Pixel(j);
    for (int i = i0; i <= i1; ++i) {
      const int x = ctx.grid.Pixel(i);
      // Barycentric weights of a, b, c at (x, y).
      const double wa =
          Cross(double{b.u} - x, double{b.v} - y, double{c.u} - x, double{c.v} - y) / area2;
      const double wb =
          Cross(double{c.u} - x, double{c.v} - y, double{a.u} - x, double{a.v} - y) / area2;
      const double wc = 1.0 - wa - wb;
      if (wa < inside_tolerance || wb < inside_tolerance || wc < inside_tolerance) continue;
      std::uint8_t& taken = ctx.grid.Taken(i, j);
      if (taken) {
        ++ctx.stats.skipped_occupied;
        continue;
      }
      taken = 1;
      const float gx = ctx.image(x, y, 1);
      const float gy = ctx.image(x, y, 2);
      if (gx * gx + gy * gy >= ctx.thresholds.Squared(x, y)) {
        ++ctx.stats.skipped_gradient;
        continue;
      }
      const float idepth = ctx.barycentric ? static_cast<float>(wa * static_cast<double>(a.idepth) +
                                                                wb * static_cast<double>(b.idepth) +
                                                                wc * static_cast<double>(c.idepth))
                                           : mean;
      ctx.out.push_back(
          {static_cast<float>(x), static_cast<float>(y), idepth, triangle, confidence});
    }
  }
}

}  // namespace

std::vector<Triangle> DelaunayTriangles(const std::vector<DepthPixel>& points,
                                        TriangulationBackend backend) {
  const std::vector<int> vertices = DistinctValidPoints(points);
  if (vertices.size() < 3) return {};
  std::vector<Triangle> triangles = backend == TriangulationBackend::kOpenCv
                                        ? TriangulateOpenCv(points, vertices)
                                        : TriangulateCgal(points, vertices);
  for (Triangle& t : triangles) t = Canonical(t, points);
  std::sort(triangles.begin(), triangles.end());
  return triangles;
}

// Whether the valid points include three that are not collinear (else there is no
// triangulation to extend).
bool SpansAnArea(const std::vector<DepthPixel>& points) {
  const DepthPixel* first = nullptr;
  const DepthPixel* far = nullptr;
  float far_distance = 0.0f;
  for (const DepthPixel& p : points) {
    if (!IsValid(p)) continue;
    if (first == nullptr) first = &p;
    const float d = Distance(*first, p);
    if (d > far_distance) {
      far_distance = d;
      far = &p;
    }
  }
  if (far == nullptr || far_distance < 1.0f) return false;
  for (const DepthPixel& p : points) {
    if (IsValid(p) && std::abs(Orientation(*first, *far, p)) > 1e-3 * double{far_distance}) {
      return true;
    }
  }
  return false;
}

// The inverse depth at (u, v) of the plane through the nearest points: a plane's inverse
// depth is affine in pixel coordinates, ρ = a·u + b·v + c, fitted by least squares to the
// kAnchorNeighbours nearest valid points within max_distance. Falls back to the nearest
// point's ρ when the fit is degenerate or leaves the neighbours' range by more than 25 %;
// 0 when no point is near enough.
constexpr int kAnchorNeighbours = 12;

float ExtrapolatedInverseDepth(const std::vector<DepthPixel>& points, float u, float v,
                               double max_distance) {
  std::vector<std::pair<float, int>> near;
  const DepthPixel at{u, v, 0.0f};
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (!IsValid(points[i])) continue;
    const float d = Distance(at, points[i]);
    if (double{d} <= max_distance) near.emplace_back(d, i);
  }
  if (near.empty()) return 0.0f;
  const std::size_t k = std::min<std::size_t>(near.size(), kAnchorNeighbours);
  std::partial_sort(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(k), near.end());
  const float nearest = points[near[0].second].idepth;
  if (k < 3) return nearest;
  // Normal equations of ρ ≈ a·du + b·dv + c, coordinates relative to (u, v) (conditioning).
  double m[3][3] = {}, r[3] = {};
  double lo = nearest, hi = nearest;
  for (std::size_t j = 0; j < k; ++j) {
    const DepthPixel& p = points[near[j].second];
    const double x[3] = {double{p.u} - double{u}, double{p.v} - double{v}, 1.0};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) m[a][b] += x[a] * x[b];
      r[a] += x[a] * double{p.idepth};
    }
    lo = std::min(lo, double{p.idepth});
    hi = std::max(hi, double{p.idepth});
  }
  // Cramer's rule for c, the fitted ρ at (u, v).
  auto det3 = [](const double a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
           a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  const double det = det3(m);
  if (!(std::abs(det) > 1e-9 * std::pow(m[0][0] + m[1][1] + 1.0, 3.0) / 1e3)) return nearest;
  double mc[3][3];
  for (int a = 0; a < 3; ++a) {
    mc[a][0] = m[a][0];
    mc[a][1] = m[a][1];
    mc[a][2] = r[a];
  }
  const double rho = det3(mc) / det;
  if (!std::isfinite(rho) || rho < lo / 1.25 || rho > hi * 1.25) return nearest;
  return static_cast<float>(rho);
}

std::vector<DepthPixel> WithBorderAnchors(const std::vector<DepthPixel>& points, int width,
                                          int height, const DelaunayFillOptions& options) {
  options.Validate();
  std::vector<DepthPixel> out = points;
  const double spacing = options.border_anchor_spacing_px;
  if (spacing <= 0.0 || width < 2 || height < 2 || !SpansAnArea(points)) return out;
  std::vector<DepthPixel> border;
  auto along = [&](int length, auto&& make) {
    const int n = std::max(1, static_cast<int>(std::ceil((length - 1) / spacing)));
    for (int k = 0; k < n; ++k) make(static_cast<float>(std::lround(k * (length - 1.0) / n)));
  };
  const float right = static_cast<float>(width - 1);
  const float bottom = static_cast<float>(height - 1);
  // Clockwise from the top-left corner, each corner once.
  along(width, [&](float x) { border.push_back({x, 0.0f, 0.0f}); });
  along(height, [&](float y) { border.push_back({right, y, 0.0f}); });
  along(width, [&](float x) { border.push_back({right - x, bottom, 0.0f}); });
  along(height, [&](float y) { border.push_back({0.0f, bottom - y, 0.0f}); });
  for (DepthPixel anchor : border) {
    anchor.idepth = ExtrapolatedInverseDepth(points, anchor.u, anchor.v, options.max_edge_px);
    if (anchor.idepth > 0.0f) out.push_back(anchor);
  }
  return out;
}

std::vector<InterpolatedPoint> DelaunayFill(const std::vector<DepthPixel>& input,
                                            const ImageGradF& level0,
                                            const DelaunayFillOptions& options,
                                            DelaunayFillStats* stats) {
  options.Validate();
  MGSO_CHECK(!level0.empty(), "DelaunayFill needs a non-empty level-0 image");
  DelaunayFillStats local_stats;
  DelaunayFillStats& s = stats != nullptr ? *stats : local_stats;
  s = {};
  const std::vector<DepthPixel> points =
      WithBorderAnchors(input, level0.width(), level0.height(), options);
  const int num_input = static_cast<int>(input.size());
  const std::vector<Triangle> triangles = DelaunayTriangles(points, options.Backend());
  s.triangles = static_cast<int>(triangles.size());

  FillGrid grid(level0.width(), level0.height(), options.grid_spacing_px);
  for (const DepthPixel& p : input) {
    if (IsValid(p)) grid.MarkOccupied(p.u, p.v);
  }
  std::vector<InterpolatedPoint> out;
  out.reserve(static_cast<std::size_t>(grid.cols()) * grid.rows() / 2);
  const GradientThresholds thresholds(level0, options);
  FillContext ctx{level0, options, options.interpolation == "barycentric", thresholds, grid,
                  s,      out};
  for (int t = 0; t < static_cast<int>(triangles.size()); ++t) {
    const DepthPixel& a = points[triangles[t][0]];
    const DepthPixel& b = points[triangles[t][1]];
    const DepthPixel& c = points[triangles[t][2]];
    const TriangleCheck check = CheckTriangle(a, b, c, options);
    if (check.long_edge) {
      ++s.rejected_long_edge;
    } else if (check.depth_jump) {
      ++s.rejected_depth_ratio;
    } else {
      const bool anchored =
          std::max({triangles[t][0], triangles[t][1], triangles[t][2]}) >= num_input;
      RasterizeTriangle(a, b, c, t, Confidence(check, options) * (anchored ? 0.5f : 1.0f), ctx);
    }
  }
  return out;
}

}  // namespace mgso::densify
