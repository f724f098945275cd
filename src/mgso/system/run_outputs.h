#pragma once
// What `mgso run` writes besides the map: metrics.json's fields that come from the run's
// result (counts, playback, latencies, per-thread CPU, load shedding, the mapper's
// statistics, timings) and tracking_latency.txt. The command adds what needs the written
// files or the dataset (map size on disk, ATE, the render evaluation).

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mgso/camera/pinhole_camera.h"
#include "mgso/io/dataset.h"
#include "mgso/system/slam_run.h"

namespace mgso::system {

// metrics.json's "camera": the map's undistorted pinhole (width, height, fx, fy, cx, cy),
// what renders of map.ply at the trajectory's poses need (mgso view).
nlohmann::json CameraJson(const PinholeCamera& camera);
// The inverse; InputError naming `source` for a malformed or invalid camera.
PinholeCamera ParseCameraJson(const nlohmann::json& camera, const std::string& source);

// Adds the result's fields to *metrics; map_bytes is map.ply's size on disk.
void AddRunMetrics(const SlamRunResult& result, const SlamRunOptions& options,
                   const SlamConfig& config, const io::SequenceInfo& info, std::uintmax_t map_bytes,
                   nlohmann::json* metrics);

// tracking_latency.txt: one line per frame handed to the tracker, its id, timestamp,
// tracking latency and whether it was released on demand (the clock held for an
// initialization).
std::string FormatLatencies(const std::vector<FrameLatency>& latencies);

}  // namespace mgso::system
