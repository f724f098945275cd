#include "mgso/splat/renderer.h"

#include "mgso/util/error.h"
#include "mgso/util/options.h"

namespace mgso::splat {

void RenderOptions::Validate(std::string_view at) const {
  projection.Validate(std::string(at) + "projection.");
  Require(num_threads >= 0 && num_threads <= kMaxThreads, at, "num_threads",
          "must be in [0, " + std::to_string(kMaxThreads) + "]");
  Require(projection.min_alpha == raster.min_alpha, at, "projection.min_alpha",
          "must equal the rasterizer's α threshold (culling and compositing agree)");
  for (float c : raster.background) {
    Require(c >= 0.0f && c <= 1.0f, at, "background", "must be in [0, 1]");
  }
}

namespace {

// Before the pool is made from them.
RenderOptions Validated(RenderOptions options) {
  options.Validate();
  return options;
}

}  // namespace

Renderer::Renderer(RenderOptions options)
    : options_(Validated(std::move(options))),
      pool_(std::make_unique<ThreadPool>(options_.num_threads)),
      rasterizer_([this] {
        RasterOptions raster = options_.raster;
        raster.num_threads = 1;  // no pool of its own: it shares the renderer's (below)
        return raster;
      }()) {
  rasterizer_.UsePool(pool_.get());
}

void Renderer::SetNumThreads(int n, std::string_view worker_priority) {
  options_.num_threads = n;
  pool_ = std::make_unique<ThreadPool>(n, worker_priority);
  rasterizer_.UsePool(pool_.get());
}

const RenderOutput& Renderer::Render(const Gaussians& gaussians, const View& view) {
  ProjectGaussians(gaussians, view, options_.projection, &projected_, pool_.get());
  rasterizer_.Forward(projected_, &output_);
  return output_;
}

void Renderer::Backward(const Gaussians& gaussians, const View& view,
                        const PixelGradients& pixel_grads, Gaussians* param_grads) {
  MGSO_CHECK(
      param_grads->size() == gaussians.size() && param_grads->sh_degree == gaussians.sh_degree,
      "gradient store shaped " << param_grads->size() << " for " << gaussians.size());
  rasterizer_.Backward(projected_, output_, pixel_grads, &projected_grads_);
  ProjectGaussiansBackward(gaussians, view, options_.projection, projected_, projected_grads_,
                           param_grads, pool_.get());
}

}  // namespace mgso::splat
