#include "mgso/mapping/mapper.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <variant>

#include "mgso/image/convert.h"
#include "mgso/image/pyramid.h"
#include "mgso/mapping/keyframe_sampler.h"
#include "mgso/mapping/pyramid_schedule.h"
#include "mgso/splat/densification.h"
#include "mgso/splat/trainer.h"
#include "mgso/splat/view.h"
#include "mgso/util/error.h"
#include "mgso/util/random.h"

namespace mgso::mapping {

// What the 3DGS mapper keeps of an odometry keyframe to train on (its image pyramid, pose
// and schedule); not the odometry's window Keyframe.
struct Mapper::TrainingKeyframe {
  int id = 0;
  int frame_id = 0;
  double timestamp = 0.0;
  SE3d world_from_cam;
  odometry::FrameBrightness brightness;  // current, as the pose
  std::shared_ptr<const ImageRgb8> rgb;  // level 0 of the pyramid, converted when used
  // [L] Gaussian-pyramid levels 1..L in [0, 1]; freed once the keyframe's schedule has
  // reached full resolution.
  std::vector<ImageRgbF> sub_levels;
  PyramidSchedule schedule;
  SeedMask seed_mask;  // released once final
  bool final = false;  // marginalized: no more points will come
  int uses = 0;        // training iterations on this keyframe
};

struct Mapper::Segment {
  Segment(int segment_id, std::uint64_t seed, int sh_degree, TimesOfUseSampler::Refill refill)
      : id(segment_id), sampler(seed, refill) {
    pending.sh_degree = sh_degree;
  }
  const splat::Gaussians& map() const { return trainer ? trainer->gaussians() : pending; }

