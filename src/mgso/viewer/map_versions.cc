#include "mgso/viewer/map_versions.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_set>

#include "mgso/util/error.h"

namespace mgso::viewer {
namespace {

constexpr char kMagic[8] = {'M', 'G', 'S', 'O', 'M', 'A', 'P', '1'};
constexpr std::size_t kHeaderBytes = 24;
// Removals kept for late clients, beyond which the oldest are forgotten (those clients then
// get the whole map again).
constexpr std::size_t kMinRemovalsKept = 4096;

float Sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

template <class T>
void Put(std::string* out, const T& value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // little-endian hosts only (x86-64, arm64)
  out->append(bytes, sizeof(T));
}

template <class T>
T Get(const std::string& bytes, std::size_t* offset) {
  if (*offset + sizeof(T) > bytes.size()) throw InputError("map delta", "is truncated");
  T value;
  std::memcpy(&value, bytes.data() + *offset, sizeof(T));
  *offset += sizeof(T);
  return value;
}

void PutRecord(std::string* out, const MapRecord& r) {
  Put(out, r.id);
  for (float v : r.position) Put(out, v);
  for (float v : r.scale) Put(out, v);
  for (float v : r.rotation) Put(out, v);
  Put(out, r.opacity);
  for (float v : r.colour) Put(out, v);
}

}  // namespace

MapRecord MakeMapRecord(const splat::Gaussians& g, int row, std::uint32_t id) {
  MGSO_CHECK(row >= 0 && row < g.size(), "row " << row << " of " << g.size());
  const auto i = static_cast<std::size_t>(row);
  MapRecord r;
  r.id = id;
  for (int k = 0; k < 3; ++k) {
    r.position[k] = g.position[3 * i + k];
    r.scale[k] = std::exp(g.log_scale[3 * i + k]);
    r.colour[k] = std::clamp(0.5f + splat::kShC0 * g.color[3 * i + k], 0.0f, 1.0f);
  }
  float norm = 0.0f;
  for (int k = 0; k < 4; ++k) norm += g.rotation[4 * i + k] * g.rotation[4 * i + k];
  norm = std::sqrt(norm);
  for (int k = 0; k < 4; ++k) r.rotation[k] = norm > 0.0f ? g.rotation[4 * i + k] / norm : (k == 0);
  r.opacity = Sigmoid(g.opacity_logit[i]);
  return r;
}

bool VisiblyDifferent(const MapRecord& a, const MapRecord& b, const DisplayTolerance& tol) {
  const float size = std::max({a.scale[0], a.scale[1], a.scale[2]});
  float moved = 0.0f;
  for (int k = 0; k < 3; ++k)
    moved += (a.position[k] - b.position[k]) * (a.position[k] - b.position[k]);
  if (std::sqrt(moved) > tol.position * size) return true;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(b.scale[k] - a.scale[k]) > tol.scale * a.scale[k]) return true;
    if (std::abs(b.colour[k] - a.colour[k]) > tol.colour) return true;
  }
  float dot = 0.0f;
  for (int k = 0; k < 4; ++k) dot += a.rotation[k] * b.rotation[k];
  if (1.0f - std::abs(dot) > tol.rotation) return true;
  return std::abs(a.opacity - b.opacity) > tol.opacity;
}

