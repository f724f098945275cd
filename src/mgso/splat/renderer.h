#pragma once
#include <string_view>
// One view through the whole differentiable pipeline: projection (EWA) → tile rasterizer →
// images, and back: pixel gradients → rasterizer backward → projection VJP → gradients of
// the map's parameters. The intermediate buffers live here and are reused across calls, so
// a training iteration allocates nothing once warm.
//
// Not thread-safe: one Renderer per thread that renders (the mapper's training thread, an
// evaluation). It uses its own worker pool for the data-parallel stages (the projection's
// and the rasterizer's: one set of threads).

#include <memory>

#include "mgso/splat/gaussians.h"
#include "mgso/splat/projected.h"
#include "mgso/splat/projection.h"
#include "mgso/splat/raster_types.h"
#include "mgso/splat/rasterizer.h"
#include "mgso/splat/view.h"
#include "mgso/util/thread_pool.h"

namespace mgso::splat {

struct RenderOptions {
  ProjectionOptions projection;
  RasterOptions raster;
  // Threads of the projection's and the rasterizer's pools (0: one per hardware thread).
  int num_threads = 0;

  template <class V>
  void VisitFields(V&& v) {
    v("projection", projection);
    v("num_threads", num_threads);
    v("background_r", raster.background[0]);
    v("background_g", raster.background[1]);
    v("background_b", raster.background[2]);
  }
  // Errors name the options as `at` + field, their place in the configuration (default:
  // `mgso train`'s).
  void Validate(std::string_view at = "splat.render.") const;
};

class Renderer {
 public:
  explicit Renderer(RenderOptions options = {});

  // Renders `gaussians` from `view` (the view's camera size). The result stays valid until
  // the next Render.
  const RenderOutput& Render(const Gaussians& gaussians, const View& view);

  // After Render(gaussians, view) with the same arguments: back-propagates ∂L/∂images and
  // ADDS ∂L/∂parameters into `param_grads` (shaped like `gaussians`).
  void Backward(const Gaussians& gaussians, const View& view, const PixelGradients& pixel_grads,
                Gaussians* param_grads);

  const RenderOutput& output() const { return output_; }
  const ProjectedGaussians& projected() const { return projected_; }
  // ∂L/∂ of the projected quantities from the last Backward (incl. AbsGS's statistic).
  const ProjectedGradients& projected_gradients() const { return projected_grads_; }
  const RenderOptions& options() const { return options_; }
  // New pools of n threads for the projection and the rasterizer (0: one per hardware
  // thread; worker_priority as ThreadPool's). Results do not depend on it beyond float
  // summation order.
  void SetNumThreads(int n, std::string_view worker_priority = "normal");
  // The projection's and the rasterizer's pool (replaced by SetNumThreads), for the other
  // data-parallel stages of a training step to share the same thread budget.
  ThreadPool* pool() const { return pool_.get(); }

 private:
  RenderOptions options_;
  std::unique_ptr<ThreadPool> pool_;
  Rasterizer rasterizer_;
  ProjectedGaussians projected_;
  ProjectedGradients projected_grads_;
  RenderOutput output_;
};

}  // namespace mgso::splat
