// The YAML config (--config) and the command line's --set key=value overrides, into an
// options struct with a field of every type the reflection supports (mgso/util/options.h)
// and into the dataset options (whose Validate() is also run).

#include <vector>

#include "mgso/io/config.h"
#include "mgso/io/dataset_options.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/options.h"

#include "fuzz/fuzz_targets.h"
#include "fuzz/fuzz_util.h"

namespace mgso::fuzz {
namespace {

struct NestedOptions {
  float scale = 1.0f;
  std::vector<int> levels = {1, 2};
  template <class V>
  void VisitFields(V&& v) {
    v("scale", scale);
    v("levels", levels);
  }
};

// Every field type of options.h's list.
struct AllTypesOptions {
  bool flag = false;
  int count = 0;
  std::int64_t big = 0;
  unsigned threads = 0;
  std::size_t budget = 0;
  std::uint8_t small = 0;
  float ratio = 0.0f;
  double value = 0.0;
  std::string mode = "auto";
  std::vector<double> numbers;
  std::vector<std::size_t> sizes;
  NestedOptions nested;
  io::DatasetOptions dataset;
  template <class V>
  void VisitFields(V&& v) {
    v("flag", flag);
    v("count", count);
    v("big", big);
    v("threads", threads);
    v("budget", budget);
    v("small", small);
    v("ratio", ratio);
    v("value", value);
    v("mode", mode);
    v("numbers", numbers);
    v("sizes", sizes);
    v("nested", nested);
    v("dataset", dataset);
  }
};

}  // namespace

int FuzzConfigYaml(const std::uint8_t* data, std::size_t size) {
  const std::string text = AsString(data, size);
  ExpectOnlyInputErrors([&] {
    AllTypesOptions options;
    io::ApplyOptionsYamlText(text, "fuzz.yaml", options);
    options.dataset.Validate();
    // The effective config written next to every output must read back.
    AllTypesOptions again;
    io::ApplyOptionsYamlText(io::OptionsToYaml(options), "written.yaml", again);
  });
  return 0;
}

int FuzzOptionOverride(const std::uint8_t* data, std::size_t size) {
  // One --set argument per line.
  std::vector<std::string> assignments;
  for (const io::TextLine& line : io::SplitDataLines(AsString(data, size))) {
    assignments.push_back(line.text);
  }
  ExpectOnlyInputErrors([&] {
    AllTypesOptions options;
    ApplyOverrides(options, assignments);
    options.dataset.Validate();
  });
  return 0;
}

}  // namespace mgso::fuzz
