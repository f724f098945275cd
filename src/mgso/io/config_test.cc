#include "mgso/io/config.h"

#include <gtest/gtest.h>

#include "mgso/testing/temp_dir.h"

namespace mgso::io {
namespace {

struct TrackerOptions {
  int max_iterations = 50;
  std::vector<double> lambdas = {0.01, 0.5};
  template <class V>
  void VisitFields(V&& v) {
    v("max_iterations", max_iterations);
    v("lambdas", lambdas);
  }
};

struct SystemOptions {
  std::string mode = "full";
  double ratio = 0.25;
  TrackerOptions tracker;
  bool verbose = false;
  template <class V>
  void VisitFields(V&& v) {
    v("mode", mode);
    v("ratio", ratio);
    v("tracker", tracker);
    v("verbose", verbose);
  }
};

TEST(Config, YamlRoundTripKeepsEveryValue) {
  SystemOptions options;
  options.mode = "dso: with colon";  // needs quoting in YAML
  options.ratio = 0.1 + 0.2;
  options.tracker.max_iterations = 7;
  options.tracker.lambdas = {1e-5, 3};
  options.verbose = true;
  const std::string yaml = OptionsToYaml(options);
  SystemOptions parsed;
  ApplyOptionsYamlText(yaml, "config.yaml", parsed);
  EXPECT_EQ(parsed.mode, options.mode);
  EXPECT_EQ(parsed.ratio, options.ratio);
  EXPECT_EQ(parsed.tracker.max_iterations, 7);
  EXPECT_EQ(parsed.tracker.lambdas, options.tracker.lambdas);
  EXPECT_TRUE(parsed.verbose);
  EXPECT_NE(yaml.find("tracker:\n  max_iterations: 7"), std::string::npos) << yaml;
}

TEST(Config, PartialFileOverridesOnlyItsKeys) {
  SystemOptions options;
  ApplyOptionsYamlText("tracker:\n  max_iterations: 3\n", "cfg.yaml", options);
  EXPECT_EQ(options.tracker.max_iterations, 3);
  EXPECT_EQ(options.mode, "full");
  ApplyOptionsYamlText("", "empty.yaml", options);  // an empty file changes nothing
  EXPECT_EQ(options.tracker.max_iterations, 3);
}

TEST(Config, OpenCvHeaderIsAccepted) {
  SystemOptions options;
  ApplyOptionsYamlText("%YAML:1.0\nratio: 0.5\n", "cv.yaml", options);
  EXPECT_EQ(options.ratio, 0.5);
}

TEST(Config, ErrorsNameFileLineAndKey) {
  SystemOptions options;
  try {
    ApplyOptionsYamlText("tracker:\n  max_iteration: 3\n", "cfg.yaml", options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cfg.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("tracker.max_iteration"), std::string::npos);
  }
  try {
    ApplyOptionsYamlText("mode: [unclosed\n", "bad.yaml", options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ApplyOptionsYamlText("ratio: abc\n", "c.yaml", options), InputError);
  EXPECT_THROW(ApplyOptionsYamlText("- 1\n- 2\n", "c.yaml", options), InputError);
}

TEST(Config, AtomicWriteReplacesWholeFile) {
  testing::ScopedTempDir dir;
  const auto path = dir.path() / "config.yaml";
  WriteTextFileAtomic(path, "a: 1\n");
  WriteTextFileAtomic(path, "b: 2\n");
  EXPECT_EQ(ReadTextFile(path), "b: 2\n");
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "config.yaml.tmp"));
  EXPECT_THROW(ReadTextFile(dir.path() / "missing.yaml"), InputError);
}

}  // namespace
}  // namespace mgso::io
