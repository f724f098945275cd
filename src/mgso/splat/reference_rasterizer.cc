#include "mgso/splat/reference_rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mgso/splat/rasterizer.h"
#include "mgso/util/random.h"

namespace mgso::splat {
namespace {

// One Gaussian added to a pixel.
struct Contribution {
  int id = 0;
  double dx = 0.0, dy = 0.0;  // u − x, v − y
  double g = 0.0;             // e^power
  double alpha = 0.0;
  double t = 0.0;      // transmittance in front of it
  bool flows = false;  // α = o·G (not clamped)
};

struct PixelResult {
  double t_final = 1.0;
  std::vector<Contribution> contributions;
};

// The inputs in double, so the arithmetic below is double throughout.
struct Scene {
  explicit Scene(const ProjectedGaussians& g)
      : mean2d(g.mean2d.begin(), g.mean2d.end()),
        conic(g.conic.begin(), g.conic.end()),
        opacity(g.opacity.begin(), g.opacity.end()),
        rgb(g.rgb.begin(), g.rgb.end()),
        depth(g.depth.begin(), g.depth.end()) {}
  std::vector<double> mean2d, conic, opacity, rgb, depth;
};

// Visible Gaussians sorted front to back, ties by index.
std::vector<int> DepthOrder(const ProjectedGaussians& g) {
  std::vector<int> order;
  for (int i = 0; i < g.size(); ++i) {
    if (g.radius[2 * i] > 0 && g.radius[2 * i + 1] > 0 && std::isfinite(g.mean2d[2 * i]) &&
        std::isfinite(g.mean2d[2 * i + 1])) {
      order.push_back(i);
    }
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return g.depth[a] < g.depth[b]; });
  return order;
}

// The box test in the float arithmetic that defines it (tile_binning.h).
bool InBox(const ProjectedGaussians& g, int i, int x, int y) {
  const float u = g.mean2d[2 * i], v = g.mean2d[2 * i + 1];
  const auto rx = static_cast<float>(g.radius[2 * i]);
  const auto ry = static_cast<float>(g.radius[2 * i + 1]);
  const auto xf = static_cast<float>(x), yf = static_cast<float>(y);
  return std::ceil(u - rx) <= xf && xf <= std::floor(u + rx) && std::ceil(v - ry) <= yf &&
         yf <= std::floor(v + ry);
}

double RelativeGap(double value, double threshold) {
  return threshold > 0.0 ? std::abs(value - threshold) / threshold
                         : std::numeric_limits<double>::infinity();
}

// Front-to-back compositing of pixel (x, y); also folds the decisions into `margin` and
// `hash`.
PixelResult CompositePixel(const ProjectedGaussians& g, const Scene& d,
                           const std::vector<int>& order, const RasterOptions& o, int x, int y,
                           double* margin, std::uint64_t* hash) {
  const auto min_alpha = static_cast<double>(o.min_alpha);
  const auto max_alpha = static_cast<double>(o.max_alpha);
  const auto min_t = static_cast<double>(o.min_transmittance);
  PixelResult result;
  double t = 1.0;
  for (const int i : order) {
    if (!InBox(g, i, x, y)) continue;
    Contribution c;
    c.id = i;
    c.dx = d.mean2d[2 * i] - x;
    c.dy = d.mean2d[2 * i + 1] - y;
    const double A = d.conic[3 * i], B = d.conic[3 * i + 1], C = d.conic[3 * i + 2];
    const double power = -0.5 * (A * c.dx * c.dx + C * c.dy * c.dy) - B * c.dx * c.dy;
    // As rasterizer.h: the power test only applies to conics that are not positive
    // definite (for the others power ≤ 0 up to rounding).
    const bool definite =
        IsPositiveDefinite(g.conic[3 * i], g.conic[3 * i + 1], g.conic[3 * i + 2]);
    int decision = 0;
    if (power <= 0.0 || definite) {
      c.g = std::exp(std::min(power, 0.0));
      const double o_g = d.opacity[i] * c.g;
      c.alpha = std::min(max_alpha, o_g);
      c.flows = o_g <= max_alpha;
      *margin = std::min({*margin, RelativeGap(o_g, min_alpha), RelativeGap(o_g, max_alpha)});
      decision = 1;
      if (c.alpha >= min_alpha) {
        const double t_next = t * (1.0 - c.alpha);
        *margin = std::min(*margin, RelativeGap(t_next, min_t));
        if (t_next < min_t) {
          *hash = Mix64(*hash ^ (static_cast<std::uint64_t>(i) * 8 + 2));
          break;
        }
        decision = c.flows ? 3 : 4;
        c.t = t;
        result.contributions.push_back(c);
        t = t_next;
      }
    }
    *hash = Mix64(*hash ^ (static_cast<std::uint64_t>(i) * 8 + decision));
    if (o.saturation_transmittance > 0.0f && decision >= 3) {
      const auto saturation = static_cast<double>(o.saturation_transmittance);
      *margin = std::min(*margin, RelativeGap(t, saturation));
      if (t < saturation) break;
    }
  }
  result.t_final = t;
  return result;
}

}  // namespace