  int id;
  std::map<int, TrainingKeyframe> keyframes;
  TimesOfUseSampler sampler;
  // The first keyframe's brightness: the map's colours are those of its exposure.
  std::optional<odometry::FrameBrightness> reference;
  splat::Gaussians pending;                 // the map until the first training step
  std::unique_ptr<splat::Trainer> trainer;  // from the first training step on
  std::vector<std::int32_t> hosts;          // per row of map(): the keyframe that seeded it
  std::vector<std::uint32_t> ids;           // per row of map(): its identity (Mapper::Ids)
  std::vector<float> seeded_depths;         // camera depths seeded before training starts
};

namespace {

MapperOptions Validated(MapperOptions options) {
  options.Validate();
  return options;
}

PinholeCamera ValidatedCamera(const PinholeCamera& camera, const MapperOptions& options) {
  camera.Validate("mapping camera");
  const int levels = std::max(options.pyramid.num_sub_levels(), options.seeding.render_level);
  if ((camera.width >> levels) < 1 || (camera.height >> levels) < 1) {
    throw InputError("mapping camera", std::to_string(camera.width) + "x" +
                                           std::to_string(camera.height) + " is too small for " +
                                           std::to_string(levels) + " pyramid levels");
  }
  return camera;
}

// The evaluation renderer needs no depth image.
splat::RenderOptions ColourAndAlphaOnly(splat::RenderOptions options) {
  options.raster.render_depth = false;
  return options;
}

// The seeding test only asks whether a pixel's alpha reaches the threshold, so its render
// stops compositing a pixel once it has (a fraction of the Gaussians on a mapped surface):
// T < 1 − threshold, nudged down so that the alpha it leaves is above the threshold in float.
splat::RenderOptions SeedingTestOnly(splat::RenderOptions options, double alpha_threshold,
                                     double foreground_ratio) {
  options = ColourAndAlphaOnly(options);
  options.raster.render_depth = foreground_ratio > 0.0;  // the foreground test's depth
  if (alpha_threshold < 1.0) {
    options.raster.saturation_transmittance =
        static_cast<float>((1.0 - alpha_threshold) * (1.0 - 1e-6));
  }
  return options;
}

// A seed per segment, so that the segments' samplers and splits are independent streams.
std::uint64_t SegmentSeed(std::uint64_t seed, int segment, std::uint64_t salt) {
  return Mix64(seed ^ Mix64(static_cast<std::uint64_t>(segment) + salt));
}

std::vector<ImageRgbF> CoarseLevels(const ImageRgb8& rgb, int num_sub_levels) {
  if (num_sub_levels == 0) return {};
  std::vector<ImageRgbF> levels = BuildGaussianPyramid(ToFloatRgb(rgb), num_sub_levels + 1);
  return {std::make_move_iterator(levels.begin() + 1), std::make_move_iterator(levels.end())};
}

float Median(std::vector<float> values) {
  if (values.empty()) return 0.0f;
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

Mapper::Mapper(MapperOptions options, PinholeCamera camera)
    : options_(Validated(std::move(options))),
      exposure_mode_(ParseExposureMode(options_.exposure)),
      camera_(ValidatedCamera(camera, options_)),
      seeder_(options_.seeding, camera_),
      renderer_(ColourAndAlphaOnly(options_.trainer.render)),
      seed_renderer_(SeedingTestOnly(options_.trainer.render, options_.seeding.alpha_threshold,
                                     options_.seeding.foreground_ratio)) {
  stats_.iterations_per_level.assign(
      static_cast<std::size_t>(options_.pyramid.num_sub_levels()) + 1, 0);
  empty_map_.sh_degree = options_.seeding.gaussians.sh_degree;
}

Mapper::~Mapper() = default;

// ---------------------------------------------------------------------------------------
// Events.

void Mapper::Handle(const odometry::OdometryEvent& event) {
  std::visit([this](const auto& e) { HandleEvent(e); }, event);
  SeedPending();
}

void Mapper::Receive(const odometry::OdometryEvent& event) {
  std::visit([this](const auto& e) { HandleEvent(e); }, event);
}

void Mapper::RequestSeed(int segment, int keyframe_id,
                         const std::vector<odometry::KeyframePoint>& points, SeedPass pass) {
  for (PendingSeed& pending : pending_) {
    if (pending.segment == segment && pending.keyframe_id == keyframe_id) {
      pending.points = points;
      if (pass == SeedPass::kFinal) pending.pass = SeedPass::kFinal;
      ++stats_.seeding_coalesced;
      return;
    }
  }
  pending_.push_back({segment, keyframe_id, points, pass});
}

void Mapper::SeedPending() {
  // Taken first: a pass never asks for another, but the list must not change under it.
  std::vector<PendingSeed> pending;
  pending.swap(pending_);
  for (const PendingSeed& p : pending) {
    Segment* segment = FindSegment(p.segment);
    TrainingKeyframe* keyframe =
        segment == nullptr ? nullptr : FindKeyframe(*segment, p.keyframe_id);
    if (keyframe == nullptr) continue;
    SeedKeyframe(*segment, *keyframe, p.points, p.pass);
    if (p.pass == SeedPass::kFinal) {
      keyframe->final = true;
      keyframe->seed_mask.Release();
    }
  }
}

void Mapper::HandleEvent(const odometry::FramePoseEvent& /*event*/) {}

void Mapper::HandleEvent(const odometry::SegmentStartEvent& event) {
  SeedPending();  // what the previous segment's keyframes asked for, before they close
  // The lost segment's window keyframes will get no final event: they keep what their
  // update passes seeded and release their masks.
  if (Segment* previous = FindSegment(current_segment_);
      previous != nullptr && current_segment_ != event.segment) {
    for (auto& [id, keyframe] : previous->keyframes) {
      keyframe.final = true;
      keyframe.seed_mask.Release();
    }
  }
  GetOrCreateSegment(event.segment);
  current_segment_ = event.segment;
}

void Mapper::HandleEvent(const odometry::KeyframeEvent& event) {
  Segment& segment = GetOrCreateSegment(event.segment);
  current_segment_ = event.segment;
  if (TrainingKeyframe* known = FindKeyframe(segment, event.keyframe_id)) {
    // Announced twice: keep the first image.
    UpdatePose(segment, *known, event.world_from_cam, event.brightness);
    RequestSeed(segment.id, known->id, event.points, SeedPass::kUpdate);
    return;
  }
  const std::string source = "keyframe " + std::to_string(event.keyframe_id);
  if (event.rgb == nullptr) throw InputError(source, "has no image");
  if (!event.rgb->SameSize(camera_.width, camera_.height)) {
    throw InputError(source, "image is " + std::to_string(event.rgb->width()) + "x" +
                                 std::to_string(event.rgb->height()) + ", the camera " +
                                 std::to_string(camera_.width) + "x" +
                                 std::to_string(camera_.height));
  }
  Stopwatch watch;
  TrainingKeyframe keyframe;
  keyframe.id = event.keyframe_id;
  keyframe.frame_id = event.frame_id;
  keyframe.timestamp = event.timestamp;
  keyframe.world_from_cam = event.world_from_cam;
  keyframe.brightness = event.brightness;
  if (!segment.reference && event.brightness.known) segment.reference = event.brightness;
  keyframe.rgb = event.rgb;
  keyframe.sub_levels = CoarseLevels(*event.rgb, options_.pyramid.num_sub_levels());
  keyframe.schedule = PyramidSchedule(options_.pyramid.sub_level_uses);
  keyframe.seed_mask = SeedMask(camera_.width, camera_.height);
  TrainingKeyframe& stored =
      segment.keyframes.emplace(event.keyframe_id, std::move(keyframe)).first->second;
  segment.sampler.Add(event.keyframe_id, options_.sampling.new_keyframe_uses);
  timing_.Add("event.keyframe", watch.ElapsedMs());
  RequestSeed(segment.id, stored.id, event.points, SeedPass::kUpdate);
}

void Mapper::HandleEvent(const odometry::WindowUpdateEvent& event) {
  Segment* segment = FindSegment(event.segment);
  if (segment == nullptr) {
    stats_.unknown_keyframe_events += static_cast<int>(event.keyframes.size());
    return;
  }
  // All poses first: every seeding pass of this update then sees the optimized window.
  std::vector<std::pair<TrainingKeyframe*, const odometry::WindowUpdateEvent::Entry*>> known;
  for (const odometry::WindowUpdateEvent::Entry& entry : event.keyframes) {
    TrainingKeyframe* keyframe = FindKeyframe(*segment, entry.keyframe_id);
    if (keyframe == nullptr) {
      ++stats_.unknown_keyframe_events;
      continue;
    }
    UpdatePose(*segment, *keyframe, entry.world_from_cam, entry.brightness);
    known.emplace_back(keyframe, &entry);
  }
  for (const auto& [keyframe, entry] : known) {
    RequestSeed(segment->id, keyframe->id, entry->points, SeedPass::kUpdate);
  }
}

void Mapper::HandleEvent(const odometry::KeyframeFinalEvent& event) {
  Segment* segment = FindSegment(event.segment);
  TrainingKeyframe* keyframe =
      segment == nullptr ? nullptr : FindKeyframe(*segment, event.keyframe_id);
  if (keyframe == nullptr) {
    ++stats_.unknown_keyframe_events;
    return;
  }
  UpdatePose(*segment, *keyframe, event.world_from_cam, event.brightness);
  RequestSeed(segment->id, keyframe->id, event.points, SeedPass::kFinal);
}

// ---------------------------------------------------------------------------------------
// Keyframes, segments, seeding.

Mapper::Segment& Mapper::GetOrCreateSegment(int segment) {
  auto it = segments_.find(segment);
  if (it == segments_.end()) {
    auto created = std::make_unique<Segment>(
        segment, SegmentSeed(options_.seed, segment, 1), options_.seeding.gaussians.sh_degree,
        options_.sampling.refill == "loss" ? TimesOfUseSampler::Refill::kLoss
                                           : TimesOfUseSampler::Refill::kUniform);
    it = segments_.emplace(segment, std::move(created)).first;
  }
  return *it->second;
}

Mapper::Segment* Mapper::FindSegment(int segment) {
  const auto it = segments_.find(segment);
  return it == segments_.end() ? nullptr : it->second.get();
}

const Mapper::Segment* Mapper::FindSegment(int segment) const {
  const auto it = segments_.find(segment);
  return it == segments_.end() ? nullptr : it->second.get();
}

Mapper::TrainingKeyframe* Mapper::FindKeyframe(Segment& segment, int keyframe_id) {
  const auto it = segment.keyframes.find(keyframe_id);
  return it == segment.keyframes.end() ? nullptr : &it->second;
}

void Mapper::UpdatePose(Segment& segment, TrainingKeyframe& keyframe, const SE3d& world_from_cam,
                        const odometry::FrameBrightness& brightness) {
  // The training view moves, and with anchoring the Gaussians the keyframe seeded: by the
  // world motion that takes the old camera pose to the new one.
  if (options_.anchor_gaussians) {
    const SE3d motion = world_from_cam * keyframe.world_from_cam.Inverse();
    std::vector<std::int32_t> rows;
    for (std::size_t i = 0; i < segment.hosts.size(); ++i) {
      if (segment.hosts[i] == keyframe.id) rows.push_back(static_cast<std::int32_t>(i));
    }
    if (!rows.empty()) {
      if (segment.trainer) {
        segment.trainer->MoveGaussians(motion, rows);
      } else {
        splat::MoveRows(motion, rows, &segment.pending);
      }
      stats_.gaussians_moved += static_cast<int>(rows.size());
    }
  }
  keyframe.world_from_cam = world_from_cam;
  if (brightness.known) keyframe.brightness = brightness;
  ++stats_.pose_updates;
}

splat::ColourAffine Mapper::ExposureOf(const Segment& segment,
                                       const odometry::FrameBrightness& brightness) const {
  if (exposure_mode_ == ExposureMode::kOff || !brightness.known || !segment.reference) return {};
  const odometry::FrameBrightness& r = *segment.reference;
  const bool timed = brightness.timed && r.timed;
  if (exposure_mode_ != ExposureMode::kAffine) {  // auto, times
    // The exposure times explain the brightness; the odometry's a and b, free without a
    // photometric calibration, drift (gains of 0.85-1.0 with offsets of up to 20 levels on
    // a constant-exposure sequence) and would only add that drift.
    if (!timed) return {};
    const double gain = brightness.exposure / r.exposure;
    if (!(gain > 0.0) || !std::isfinite(gain)) return {};
    return {static_cast<float>(gain), 0.0f};
  }
  // I_k = t_k·e^{a_k}·B + b_k for every keyframe k (DSO's model, 8-bit levels), and the map
  // holds the reference r's view of B: M = (t_r·e^{a_r}·B + b_r)/255. So
  // I_k/255 = g·M + (b_k − g·b_r)/255 with g = t_k·e^{a_k} / (t_r·e^{a_r}).
  const double gain = brightness.Gain() / r.Gain();
  if (!(gain > 0.0) || !std::isfinite(gain)) return {};
  return {static_cast<float>(gain), static_cast<float>((brightness.b - gain * r.b) / 255.0)};
}

splat::ColourAffine Mapper::ExposureOf(int segment,
                                       const odometry::FrameBrightness& brightness) const {
  const Segment* found = FindSegment(segment);
  return found == nullptr ? splat::ColourAffine{} : ExposureOf(*found, brightness);
}

void Mapper::SeedKeyframe(Segment& segment, TrainingKeyframe& keyframe,
                          const std::vector<odometry::KeyframePoint>& points, SeedPass pass) {
  if (keyframe.final) return;
  // The points carry the keyframe image's colours; the map holds the reference exposure's.
  const splat::ColourAffine exposure = ExposureOf(segment, keyframe.brightness);
  std::vector<odometry::KeyframePoint> reference_colours;
  if (!exposure.identity()) {
    reference_colours = points;
    for (odometry::KeyframePoint& p : reference_colours) {
      for (float& c : p.rgb) c = exposure.Invert(c);
    }
  }
  SeedPassResult result = seeder_.Seed(segment.map(), keyframe.world_from_cam,
                                       exposure.identity() ? points : reference_colours, pass,
                                       &keyframe.seed_mask, &seed_renderer_);
  const SeedPassStats& pass_stats = result.stats;
  if (!pass_stats.ran) {
    if (pass_stats.candidates > 0) ++stats_.seeding_skipped;
    return;
  }
  ++stats_.seeding_passes;
  stats_.points_considered += pass_stats.candidates;
  stats_.points_covered += pass_stats.covered;
  stats_.points_foreground += pass_stats.foreground;
  stats_.gaussians_seeded += pass_stats.seeded;
  stats_.seeding_ms += pass_stats.total_ms;
  timing_.Add("seed", pass_stats.total_ms);
  if (pass_stats.render_ms > 0.0) timing_.Add("seed.render_alpha", pass_stats.render_ms);
  if (!segment.trainer) {  // the extent is taken when training starts, and fixed then
    segment.seeded_depths.insert(segment.seeded_depths.end(), result.depths.begin(),
                                 result.depths.end());
  }
  if (!result.gaussians.empty()) AddGaussians(segment, result.gaussians, keyframe.id);
}

void Mapper::AddGaussians(Segment& segment, const splat::Gaussians& gaussians, int host) {
  segment.hosts.insert(segment.hosts.end(), static_cast<std::size_t>(gaussians.size()), host);
  for (int i = 0; i < gaussians.size(); ++i) segment.ids.push_back(next_gaussian_id_++);
  if (segment.trainer) {
    segment.trainer->AddGaussians(gaussians);
  } else {
    splat::AppendGaussians(gaussians, &segment.pending, nullptr, nullptr);
  }
}

// ---------------------------------------------------------------------------------------
// Training.

bool Mapper::CanTrain(const Segment& segment) const {
  return !segment.keyframes.empty() && !segment.map().empty();
}

float Mapper::SceneExtent(const Segment& segment) const {
  Vec3d centroid = Vec3d::Zero();
  for (const auto& [id, keyframe] : segment.keyframes) {
    centroid += keyframe.world_from_cam.translation();
  }
  centroid /= static_cast<double>(segment.keyframes.size());
  double radius = 0.0;
  for (const auto& [id, keyframe] : segment.keyframes) {
    radius = std::max(radius, (keyframe.world_from_cam.translation() - centroid).norm());
  }
  const double extent =
      std::max(options_.extent.camera_factor * radius,
               options_.extent.depth_factor * static_cast<double>(Median(segment.seeded_depths)));
  return extent > 0.0 && std::isfinite(extent) ? static_cast<float>(extent) : 1.0f;
}

void Mapper::EnsureTrainer(Segment& segment) {
  if (segment.trainer) return;
  splat::TrainerOptions trainer_options = options_.trainer;
  trainer_options.densification.seed ^= SegmentSeed(options_.seed, segment.id, 2);
  const float extent = SceneExtent(segment);
  segment.trainer =
      std::make_unique<splat::Trainer>(trainer_options, std::move(segment.pending), extent);
  if (render_priority_ != "normal") {
    segment.trainer->SetNumThreads(trainer_options.render.num_threads, render_priority_);
  }
  segment.pending = splat::Gaussians();
  segment.pending.sh_degree = options_.seeding.gaussians.sh_degree;
  std::vector<float>().swap(segment.seeded_depths);
}

const float* Mapper::Target(const TrainingKeyframe& keyframe, int level) {
  if (level > 0) return keyframe.sub_levels[static_cast<std::size_t>(level - 1)].data();
  const ImageRgb8& rgb = *keyframe.rgb;
  full_target_.resize(rgb.num_values());
  for (std::size_t k = 0; k < full_target_.size(); ++k) {
    full_target_[k] = static_cast<float>(rgb.data()[k]) * (1.0f / 255.0f);
  }
  return full_target_.data();
}

void Mapper::SetRenderThreads(int n, std::string_view worker_priority) {
  options_.trainer.render.num_threads = n;
  render_priority_ = std::string(worker_priority);
  renderer_.SetNumThreads(n, worker_priority);
  seed_renderer_.SetNumThreads(n, worker_priority);
  for (auto& [id, segment] : segments_) {
    if (segment->trainer) segment->trainer->SetNumThreads(n, worker_priority);
  }
}

bool Mapper::TrainStep() {
  SeedPending();
  Segment* current = FindSegment(current_segment_);
  if (current != nullptr && CanTrain(*current)) return TrainStep(current_segment_);
  for (auto it = segments_.rbegin(); it != segments_.rend(); ++it) {
    if (CanTrain(*it->second)) return TrainStep(it->first);
  }
  return false;
}

bool Mapper::TrainStep(int segment_id) {
  SeedPending();
  Segment* segment = FindSegment(segment_id);
  if (segment == nullptr || !CanTrain(*segment)) return false;
  Stopwatch watch;
  EnsureTrainer(*segment);
  const int keyframe_id = segment->sampler.Next();
  TrainingKeyframe& keyframe = segment->keyframes.at(keyframe_id);
  const int level = keyframe.schedule.NextLevel();
  ++keyframe.uses;

  const splat::View view{camera_.AtPyramidLevel(level), keyframe.world_from_cam.Inverse()};
  const splat::TrainStepStats step = segment->trainer->Step(
      view, Target(keyframe, level), nullptr, ExposureOf(*segment, keyframe.brightness));
  // Past its coarse uses a keyframe trains at full resolution for ever: its coarse levels
  // are never read again, and only the shared 8-bit image stays.
  if (keyframe.schedule.PeekLevel() == 0) std::vector<ImageRgbF>().swap(keyframe.sub_levels);

  if (step.densify.densified) {  // the hosts follow their rows through clone, split, prune
    std::vector<std::int32_t> hosts(step.densify.origin.size());
    for (std::size_t i = 0; i < hosts.size(); ++i) {
      hosts[i] = segment->hosts[static_cast<std::size_t>(step.densify.origin[i])];
    }
    segment->hosts = std::move(hosts);
    FollowDensification(step.densify, &segment->ids);
  }
  MGSO_CHECK(segment->hosts.size() == static_cast<std::size_t>(step.num_gaussians),
             segment->hosts.size() << " host ids for " << step.num_gaussians << " Gaussians");
  segment->sampler.SetLoss(keyframe_id, step.loss);
  ++iterations_;
  ++stats_.iterations_per_level[static_cast<std::size_t>(level)];
  stats_.last_loss = step.loss;
  if (step.densify.densified) {
    ++stats_.densify_steps;
    stats_.cloned += step.densify.cloned;
    stats_.split += step.densify.split;
    stats_.pruned += step.densify.pruned;
  }
  last_step_ = {segment_id,
                keyframe_id,
                level,
                view.camera.width,
                view.camera.height,
                step.loss,
                keyframe.world_from_cam,
                step.num_gaussians};
  timing_.Add("train.level" + std::to_string(level), watch.ElapsedMs());
  return true;
}

// ---------------------------------------------------------------------------------------
// Queries.

int Mapper::num_keyframes() const {
  int count = 0;
  for (const auto& [id, segment] : segments_) count += static_cast<int>(segment->keyframes.size());
  return count;
}

int Mapper::output_segment() const {
  int best = -1;
  std::size_t best_count = 0;
  for (const auto& [id, segment] : segments_) {
    if (segment->keyframes.size() > best_count) {
      best = id;
      best_count = segment->keyframes.size();
    }
  }
  return best;
}

const splat::Gaussians& Mapper::Map(int segment) const {
  const Segment* found = FindSegment(segment);
  return found == nullptr ? empty_map_ : found->map();
}

std::vector<std::uint32_t> Mapper::Ids(int segment) const {
  const Segment* found = FindSegment(segment);
  return found == nullptr ? std::vector<std::uint32_t>{} : found->ids;
}

void Mapper::FollowDensification(const splat::DensifyResult& densify,
                                 std::vector<std::uint32_t>* ids) {
  // Rows after a pass: the survivors in order, then the clones, then the split children
  // (densification.h). Survivors keep their ids; clones and children are new Gaussians.
  const int added = densify.cloned + densify.split * options_.trainer.densification.split_count;
  const int survivors = static_cast<int>(densify.origin.size()) - added;
  MGSO_CHECK(survivors >= 0,
             "densification added " << added << " of " << densify.origin.size() << " rows");
  std::vector<std::uint32_t> followed(densify.origin.size());
  for (std::size_t i = 0; i < followed.size(); ++i) {
    followed[i] = static_cast<int>(i) < survivors
                      ? (*ids)[static_cast<std::size_t>(densify.origin[i])]
                      : next_gaussian_id_++;
  }
  *ids = std::move(followed);
}

std::vector<std::int32_t> Mapper::HostKeyframes(int segment) const {
  const Segment* found = FindSegment(segment);
  return found == nullptr ? std::vector<std::int32_t>{} : found->hosts;
}

const splat::Gaussians& Mapper::FinalMap() const { return Map(output_segment()); }

int Mapper::num_gaussians() const { return FinalMap().size(); }

std::vector<int> Mapper::segments() const {
  std::vector<int> ids;
  for (const auto& [id, segment] : segments_) ids.push_back(id);
  return ids;
}

std::optional<MapperKeyframeInfo> Mapper::KeyframeInfo(int segment, int keyframe_id) const {
  const Segment* found = FindSegment(segment);
  if (found == nullptr) return std::nullopt;
  const auto it = found->keyframes.find(keyframe_id);
  if (it == found->keyframes.end()) return std::nullopt;
  const TrainingKeyframe& k = it->second;
  return MapperKeyframeInfo{
      k.id, k.frame_id, k.timestamp, k.world_from_cam, k.uses, k.schedule.PeekLevel(), k.final};
}

std::vector<int> Mapper::KeyframeIds(int segment) const {
  std::vector<int> ids;
  if (const Segment* found = FindSegment(segment)) {
    for (const auto& [id, keyframe] : found->keyframes) ids.push_back(id);
  }
  return ids;
}

ImageRgb8 Mapper::Render(int segment, const SE3d& world_from_cam) {
  const splat::Gaussians& map = Map(segment);
  ImageRgb8 image(camera_.width, camera_.height);
  if (map.empty()) {
    const float* background = renderer_.options().raster.background;
    for (std::size_t p = 0; p < image.num_pixels(); ++p) {
      for (int c = 0; c < 3; ++c) {
        image.data()[3 * p + static_cast<std::size_t>(c)] =
            static_cast<std::uint8_t>(std::lround(255.0f * background[c]));
      }
    }
    return image;
  }
  const splat::RenderOutput& output =
      renderer_.Render(map, splat::View{camera_, world_from_cam.Inverse()});
  for (std::size_t k = 0; k < output.color.size(); ++k) {
    image.data()[k] =
        static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(output.color[k], 0.0f, 1.0f)));
  }
  return image;
}

MapperStats Mapper::stats() const {
  MapperStats out = stats_;
  out.segments = static_cast<int>(segments_.size());
  out.keyframes = num_keyframes();
  out.iterations = iterations_;
  out.output_segment = output_segment();
  out.output_gaussians = num_gaussians();
  return out;
}

TimingStats Mapper::TrainerTiming() const {
  TimingStats merged;
  for (const auto& [id, segment] : segments_) {
    if (segment->trainer) merged.Merge(segment->trainer->timing());
  }
  return merged;
}

}  // namespace mgso::mapping
