#include "mgso/synth/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "mgso/util/options.h"
#include "mgso/util/thread_pool.h"

namespace mgso::synth {
namespace {

// Rows per parallel task: small enough to balance two to sixteen threads.
constexpr int kRowGrain = 4;
// Room shells added to the candidates of edge samples (scenes have one).
constexpr std::size_t kMaxShellCandidates = 4;

// The map from image point q = (x, y, 1) to a planar face's surface coordinates and depth,
// for one camera pose: with the ray d = R K⁻¹ q from the camera centre o, the face plane
// n · (p − q0) = 0 is hit at depth s = β / (m · q) and (u, v) = α + s (a · q), where
// m = K⁻ᵀ Rᵀ n, a = K⁻ᵀ Rᵀ t, β = n · (q0 − o), α = (o − q0) · t.
struct PlanarMap {
  bool valid = false;
  Vec3d a_u = Vec3d::Zero();
  Vec3d a_v = Vec3d::Zero();
  Vec3d m = Vec3d::Zero();
  double alpha_u = 0.0;
  double alpha_v = 0.0;
  double beta = 0.0;
};

// uv and its change over a footprint of `footprint` pixels in x and y.
struct SurfaceSample {
  Vec2d uv;
  Vec2d duv_dx;
  Vec2d duv_dy;
};

inline bool EvaluatePlanar(const PlanarMap& map, double x, double y, double footprint,
                           SurfaceSample* out, double* depth = nullptr) {
  const double den = map.m.x() * x + map.m.y() * y + map.m.z();
  if (!(std::abs(den) > 1e-15)) return false;
  const double s = map.beta / den;
  if (!(s > 0.0)) return false;
  const double au = map.a_u.x() * x + map.a_u.y() * y + map.a_u.z();
  const double av = map.a_v.x() * x + map.a_v.y() * y + map.a_v.z();
  out->uv = Vec2d(map.alpha_u + s * au, map.alpha_v + s * av);
  // d(s a·q)/dx = s (a_x − (a·q) m_x / (m·q)).
  const double k = footprint * s;
  out->duv_dx = k * Vec2d(map.a_u.x() - au * map.m.x() / den, map.a_v.x() - av * map.m.x() / den);
  out->duv_dy = k * Vec2d(map.a_u.y() - au * map.m.y() / den, map.a_v.y() - av * map.m.y() / den);
  if (depth != nullptr) *depth = s;
  return true;
}

// K⁻ᵀ w: the pixel-space vector whose dot product with q = (x, y, 1) is w · K⁻¹ q.
inline Vec3d InverseKTransposed(const PinholeCamera& c, const Vec3d& w) {
  const double wx = w.x() / c.fx;
  const double wy = w.y() / c.fy;
  return Vec3d(wx, wy, w.z() - c.cx * wx - c.cy * wy);
}

}  // namespace

struct Renderer::FrameContext {
  Mat3d rotation;  // world_from_cam
  Vec3d origin;
  Vec3d e_x;  // change of the world ray direction per pixel in x and y
  Vec3d e_y;
  std::vector<PlanarMap> planar;  // per surface id

