#include "mgso/util/options.h"

#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

namespace mgso {
namespace {

struct InnerOptions {
  int iterations = 10;
  double lambda = 0.01;
  std::vector<int> per_level = {10, 20, 50};
  template <class V>
  void VisitFields(V&& v) {
    v("iterations", iterations);
    v("lambda", lambda);
    v("per_level", per_level);
  }
};

struct OuterOptions {
  bool enabled = true;
  std::string mode = "full";
  float ratio = 0.5f;
  unsigned char small = 3;
  InnerOptions inner;
  template <class V>
  void VisitFields(V&& v) {
    v("enabled", enabled);
    v("mode", mode);
    v("ratio", ratio);
    v("small", small);
    v("inner", inner);
  }
};

TEST(Options, FlattenListsDottedKeysInOrder) {
  const OuterOptions options;
  const auto flat = FlattenOptions(options);
  ASSERT_EQ(flat.size(), 7u);
  EXPECT_EQ(flat[0], (std::pair<std::string, std::string>("enabled", "true")));
  EXPECT_EQ(flat[1].second, "full");
  EXPECT_EQ(flat[2].second, "0.5");
  EXPECT_EQ(flat[4].first, "inner.iterations");
  EXPECT_EQ(flat[5], (std::pair<std::string, std::string>("inner.lambda", "0.01")));
  EXPECT_EQ(flat[6].second, "[10, 20, 50]");
}

TEST(Options, SetParsesEveryType) {
  OuterOptions options;
  SetOption(options, "enabled", "false", "test");
  SetOption(options, "mode", "dso", "test");
  SetOption(options, "ratio", "0.25", "test");
  SetOption(options, "inner.iterations", "42", "test");
  SetOption(options, "inner.lambda", "1e-5", "test");
  SetOption(options, "inner.per_level", "[1, 2]", "test");
  EXPECT_FALSE(options.enabled);
  EXPECT_EQ(options.mode, "dso");
  EXPECT_FLOAT_EQ(options.ratio, 0.25f);
  EXPECT_EQ(options.inner.iterations, 42);
  EXPECT_DOUBLE_EQ(options.inner.lambda, 1e-5);
  EXPECT_EQ(options.inner.per_level, (std::vector<int>{1, 2}));
}

TEST(Options, DoublesRoundTripThroughText) {
  OuterOptions options;
  options.inner.lambda = 0.1 + 0.2;  // not exactly representable as a short decimal
  const auto flat = FlattenOptions(options);
  OuterOptions parsed;
  SetOption(parsed, "inner.lambda", flat[5].second, "test");
  EXPECT_EQ(parsed.inner.lambda, options.inner.lambda);
}

TEST(Options, BadValuesAndKeysNameTheSource) {
  OuterOptions options;
  try {
    SetOption(options, "inner.iterations", "abc", "--set inner.iterations=abc");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "--set inner.iterations=abc");
    EXPECT_NE(std::string(e.what()).find("not an integer"), std::string::npos);
  }
  EXPECT_THROW(SetOption(options, "inner.nope", "1", "cfg"), InputError);
  EXPECT_THROW(SetOption(options, "inner", "1", "cfg"), InputError);
  EXPECT_THROW(SetOption(options, "small", "300", "cfg"), InputError);  // out of range
  EXPECT_THROW(SetOption(options, "small", "-1", "cfg"), InputError);
  EXPECT_THROW(SetOption(options, "enabled", "maybe", "cfg"), InputError);
  EXPECT_THROW(SetOption(options, "ratio", "1.5x", "cfg"), InputError);
  EXPECT_THROW(ApplyOverrides(options, {"novalue"}), InputError);
}

struct SeededOptions {
  std::uint64_t seed = 3141592;
  template <class V>
  void VisitFields(V&& v) {
    v("seed", seed);
  }
};

TEST(Options, UnsignedSixtyFourBitValues) {
  SeededOptions options;
  const auto flat = FlattenOptions(options);
  SetOption(options, "seed", "18446744073709551615", "t");
  EXPECT_EQ(options.seed, 18446744073709551615ull);
  SetOption(options, "seed", flat[0].second, "t");
  EXPECT_EQ(options.seed, 3141592u);
  try {
    SetOption(options, "seed", "-3", "config.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seed"), std::string::npos) << e.what();  // names the key
  }
}

TEST(Options, ApplyOverridesInOrder) {
  OuterOptions options;
  ApplyOverrides(options, {"inner.iterations=1", "inner.iterations=2", "mode=a=b"});
  EXPECT_EQ(options.inner.iterations, 2);
  EXPECT_EQ(options.mode, "a=b");  // only the first '=' splits
}

TEST(Options, SpecialFloatingValues) {
  OuterOptions options;
  SetOption(options, "inner.lambda", ".inf", "t");
  EXPECT_TRUE(std::isinf(options.inner.lambda));
  EXPECT_EQ(options_internal::FormatDouble(1.0), "1.0");
  EXPECT_EQ(options_internal::FormatDouble(-2.5e-7), "-2.5e-07");
}

}  // namespace
}  // namespace mgso
