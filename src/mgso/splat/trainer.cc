#include "mgso/splat/trainer.h"

#include <string>
#include <utility>

#include "mgso/util/error.h"

namespace mgso::splat {
namespace {

// The loss compares colours only: the training render composites no depth (a quarter of
// the rasterizer's per-pixel accumulations, forward and backward).
RenderOptions WithoutDepth(RenderOptions options) {
  options.raster.render_depth = false;
  return options;
}

}  // namespace

void TrainerOptions::Validate(std::string_view at) const {
  const std::string prefix(at);
  render.Validate(prefix + "render.");
  loss.Validate(prefix + "loss.");
  adam.Validate(prefix + "adam.");
  densification.Validate(prefix + "densification.");
}

Trainer::Trainer(TrainerOptions options, Gaussians initial, float scene_extent)
    : options_(std::move(options)),
      gaussians_(std::move(initial)),
      scene_extent_(scene_extent),
      renderer_(WithoutDepth(options_.render)),
      loss_(options_.loss, renderer_.pool()),
      adam_(options_.adam, scene_extent),
      densifier_(options_.densification) {
  options_.Validate();
  if (!(scene_extent > 0.0f)) {
    throw InputError("training", "the scene extent must be positive (cameras all at one place?)");
  }
  adam_.EnsureMoments(gaussians_);
}

TrainStepStats Trainer::Step(const View& view, const float* target, const float* mask,
                             ColourAffine exposure) {
  const int width = view.camera.width;
  const int height = view.camera.height;
  Stopwatch watch;
  const RenderOutput& output = renderer_.Render(gaussians_, view);
  timing_.Add("render", watch.LapMs());

  pixel_gradients_.color.resize(static_cast<std::size_t>(width) * height * 3);
  TrainStepStats stats;
  const float* predicted = output.color.data();
  if (!exposure.identity()) {
    exposed_.resize(output.color.size());
    for (std::size_t k = 0; k < exposed_.size(); ++k) exposed_[k] = exposure.Apply(predicted[k]);
    predicted = exposed_.data();
  }
  stats.loss =
      loss_.Evaluate(predicted, target, width, height, 3, pixel_gradients_.color.data(), mask);
  if (!exposure.identity()) {
    for (float& g : pixel_gradients_.color) g *= exposure.gain;  // ∂(gain·c + offset)/∂c
  }
  timing_.Add("loss", watch.LapMs());

  if (gradients_.size() != gaussians_.size() || gradients_.sh_degree != gaussians_.sh_degree) {
    gradients_ = Gaussians::ZerosLike(gaussians_);
  } else {
    gradients_.SetZero();
  }
  renderer_.Backward(gaussians_, view, pixel_gradients_, &gradients_);
  timing_.Add("backward", watch.LapMs());

  densifier_.AccumulateStats(renderer_.projected_gradients(), renderer_.projected().radius, width,
                             height, renderer_.pool());
  adam_.Step(&gaussians_, gradients_, renderer_.pool());
  timing_.Add("adam", watch.LapMs());

  ++iteration_;
  stats.densify = densifier_.Step(iteration_, &gaussians_, &adam_, scene_extent_);
  timing_.Add("densify", watch.LapMs());
  stats.num_gaussians = gaussians_.size();
  return stats;
}

void Trainer::SetNumThreads(int n, std::string_view worker_priority) {
  renderer_.SetNumThreads(n, worker_priority);
  loss_.set_pool(renderer_.pool());
}

void Trainer::AddGaussians(const Gaussians& more) {
  MGSO_CHECK(more.sh_degree == gaussians_.sh_degree, "adding Gaussians of another SH degree");
  adam_.EnsureMoments(gaussians_);
  AppendGaussians(more, &gaussians_, &adam_, &densifier_.stats());
}

}  // namespace mgso::splat