  Vec3d Direction(const PinholeCamera& c, double x, double y) const {
    return rotation * Vec3d((x - c.cx) / c.fx, (y - c.cy) / c.fy, 1.0);
  }
};

void RenderOptions::Validate() const {
  Require(supersampling >= 1 && supersampling <= 8, "render.supersampling", "must be in [1, 8]");
  Require(max_depth_m >= 0.0, "render.max_depth_m", "must be >= 0");
  Require(psf_sigma_px >= 0.0 && psf_sigma_px <= 5.0, "render.psf_sigma_px", "must be in [0, 5]");
}

namespace {

// Separable Gaussian blur with clamped borders (the lens PSF).
void ApplyPointSpreadFunction(double sigma, ImageRgbF& image) {
  if (sigma <= 0.0) return;
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<float> kernel(2 * radius + 1);
  float total = 0.0f;
  for (int i = -radius; i <= radius; ++i) {
    kernel[i + radius] = static_cast<float>(std::exp(-0.5 * i * i / (sigma * sigma)));
    total += kernel[i + radius];
  }
  for (float& k : kernel) k /= total;
  const int w = image.width();
  const int h = image.height();
  ImageRgbF horizontal(w, h);
  for (int y = 0; y < h; ++y) {
    const float* in = image.row(y);
    float* out = horizontal.row(y);
    for (int x = 0; x < w; ++x) {
      float acc[3] = {0, 0, 0};
      for (int i = -radius; i <= radius; ++i) {
        const float* p = in + 3 * std::clamp(x + i, 0, w - 1);
        for (int c = 0; c < 3; ++c) acc[c] += kernel[i + radius] * p[c];
      }
      for (int c = 0; c < 3; ++c) out[3 * x + c] = acc[c];
    }
  }
  for (int y = 0; y < h; ++y) {
    float* out = image.row(y);
    for (int x = 0; x < 3 * w; ++x) {
      float acc = 0.0f;
      for (int i = -radius; i <= radius; ++i) {
        acc += kernel[i + radius] * horizontal.row(std::clamp(y + i, 0, h - 1))[x];
      }
      out[x] = acc;
    }
  }
}

}  // namespace

Renderer::Renderer(const Scene& scene, const PinholeCamera& camera, const RenderOptions& options,
                   int num_threads)
    : scene_(scene),
      camera_(camera),
      options_(options),
      pool_(std::make_unique<ThreadPool>(num_threads)) {
  options_.Validate();
  camera_.Validate("synthetic camera");
  MGSO_CHECK(scene.finalized(), "scene " << scene.name() << " is not finalized");
}

Renderer::~Renderer() = default;

Renderer::FrameContext Renderer::MakeContext(const SE3d& world_from_cam) const {
  FrameContext ctx;
  ctx.rotation = world_from_cam.rotation_matrix();
  ctx.origin = world_from_cam.translation();
  ctx.e_x = ctx.rotation.col(0) / camera_.fx;
  ctx.e_y = ctx.rotation.col(1) / camera_.fy;
  const auto& primitives = scene_.primitives();
  ctx.planar.resize(primitives.size() * kMaxFaces);
  const Mat3d cam_from_world = ctx.rotation.transpose();
  for (int i = 0; i < static_cast<int>(primitives.size()); ++i) {
    const Primitive& p = primitives[i];
    for (int f = 0; f < kMaxFaces; ++f) {
      if (!HasFace(p, f) || !FaceSurfaceExtent(p, f).planar) continue;
      const Vec3d corner_local = LocalPointAt(p, f, Vec2d::Zero());
      const SurfacePoint s = LocalSurfacePoint(p, f, corner_local);
      const Vec3d q0 = p.centre + p.rotation * corner_local;
      const Vec3d n = p.rotation * s.normal;
      const Vec3d tu = p.rotation * s.tangent_u;
      const Vec3d tv = p.rotation * s.tangent_v;
      PlanarMap& map = ctx.planar[Scene::SurfaceId(i, f)];
      map.valid = true;
      map.m = InverseKTransposed(camera_, cam_from_world * n);
      map.a_u = InverseKTransposed(camera_, cam_from_world * tu);
      map.a_v = InverseKTransposed(camera_, cam_from_world * tv);
      map.beta = n.dot(q0 - ctx.origin);
      map.alpha_u = (ctx.origin - q0).dot(tu);
      map.alpha_v = (ctx.origin - q0).dot(tv);
    }
  }
  return ctx;
}

std::optional<SceneHit> Renderer::CastPixel(const SE3d& world_from_cam, double u, double v) const {
  const Mat3d r = world_from_cam.rotation_matrix();
  const Vec3d d = r * Vec3d((u - camera_.cx) / camera_.fx, (v - camera_.cy) / camera_.fy, 1.0);
  return scene_.Intersect({world_from_cam.translation(), d});
}

void Renderer::TraceCentres(const FrameContext& ctx, std::vector<int>& surface,
                            ImageF& depth) const {
  const int w = camera_.width;
  const int h = camera_.height;
  surface.assign(static_cast<std::size_t>(w) * h, -1);
  depth = ImageF(w, h);
  pool_->ParallelFor(0, h, kRowGrain, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < w; ++x) {
        const auto hit = scene_.Intersect({ctx.origin, ctx.Direction(camera_, x, y)});
        if (!hit) continue;
        surface[static_cast<std::size_t>(y) * w + x] = Scene::SurfaceId(hit->primitive, hit->face);
        // The direction has z = 1 in camera axes, so the ray parameter is the depth.
        const bool too_far = options_.max_depth_m > 0.0 && hit->t > options_.max_depth_m;
        depth(x, y) = too_far ? 0.0f : static_cast<float>(hit->t);
      }
    }
  });
}

