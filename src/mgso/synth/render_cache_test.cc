#include "mgso/synth/render_cache.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "mgso/synth/sequence.h"
#include "mgso/testing/synth_test_util.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::synth {
namespace {

namespace fs = std::filesystem;

std::set<std::string> Entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename());
  return names;
}

TEST(RenderCache, StoresLoadsAndPrunesOtherVersions) {
  mgso::testing::ScopedTempDir root;
  fs::create_directories(root.path() / "0123456789abcdef");  // an older renderer's entries
  const RenderCache cache(root.path());
  EXPECT_FALSE(fs::exists(root.path() / "0123456789abcdef"));
  EXPECT_EQ(cache.dir().parent_path(), root.path());
  EXPECT_FALSE(cache.Load("view", 7).has_value());
  const std::string bytes("a\0b\xff", 4);
  cache.Store("view", 7, bytes);
  ASSERT_TRUE(cache.Load("view", 7).has_value());
  EXPECT_EQ(*cache.Load("view", 7), bytes);
  EXPECT_FALSE(cache.Load("scene", 7).has_value());  // kinds are separate
  EXPECT_EQ(Entries(cache.dir()).size(), 1u);        // no temporary file left behind
}

TEST(RenderCache, HashBytesSeparatesInputs) {
  EXPECT_EQ(HashBytes("abc"), HashBytes("abc"));
  EXPECT_NE(HashBytes("abc"), HashBytes("abd"));
  EXPECT_NE(HashBytes("abc"), HashBytes("abc", 1));
}

SynthOptions SmallSequence() { return testing::SmallSequence(10, 64, 48); }

void ExpectSameFrame(const SynthFrame& a, const SynthFrame& b) {
  ASSERT_EQ(a.rgb.num_values(), b.rgb.num_values());
  for (std::size_t i = 0; i < a.rgb.num_values(); ++i) ASSERT_EQ(a.rgb.data()[i], b.rgb.data()[i]);
  ASSERT_EQ(a.depth.num_values(), b.depth.num_values());
  for (std::size_t i = 0; i < a.depth.num_values(); ++i)
    ASSERT_EQ(a.depth.data()[i], b.depth.data()[i]);
}

// A second generator reads the first one's scene bake and frames, and gets the same frames,
// bit for bit, as a generator without a cache; a damaged entry is rendered again.
TEST(RenderCache, CachedSequenceIsBitIdentical) {
  mgso::testing::ScopedTempDir root;
  const auto cache = std::make_shared<const RenderCache>(root.path());
  const SynthOptions options = SmallSequence();
  const SequenceGenerator plain(options);
  const SynthFrame reference = plain.RenderFrame(3);

  const SequenceGenerator cold(options, cache);
  ExpectSameFrame(cold.RenderFrame(3), reference);
  const std::set<std::string> stored = Entries(cache->dir());
  ASSERT_EQ(stored.size(), 2u);  // the scene's bake and one view
  EXPECT_EQ(std::count_if(stored.begin(), stored.end(),
                          [](const std::string& n) { return n.rfind("scene-", 0) == 0; }),
            1);

  fs::path bake;
  for (const std::string& name : stored) {
    if (name.rfind("scene-", 0) == 0) bake = cache->dir() / name;
  }
  const fs::file_time_type baked_at = fs::last_write_time(bake);
  const SequenceGenerator warm(options, cache);
  EXPECT_EQ(fs::last_write_time(bake), baked_at);  // read, not built and stored again
  EXPECT_EQ(warm.ground_truth().size(), plain.ground_truth().size());
  for (std::size_t i = 0; i < plain.ground_truth().size(); ++i) {
    EXPECT_EQ(warm.ground_truth()[i].world_from_cam.matrix(),
              plain.ground_truth()[i].world_from_cam.matrix());
  }
  ExpectSameFrame(warm.RenderFrame(3), reference);
  ExpectSameFrame(warm.RenderFrame(4), plain.RenderFrame(4));  // the scene from the bake
  EXPECT_EQ(Entries(cache->dir()).size(), 3u);

  // Damage every view entry: they are rendered again, and the results still agree.
  for (const auto& entry : fs::directory_iterator(cache->dir())) {
    if (entry.path().filename().string().rfind("view-", 0) != 0) continue;
    fs::resize_file(entry.path(), fs::file_size(entry.path()) / 2);
  }
  ExpectSameFrame(warm.RenderFrame(3), reference);
  ExpectSameFrame(SequenceGenerator(options, cache).RenderFrame(4), plain.RenderFrame(4));
}

TEST(RenderCache, DamagedSceneBakeIsRebuilt) {
  mgso::testing::ScopedTempDir root;
  const auto cache = std::make_shared<const RenderCache>(root.path());
  const SynthOptions options = SmallSequence();
  const SynthFrame reference = SequenceGenerator(options, cache).RenderFrame(2);
  for (const auto& entry : fs::directory_iterator(cache->dir())) {
    if (entry.path().filename().string().rfind("view-", 0) == 0) fs::remove(entry.path());
    if (entry.path().filename().string().rfind("scene-", 0) == 0) {
      std::ofstream(entry.path(), std::ios::binary | std::ios::trunc) << "not a bake";
    }
  }
  ExpectSameFrame(SequenceGenerator(options, cache).RenderFrame(2), reference);
}

}  // namespace
}  // namespace mgso::synth
