#include "mgso/system/run_outputs.h"

#include <spdlog/fmt/fmt.h>

#include "mgso/system/odometry_run.h"
#include "mgso/util/error.h"

namespace mgso::system {

nlohmann::json CameraJson(const PinholeCamera& camera) {
  return {{"width", camera.width}, {"height", camera.height}, {"fx", camera.fx},
          {"fy", camera.fy},       {"cx", camera.cx},         {"cy", camera.cy}};
}

PinholeCamera ParseCameraJson(const nlohmann::json& c, const std::string& source) {
  PinholeCamera camera;
  try {
    camera.width = c.at("width").get<int>();
    camera.height = c.at("height").get<int>();
    camera.fx = c.at("fx").get<double>();
    camera.fy = c.at("fy").get<double>();
    camera.cx = c.at("cx").get<double>();
    camera.cy = c.at("cy").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source, std::string("malformed \"camera\": ") + e.what());
  }
  camera.Validate(source + " camera");
  return camera;
}

void AddRunMetrics(const SlamRunResult& result, const SlamRunOptions& options,
                   const SlamConfig& config, const io::SequenceInfo& info, std::uintmax_t map_bytes,
                   nlohmann::json* metrics) {
  (*metrics)["format"] = info.format;
  (*metrics)["camera"] = CameraJson(result.camera);
  (*metrics)["realtime"] = options.realtime;
  (*metrics)["deterministic"] = options.deterministic;
  (*metrics)["interrupted"] = result.interrupted;
  (*metrics)["points_mode"] = config.system.points.mode;
  (*metrics)["frames"] = result.frames_read;
  (*metrics)["tracked_frames"] = result.odometry_stats.tracked_frames;
  (*metrics)["dropped_frames"] = result.dropped_frames;
  (*metrics)["unreadable_frames"] = result.unreadable_frames;
  (*metrics)["initializer_skipped_frames"] = result.initializer_skipped_frames;
  (*metrics)["playback"] = {{"preloaded_frames", result.preloaded_frames},
                            {"preload_s", result.preload_s},
                            {"clock_held_s", result.clock_held_s}};
  (*metrics)["keyframes"] = result.odometry_stats.keyframes;
  (*metrics)["segments"] = result.odometry_stats.segments;
  (*metrics)["lost"] = result.odometry_stats.lost;
  (*metrics)["failed_initializations"] = result.odometry_stats.failed_initializations;
  (*metrics)["tracking_fps"] = result.tracking_fps;
  (*metrics)["mapping_iterations"] = result.mapping_iterations;
  (*metrics)["final_iterations"] = result.final_iterations;
  (*metrics)["mapping_iterations_per_s"] =
      result.wall_s > 0.0 ? result.mapping_iterations / result.wall_s : 0.0;
  (*metrics)["num_gaussians"] = result.map.size();
  (*metrics)["map_segment"] = result.map_segment;
  (*metrics)["map_bytes"] = map_bytes;
  (*metrics)["map_mb"] = static_cast<double>(map_bytes) / 1e6;  // 10^6 bytes
  (*metrics)["points"] = result.points.size();
  (*metrics)["dropped_events"] = result.dropped_events;
  (*metrics)["deferred_events"] = result.deferred_events;
  (*metrics)["tracking_latency_ms"] = {{"frames", result.latency.frames},
                                       {"p50", result.latency.p50_ms},
                                       {"p95", result.latency.p95_ms},
                                       {"max", result.latency.max_ms},
                                       {"mean", result.latency.mean_ms}};
  (*metrics)["thread_cpu_s"] = {
      {"reader", result.cpu.reader_s},     {"tracking", result.cpu.tracking_s},
      {"back_end", result.cpu.back_end_s}, {"densify", result.back_end.points_cpu_s},
      {"mapping", result.cpu.mapping_s},   {"final_iterations_wall", result.cpu.final_s}};
  (*metrics)["load_shedding"] = {
      {"frames_at_level", result.shedding.frames_at_level},
      {"max_level", result.shedding.max_level},
      {"level_changes", result.shedding.level_changes},
      {"mapper_paused_s", result.mapper_paused_s},
      {"mapper_yielded_to_densification_s", result.mapper_yielded_s},
      {"back_end",
       {{"demoted_keyframes", result.back_end.demoted_keyframes},
        {"skipped_traces", result.back_end.skipped_traces},
        {"throttled_frames", result.back_end.throttled_frames},
        {"skipped_point_traces", result.back_end.skipped_point_traces},
        {"throttled_point_events", result.back_end.throttled_point_events},
        {"reduced_budget_frames", result.back_end.reduced_budget_frames},
        {"stale_reference_waits", result.back_end.stale_reference_waits},
        {"stale_reference_wait_s", result.back_end.stale_reference_wait_s},
        {"first_reference_waits", result.back_end.first_reference_waits},
        {"first_reference_wait_s", result.back_end.first_reference_wait_s}}}};
  (*metrics)["wall_s"] = result.wall_s;
  (*metrics)["stream_s"] = result.stream_s;
  const mapping::MapperStats& ms = result.mapper_stats;
  nlohmann::json keyframe_uses = nlohmann::json::array();
  for (const KeyframeUses& k : result.keyframe_uses) {
    keyframe_uses.push_back({{"segment", k.segment},
                             {"keyframe_id", k.keyframe_id},
                             {"frame_id", k.frame_id},
                             {"timestamp", k.timestamp},
                             {"stream_uses", k.stream_uses},
                             {"uses", k.uses}});
  }
  (*metrics)["mapping"] = {{"gaussians_seeded", ms.gaussians_seeded},
                           {"seeding_passes", ms.seeding_passes},
                           {"seeding_coalesced", ms.seeding_coalesced},
                           {"seeding_skipped", ms.seeding_skipped},
                           {"points_considered", ms.points_considered},
                           {"points_covered", ms.points_covered},
                           {"points_foreground", ms.points_foreground},
                           {"seeding_ms", ms.seeding_ms},
                           {"densify_steps", ms.densify_steps},
                           {"cloned", ms.cloned},
                           {"split", ms.split},
                           {"pruned", ms.pruned},
                           {"pose_updates", ms.pose_updates},
                           {"gaussians_moved", ms.gaussians_moved},
                           {"iterations_per_level", ms.iterations_per_level},
                           {"keyframe_uses", std::move(keyframe_uses)}};
  (*metrics)["timing"] = {{"odometry", system::TimingJson(result.odometry_timing)},
                          {"mapping", system::TimingJson(result.mapper_timing)}};
}

std::string FormatLatencies(const std::vector<FrameLatency>& latencies) {
  std::string text = "# frame_id timestamp latency_ms on_demand\n";
  for (const FrameLatency& f : latencies) {
    text +=
        fmt::format("{} {:.6f} {:.3f} {}\n", f.frame_id, f.timestamp, f.ms, f.on_demand ? 1 : 0);
  }
  return text;
}

}  // namespace mgso::system