ImageF Renderer::RenderDepth(const SE3d& world_from_cam) const {
  const FrameContext ctx = MakeContext(world_from_cam);
  std::vector<int> surface;
  ImageF depth;
  TraceCentres(ctx, surface, depth);
  return depth;
}

RadianceFrame Renderer::RenderRadiance(const SE3d& world_from_cam) const {
  const FrameContext ctx = MakeContext(world_from_cam);
  RadianceFrame frame;
  std::vector<int> surface;
  TraceCentres(ctx, surface, frame.depth);
  const int w = camera_.width;
  const int h = camera_.height;
  frame.radiance = ImageRgbF(w, h);
  const int n = options_.supersampling;
  const double footprint = 1.0 / n;
  const float inv_samples = 1.0f / static_cast<float>(n * n);
  const auto& primitives = scene_.primitives();

  // Surface coordinates of a sample on a known face, or false if it is not on it.
  auto sample_on_face = [&](int id, double x, double y, SurfaceSample* s) {
    const PlanarMap& map = ctx.planar[id];
    if (map.valid) return EvaluatePlanar(map, x, y, footprint, s);
    const int pi = id / kMaxFaces;
    const int face = id % kMaxFaces;
    const Primitive& p = primitives[pi];
    const Vec3d d = ctx.Direction(camera_, x, y);
    const auto hit =
        IntersectPrimitive(p, {ctx.origin, d}, 0.0, std::numeric_limits<double>::infinity());
    if (!hit || hit->face != face) return false;
    const SurfacePoint sp = LocalSurfacePoint(p, face, hit->p_local);
    const Vec3d normal = p.rotation * sp.normal;
    const Vec3d tu = p.rotation * sp.tangent_u;
    const Vec3d tv = p.rotation * sp.tangent_v;
    const double nd = normal.dot(d);
    if (!(std::abs(nd) > 1e-15)) return false;
    // Ray differential: the hit point moves by t (e − (n·e)/(n·d) d) per unit image step e.
    const Vec3d dp_dx = footprint * hit->t * (ctx.e_x - normal.dot(ctx.e_x) / nd * d);
    const Vec3d dp_dy = footprint * hit->t * (ctx.e_y - normal.dot(ctx.e_y) / nd * d);
    s->uv = sp.uv;
    s->duv_dx = Vec2d(dp_dx.dot(tu), dp_dx.dot(tv));
    s->duv_dy = Vec2d(dp_dy.dot(tu), dp_dy.dot(tv));
    return true;
  };
  auto radiance_of = [&](int id, const SurfaceSample& s) -> Eigen::Array3f {
    const int pi = id / kMaxFaces;
    const int face = id % kMaxFaces;
    Eigen::Array3f colour = scene_.SurfaceColour(pi, face, s.uv, s.duv_dx, s.duv_dy);
    if (primitives[pi].faces[face].emissive) return colour;
    return colour * scene_.lightmap(pi, face).Sample(s.uv);
  };

  pool_->ParallelFor(0, h, kRowGrain, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < w; ++x) {
        const int id = surface[static_cast<std::size_t>(y) * w + x];
        if (id < 0) continue;
        // Interior: the samples lie inside the square of the neighbours' centres, all on this
        // face, so they are on it too (a face's image is convex). Border pixels lack the
        // outer neighbours and are traced.
        bool interior = options_.adaptive && x > 0 && y > 0 && x + 1 < w && y + 1 < h;
        for (int dy = -1; dy <= 1 && interior; ++dy) {
          for (int dx = -1; dx <= 1 && interior; ++dx) {
            interior = surface[static_cast<std::size_t>(y + dy) * w + x + dx] == id;
          }
        }
        Eigen::Array3f sum = Eigen::Array3f::Zero();
        bool done = false;
        if (interior) {
          // All samples lie on this face: average the reflectance and light the pixel once
          // (the baked lighting varies over centimetres, not within a pixel).
          const int pi = id / kMaxFaces;
          const int face = id % kMaxFaces;
          // The footprint changes by a fraction of a percent within a pixel, so its level of
          // detail is computed once, at the centre.
          SurfaceSample centre;
          done = sample_on_face(id, x, y, &centre);
          const float lod =
              done ? scene_.SurfaceLevelOfDetail(pi, face, centre.duv_dx, centre.duv_dy) : 0.0f;
          for (int j = 0; j < n && done; ++j) {
            for (int i = 0; i < n && done; ++i) {
              SurfaceSample s;
              done = sample_on_face(id, x + (i + 0.5) * footprint - 0.5,
                                    y + (j + 0.5) * footprint - 0.5, &s);
              if (done) sum += scene_.SurfaceColour(pi, face, s.uv, lod);
            }
          }
          if (done && !primitives[pi].faces[face].emissive) {
            sum *= scene_.lightmap(pi, face).Sample(centre.uv);
          }
        }
        if (!done) {
          // An edge: each sample is traced. Adaptive rendering tests only the primitives that
          // the centre rays of this pixel and its neighbours hit (and the room shells): one no
          // centre ray of the neighbourhood hits lies between pixel centres all around, which
          // is also what lets the neighbours be rendered as interior pixels. The full scene is
          // the fallback, and the reference (non-adaptive) rendering traces everything.
          std::array<int, 9 + kMaxShellCandidates> candidates;
          int num_candidates = 0;
          auto add_candidate = [&](int primitive) {
            for (int k = 0; k < num_candidates; ++k) {
              if (candidates[k] == primitive) return;
            }
            candidates[num_candidates++] = primitive;
          };
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = std::clamp(x + dx, 0, w - 1);
              const int ny = std::clamp(y + dy, 0, h - 1);
              const int nid = surface[static_cast<std::size_t>(ny) * w + nx];
              if (nid >= 0) add_candidate(nid / kMaxFaces);
            }
          }
          const auto& shells = scene_.shells();
          for (std::size_t k = 0; k < shells.size() && k < kMaxShellCandidates; ++k) {
            add_candidate(shells[k]);
          }
          const bool all_shells = shells.size() <= kMaxShellCandidates;
          sum.setZero();
          for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
              const double sx = x + (i + 0.5) * footprint - 0.5;
              const double sy = y + (j + 0.5) * footprint - 0.5;
              const Ray ray{ctx.origin, ctx.Direction(camera_, sx, sy)};
              std::optional<SceneHit> hit;
              double limit = std::numeric_limits<double>::infinity();
              for (int k = 0; k < num_candidates && options_.adaptive; ++k) {
                if (const auto local =
                        IntersectPrimitive(primitives[candidates[k]], ray, 1e-9, limit)) {
                  limit = local->t;
                  hit = SceneHit{local->t, candidates[k], local->face, local->p_local};
                }
              }
              if (!hit || !all_shells) hit = scene_.Intersect(ray);
              if (!hit) continue;
              const int sid = Scene::SurfaceId(hit->primitive, hit->face);
              SurfaceSample s;
              if (sample_on_face(sid, sx, sy, &s)) sum += radiance_of(sid, s);
            }
          }
        }
        sum *= inv_samples;
        for (int c = 0; c < 3; ++c) frame.radiance(x, y, c) = sum[c];
      }
    }
  });
  ApplyPointSpreadFunction(options_.psf_sigma_px, frame.radiance);
  return frame;
}

RenderedFrame Renderer::Render(const SE3d& world_from_cam) const {
  RadianceFrame radiance = RenderRadiance(world_from_cam);
  return {RadianceToRgb8(radiance.radiance), std::move(radiance.depth)};
}

ImageRgb8 RadianceToRgb8(const ImageRgbF& radiance) {
  ImageRgb8 out(radiance.width(), radiance.height());
  const float* in = radiance.data();
  std::uint8_t* o = out.data();
  for (std::size_t i = 0; i < radiance.num_values(); ++i) {
    o[i] = static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(in[i], 0.0f, 1.0f)));
  }
  return out;
}

}  // namespace mgso::synth