ReferenceRender ReferenceRasterize(const ProjectedGaussians& g, const RasterOptions& o) {
  ReferenceRender r;
  r.width = g.width;
  r.height = g.height;
  const std::size_t pixels = static_cast<std::size_t>(g.width) * g.height;
  r.color.assign(3 * pixels, 0.0);
  r.depth.assign(pixels, 0.0);
  r.alpha.assign(pixels, 0.0);
  r.final_transmittance.assign(pixels, 1.0);
  r.last_contributor.assign(pixels, -1);
  r.margin.assign(pixels, std::numeric_limits<double>::infinity());
  const std::vector<int> order = DepthOrder(g);
  const Scene d(g);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * g.width + x;
      r.decision_hash = Mix64(r.decision_hash ^ p);
      const PixelResult px = CompositePixel(g, d, order, o, x, y, &r.margin[p], &r.decision_hash);
      for (const Contribution& c : px.contributions) {
        const double w = c.alpha * c.t;
        for (int ch = 0; ch < 3; ++ch) r.color[3 * p + ch] += w * d.rgb[3 * c.id + ch];
        r.depth[p] += w * d.depth[c.id];
      }
      for (int ch = 0; ch < 3; ++ch) {
        r.color[3 * p + ch] += px.t_final * static_cast<double>(o.background[ch]);
      }
      r.alpha[p] = 1.0 - px.t_final;
      r.final_transmittance[p] = px.t_final;
      if (!px.contributions.empty()) r.last_contributor[p] = px.contributions.back().id;
    }
  }
  return r;
}

ReferenceGradients ReferenceRasterizeBackward(const ProjectedGaussians& g, const RasterOptions& o,
                                              const PixelGradients& pg) {
  const auto n = static_cast<std::size_t>(g.size());
  ReferenceGradients out;
  out.mean2d.assign(2 * n, 0.0);
  out.conic.assign(3 * n, 0.0);
  out.opacity.assign(n, 0.0);
  out.rgb.assign(3 * n, 0.0);
  out.depth.assign(n, 0.0);
  out.abs_mean2d.assign(2 * n, 0.0);
  const bool has_depth = o.render_depth && !pg.depth.empty();
  const bool has_alpha = !pg.alpha.empty();
  const std::vector<int> order = DepthOrder(g);
  const Scene d(g);
  double bg[3];
  for (int ch = 0; ch < 3; ++ch) bg[ch] = static_cast<double>(o.background[ch]);
  std::uint64_t hash = 0;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * g.width + x;
      double margin = 0.0;
      const PixelResult px = CompositePixel(g, d, order, o, x, y, &margin, &hash);
      double gc[3];
      for (int ch = 0; ch < 3; ++ch) gc[ch] = static_cast<double>(pg.color[3 * p + ch]);
      const double gd = has_depth ? static_cast<double>(pg.depth[p]) : 0.0;
      const double ga = has_alpha ? static_cast<double>(pg.alpha[p]) : 0.0;
      const double tn = px.t_final;
      // Behind-sums S_c = Σ_{j>k} c_j α_j T_j and S_z, built from the back.
      double s_c[3] = {0.0, 0.0, 0.0}, s_z = 0.0;
      for (auto it = px.contributions.rbegin(); it != px.contributions.rend(); ++it) {
        const Contribution& c = *it;
        const int i = c.id;
        const double one_minus = 1.0 - c.alpha;
        // C = Σ c_k α_k T_k + T_N bg, D = Σ z_k α_k T_k, alpha = 1 − T_N, T_N ∝ (1 − α_k),
        // T_j ∝ (1 − α_k) for j > k.
        double v_alpha = 0.0;
        for (int ch = 0; ch < 3; ++ch) {
          const double col = d.rgb[3 * i + ch];
          v_alpha += gc[ch] * (col * c.t - (s_c[ch] + tn * bg[ch]) / one_minus);
        }
        v_alpha += gd * (d.depth[i] * c.t - s_z / one_minus);
        v_alpha += ga * tn / one_minus;
        const double w = c.alpha * c.t;
        for (int ch = 0; ch < 3; ++ch) out.rgb[3 * i + ch] += w * gc[ch];
        out.depth[i] += w * gd;
        if (c.flows) {
          const double A = d.conic[3 * i], B = d.conic[3 * i + 1], C = d.conic[3 * i + 2];
          out.opacity[i] += c.g * v_alpha;
          const double v_g = d.opacity[i] * v_alpha;
          // ∂G/∂u = G(−A dx − B dy), ∂G/∂v = G(−B dx − C dy); power's ∂/∂(A, B, C) are
          // (−½dx², −dx dy, −½dy²).
          const double du = v_g * c.g * (-A * c.dx - B * c.dy);
          const double dv = v_g * c.g * (-B * c.dx - C * c.dy);
          out.mean2d[2 * i] += du;
          out.mean2d[2 * i + 1] += dv;
          out.abs_mean2d[2 * i] += std::abs(du);
          out.abs_mean2d[2 * i + 1] += std::abs(dv);
          out.conic[3 * i] += v_g * c.g * (-0.5 * c.dx * c.dx);
          out.conic[3 * i + 1] += v_g * c.g * (-c.dx * c.dy);
          out.conic[3 * i + 2] += v_g * c.g * (-0.5 * c.dy * c.dy);
        }
        for (int ch = 0; ch < 3; ++ch) s_c[ch] += d.rgb[3 * i + ch] * w;
        s_z += d.depth[i] * w;
      }
    }
  }
  return out;
}

}  // namespace mgso::splat
