#pragma once
// Ray-traced rendering of a scene through an exact pinhole camera: linear radiance (colour)
// with anti-aliasing, and ground-truth depth.
//
// Conventions (DESIGN.md): pixel (u, v) has its centre at integer coordinates, the ray
// through it is K⁻¹ (u, v, 1) in camera axes (x right, y down, z forward), and the depth of a
// pixel is the z of the point its centre ray hits, in metres.
//
// Anti-aliasing: every pixel averages N × N stratified samples at offsets (i + 0.5) / N − 0.5,
// each filtered by the texture mip chain over its own 1/N-pixel footprint, which
// approximates the camera's box pixel aperture. With `adaptive`, the samples of a pixel
// whose centre ray and all eight neighbours' hit the same face are computed on that face
// alone (planar faces: an exact per-frame homography from pixels to surface coordinates),
// which gives the same values as tracing them at a fraction of the cost; only pixels at
// geometric edges trace every sample, against the primitives their neighbourhood's centre
// rays hit. (Either way, an object thinner than the pixel spacing that no centre ray hits
// can be missed.) Without `adaptive` every sample is traced through the whole scene: the
// reference the tests compare with.

#include <memory>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/geometry/se3.h"
#include "mgso/image/image.h"
#include "mgso/synth/scene.h"

namespace mgso {
class ThreadPool;
}  // namespace mgso

namespace mgso::synth {

struct RenderOptions {
  int supersampling = 3;     // N: N × N samples per pixel
  bool adaptive = true;      // trace every sample only at edges (same result, faster)
  double max_depth_m = 0.0;  // depth beyond this is written as 0 (invalid); 0: no limit
  // The lens's point-spread function, a Gaussian of this standard deviation in pixels
  // applied to the radiance (0: none). Real cameras are never sharper than about half a
  // pixel; images as sharp as the pixel grid make sub-pixel interpolation (and so direct
  // tracking and brightness estimation) noticeably biased.
  double psf_sigma_px = 0.6;

  template <typename V>
  void VisitFields(V&& v) {
    v("supersampling", supersampling);
    v("adaptive", adaptive);
    v("max_depth_m", max_depth_m);
    v("psf_sigma_px", psf_sigma_px);
  }
  void Validate() const;
};

// Linear radiance: 1 is a white (reflectance 1) surface at irradiance 1, which the clean
// camera maps to 255.
struct RadianceFrame {
  ImageRgbF radiance;
  ImageF depth;  // metres; 0 where nothing was hit
};

struct RenderedFrame {
  ImageRgb8 rgb;
  ImageF depth;
};

class Renderer {
 public:
  // `scene` must be finalized and outlive the renderer. num_threads <= 0: one per core.
  Renderer(const Scene& scene, const PinholeCamera& camera, const RenderOptions& options = {},
           int num_threads = 0);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const PinholeCamera& camera() const { return camera_; }
  const Scene& scene() const { return scene_; }
  const RenderOptions& options() const { return options_; }

  RadianceFrame RenderRadiance(const SE3d& world_from_cam) const;
  // Depth only (centre rays), much cheaper.
  ImageF RenderDepth(const SE3d& world_from_cam) const;
  // The clean image: rgb = round(255 · clamp(radiance, 0, 1)), no photometric effects.
  RenderedFrame Render(const SE3d& world_from_cam) const;

  // Centre-ray hit of pixel (u, v) (tests and probes).
  std::optional<SceneHit> CastPixel(const SE3d& world_from_cam, double u, double v) const;

 private:
  struct FrameContext;
  FrameContext MakeContext(const SE3d& world_from_cam) const;
  void TraceCentres(const FrameContext& ctx, std::vector<int>& surface, ImageF& depth) const;

  const Scene& scene_;
  PinholeCamera camera_;
  RenderOptions options_;
  std::unique_ptr<ThreadPool> pool_;
};

// 8-bit conversion used by the clean camera: round(255 · clamp(v, 0, 1)).
ImageRgb8 RadianceToRgb8(const ImageRgbF& radiance);

}  // namespace mgso::synth