void MapVersions::Update(const splat::Gaussians& gaussians, const std::vector<std::uint32_t>& ids,
                         bool reset) {
  MGSO_CHECK(static_cast<int>(ids.size()) == gaussians.size(),
             ids.size() << " ids for " << gaussians.size() << " Gaussians");
  const std::uint32_t next = version_ + 1;
  bool changed = false;
  if (reset) {
    entries_.clear();
    removals_.clear();
    complete_since_ = next;
    changed = true;
  }
  std::unordered_set<std::uint32_t> present;
  present.reserve(ids.size());
  for (int row = 0; row < gaussians.size(); ++row) {
    const std::uint32_t id = ids[static_cast<std::size_t>(row)];
    MGSO_CHECK(present.insert(id).second, "Gaussian id " << id << " twice in one map");
    const MapRecord record = MakeMapRecord(gaussians, row, id);
    auto [it, inserted] = entries_.try_emplace(id, Entry{record, next});
    if (inserted) {
      changed = true;
    } else if (VisiblyDifferent(it->second.record, record, tolerance_)) {
      it->second = Entry{record, next};
      changed = true;
    }
  }
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (present.count(it->first) != 0) {
      ++it;
      continue;
    }
    removals_.push_back({it->first, next});
    it = entries_.erase(it);
    changed = true;
  }
  if (changed) version_ = next;
  ForgetOldRemovals();
}

void MapVersions::ForgetOldRemovals() {
  if (removals_.size() <= std::max(kMinRemovalsKept, entries_.size())) return;
  const std::size_t forget = removals_.size() / 2;
  // A client that has not seen the last forgotten removal must start over.
  complete_since_ = std::max(complete_since_, removals_[forget - 1].version);
  removals_.erase(removals_.begin(), removals_.begin() + static_cast<std::ptrdiff_t>(forget));
}

std::string MapVersions::DeltaSince(std::uint32_t since) const {
  const bool reset = since < complete_since_ || since > version_;
  if (reset) since = 0;
  std::vector<const MapRecord*> changed;
  for (const auto& [id, entry] : entries_) {
    if (entry.version > since) changed.push_back(&entry.record);
  }
  std::sort(changed.begin(), changed.end(),
            [](const MapRecord* a, const MapRecord* b) { return a->id < b->id; });
  std::vector<std::uint32_t> removed;
  if (!reset) {
    for (const Removal& r : removals_) {
      if (r.version > since) removed.push_back(r.id);
    }
  }
  std::string out;
  out.reserve(kHeaderBytes + changed.size() * kMapRecordBytes + removed.size() * 4);
  out.append(kMagic, sizeof(kMagic));
  Put(&out, version_);
  Put(&out, static_cast<std::uint32_t>(reset ? 1 : 0));
  Put(&out, static_cast<std::uint32_t>(changed.size()));
  Put(&out, static_cast<std::uint32_t>(removed.size()));
  for (const MapRecord* r : changed) PutRecord(&out, *r);
  for (const std::uint32_t id : removed) Put(&out, id);
  return out;
}

MapDelta ParseMapDelta(const std::string& bytes) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    throw InputError("map delta", "does not start with MGSOMAP1");
  }
  std::size_t offset = sizeof(kMagic);
  MapDelta delta;
  delta.version = Get<std::uint32_t>(bytes, &offset);
  delta.reset = Get<std::uint32_t>(bytes, &offset) != 0;
  const auto changed = Get<std::uint32_t>(bytes, &offset);
  const auto removed = Get<std::uint32_t>(bytes, &offset);
  if (bytes.size() !=
      kHeaderBytes + std::size_t{changed} * kMapRecordBytes + std::size_t{removed} * 4) {
    throw InputError("map delta",
                     "has " + std::to_string(bytes.size()) + " bytes, not what its counts say");
  }
  for (std::uint32_t i = 0; i < changed; ++i) {
    MapRecord r;
    r.id = Get<std::uint32_t>(bytes, &offset);
    for (float& v : r.position) v = Get<float>(bytes, &offset);
    for (float& v : r.scale) v = Get<float>(bytes, &offset);
    for (float& v : r.rotation) v = Get<float>(bytes, &offset);
    r.opacity = Get<float>(bytes, &offset);
    for (float& v : r.colour) v = Get<float>(bytes, &offset);
    delta.changed.push_back(r);
  }
  for (std::uint32_t i = 0; i < removed; ++i)
    delta.removed.push_back(Get<std::uint32_t>(bytes, &offset));
  return delta;
}

}  // namespace mgso::viewer
