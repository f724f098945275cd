#pragma once
// The map as the browser viewer holds it: one display record per Gaussian, keyed by the
// Gaussian's stable id (mapping::Mapper::Ids), each stamped with the version that last
// changed it, so that any client can be brought from the version it has to the current one
// with only the Gaussians added, changed or removed since (docs/viewer_api.md, /api/map).
//
// A Gaussian counts as changed only when it moved, grew, turned or faded visibly since the
// record last sent (DisplayTolerance): training nudges every Gaussian a little at each step,
// and resending all of them each time would be resending the map.
//
// Not thread-safe: the viewer's state holds it under its lock.

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "mgso/splat/gaussians.h"

namespace mgso::viewer {

// What the browser's splat renderer takes: linear values, not the PLY's log and logit.
struct MapRecord {
  std::uint32_t id = 0;
  float position[3] = {0, 0, 0};
  float scale[3] = {0, 0, 0};        // standard deviations, exp of log_scale
  float rotation[4] = {1, 0, 0, 0};  // unit (w, x, y, z)
  float opacity = 0.0f;              // sigmoid of the logit
  float colour[3] = {0, 0, 0};       // linear RGB 0..1 from the SH DC term, clamped
};
inline constexpr int kMapRecordBytes = 60;

// Row `row` of `gaussians` as a display record.
MapRecord MakeMapRecord(const splat::Gaussians& gaussians, int row, std::uint32_t id);

struct DisplayTolerance {
  float position = 0.1f;   // of the Gaussian's largest scale
  float scale = 0.05f;     // relative change of any axis
  float rotation = 0.01f;  // 1 − |q·q'|
  float opacity = 0.02f;
  float colour = 2.0f / 255.0f;
};
bool VisiblyDifferent(const MapRecord& sent, const MapRecord& now, const DisplayTolerance& tol);

class MapVersions {
 public:
  explicit MapVersions(DisplayTolerance tolerance = {}) : tolerance_(tolerance) {}

  // The map is now `gaussians` with `ids` (one per row, unique). Gaussians new or visibly
  // changed get the next version; ids no longer present are removed. `reset`: the map was
  // replaced by another (e.g. another segment's): every client drops what it holds.
  void Update(const splat::Gaussians& gaussians, const std::vector<std::uint32_t>& ids,
              bool reset = false);

  std::uint32_t version() const { return version_; }
  int size() const { return static_cast<int>(entries_.size()); }

  // The binary delta from version `since` to version() (docs/viewer_api.md). A client
  // older than the oldest removal still on record (or than a reset) gets everything, with
  // the reset flag set.
  std::string DeltaSince(std::uint32_t since) const;

 private:
  struct Entry {
    MapRecord record;  // as last sent
    std::uint32_t version = 0;
  };
  struct Removal {
    std::uint32_t id = 0;
    std::uint32_t version = 0;
  };
  void ForgetOldRemovals();

  DisplayTolerance tolerance_;
  std::unordered_map<std::uint32_t, Entry> entries_;
  std::vector<Removal> removals_;  // in version order
  std::uint32_t version_ = 0;
  std::uint32_t complete_since_ = 0;  // deltas from versions below this need a reset
};

// Decoded delta (for tests and tools).
struct MapDelta {
  std::uint32_t version = 0;
  bool reset = false;
  std::vector<MapRecord> changed;
  std::vector<std::uint32_t> removed;
};
// InputError for bytes that are not a whole delta.
MapDelta ParseMapDelta(const std::string& bytes);

}  // namespace mgso::viewer
