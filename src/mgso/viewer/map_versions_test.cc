#include "mgso/viewer/map_versions.h"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "mgso/util/error.h"

namespace mgso::viewer {
namespace {

splat::Gaussians Map(int n) {
  splat::Gaussians g = splat::Gaussians::Zeros(n, 0);
  for (int i = 0; i < n; ++i) {
    g.position[3 * i] = static_cast<float>(i);
    for (int k = 0; k < 3; ++k) g.log_scale[3 * i + k] = std::log(0.1f);
    g.rotation[4 * i] = 2.0f;  // unnormalized on purpose
    g.opacity_logit[i] = 0.0f;
    g.color[3 * i] = 1.0f;
  }
  return g;
}

// What a client holds after applying deltas in turn.
struct Client {
  std::uint32_t version = 0;
  std::map<std::uint32_t, MapRecord> held;
  std::size_t last_changed = 0;
  void Apply(const MapVersions& versions) {
    const MapDelta delta = ParseMapDelta(versions.DeltaSince(version));
    if (delta.reset) held.clear();
    for (const MapRecord& r : delta.changed) held[r.id] = r;
    for (const std::uint32_t id : delta.removed) held.erase(id);
    version = delta.version;
    last_changed = delta.changed.size();
  }
};

TEST(MapVersions, RecordsAreTheRenderersLinearValues) {
  splat::Gaussians g = Map(1);
  g.opacity_logit[0] = 2.0f;
  g.color[0] = -1.0f;
  g.color[1] = 0.5f;
  g.color[2] = 100.0f;
  const MapRecord r = MakeMapRecord(g, 0, 42);
  EXPECT_EQ(r.id, 42u);
  EXPECT_NEAR(r.scale[1], 0.1f, 1e-6);
  EXPECT_NEAR(r.rotation[0], 1.0f, 1e-6);  // normalized
  EXPECT_NEAR(r.opacity, 1.0f / (1.0f + std::exp(-2.0f)), 1e-6);
  EXPECT_NEAR(r.colour[0], 0.5f - splat::kShC0, 1e-6);
  EXPECT_NEAR(r.colour[1], 0.5f + 0.5f * splat::kShC0, 1e-6);
  EXPECT_EQ(r.colour[2], 1.0f);  // clamped
}

TEST(MapVersions, DeltasCarryOnlyNewChangedAndRemovedGaussians) {
  MapVersions versions;
  Client fresh, follower;
  splat::Gaussians g = Map(5);
  std::vector<std::uint32_t> ids = {10, 11, 12, 13, 14};
  versions.Update(g, ids);
  follower.Apply(versions);
  EXPECT_EQ(follower.held.size(), 5u);
  EXPECT_EQ(follower.last_changed, 5u);

  // Invisible training steps send nothing; a visible move sends that Gaussian alone.
  g.position[3 * 1] += 0.001f;  // 1 % of its scale
  versions.Update(g, ids);
  const std::uint32_t unchanged = versions.version();
  follower.Apply(versions);
  EXPECT_EQ(follower.last_changed, 0u);
  g.position[3 * 2 + 1] += 0.05f;  // half its scale
  versions.Update(g, ids);
  EXPECT_GT(versions.version(), unchanged);
  follower.Apply(versions);
  EXPECT_EQ(follower.last_changed, 1u);
  EXPECT_NEAR(follower.held.at(12).position[1], 0.05f, 1e-6);

  // Densification reorders rows: ids, not rows, say which Gaussian is which.
  splat::Gaussians reordered = splat::Gaussians::Zeros(0, 0);
  for (int row : {4, 2, 0}) reordered.AppendRow(g, row);
  reordered.AppendRow(Map(8), 7);  // a new one
  versions.Update(reordered, {14, 12, 10, 99});
  follower.Apply(versions);
  EXPECT_EQ(follower.last_changed, 1u);  // only id 99
  ASSERT_EQ(follower.held.size(), 4u);
  EXPECT_EQ(follower.held.count(11), 0u);
  EXPECT_EQ(follower.held.count(13), 0u);
  EXPECT_NEAR(follower.held.at(99).position[0], 7.0f, 1e-6);

  // A client that starts now gets exactly the same map.
  fresh.Apply(versions);
  ASSERT_EQ(fresh.held.size(), follower.held.size());
  for (const auto& [id, r] : follower.held) {
    EXPECT_EQ(fresh.held.at(id).position[0], r.position[0]) << id;
  }
}

TEST(MapVersions, AResetOrAnUnknownVersionSendsEverythingAgain) {
  MapVersions versions;
  versions.Update(Map(3), {1, 2, 3});
  Client client;
  client.Apply(versions);
  versions.Update(Map(2), {7, 8}, /*reset=*/true);
  const MapDelta delta = ParseMapDelta(versions.DeltaSince(client.version));
  EXPECT_TRUE(delta.reset);
  EXPECT_EQ(delta.changed.size(), 2u);
  EXPECT_TRUE(delta.removed.empty());
  const MapDelta future = ParseMapDelta(versions.DeltaSince(versions.version() + 5));
  EXPECT_TRUE(future.reset);
  EXPECT_EQ(future.changed.size(), 2u);
}

TEST(MapVersions, ForgottenRemovalsMakeLateClientsStartOver) {
  MapVersions versions;
  Client late, recent;
  splat::Gaussians g = Map(1);
  versions.Update(g, {0});
  late.Apply(versions);
  // Many generations of one Gaussian each, each replacing the last: more removals than
  // are kept.
  for (std::uint32_t id = 1; id < 10000; ++id) {
    versions.Update(g, {id});
    if (id == 9990) recent.Apply(versions);
  }
  // The late client's removals are forgotten: it must start over (and gets only the live
  // Gaussian, not 9999 removals).
  const MapDelta for_late = ParseMapDelta(versions.DeltaSince(late.version));
  EXPECT_TRUE(for_late.reset);
  EXPECT_TRUE(for_late.removed.empty());
  ASSERT_EQ(for_late.changed.size(), 1u);
  EXPECT_EQ(for_late.changed[0].id, 9999u);
  // A recent one gets the nine removals it missed, no reset.
  const MapDelta for_recent = ParseMapDelta(versions.DeltaSince(recent.version));
  EXPECT_FALSE(for_recent.reset);
  EXPECT_EQ(for_recent.removed.size(), 9u);
  recent.Apply(versions);
  ASSERT_EQ(recent.held.size(), 1u);
  EXPECT_EQ(recent.held.begin()->first, 9999u);
}

TEST(MapVersions, MalformedDeltasAreErrors) {
  MapVersions versions;
  versions.Update(Map(2), {1, 2});
  std::string bytes = versions.DeltaSince(0);
  EXPECT_THROW(ParseMapDelta(bytes.substr(0, bytes.size() - 1)), InputError);
  EXPECT_THROW(ParseMapDelta("MGSOMAP2" + bytes.substr(8)), InputError);
  EXPECT_THROW(versions.Update(Map(2), {5, 5}), InternalError);
}

}  // namespace
}  // namespace mgso::viewer
