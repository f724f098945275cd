#include "mgso/synth/scene_library.h"

#include "mgso/util/error.h"

namespace mgso::synth {

std::vector<std::string> SceneNames() { return {"room", "office"}; }

Scene MakeScene(const std::string& name, std::uint64_t seed, const SceneOptions& options,
                ThreadPool* pool, const RenderCache* cache) {
  options.Validate();
  if (name == "room") return MakeRoomScene(seed, options, pool, cache);
  if (name == "office") return MakeOfficeScene(seed, options, pool, cache);
  std::string known;
  for (const std::string& n : SceneNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("scene " + name, "unknown scene (known: " + known + ")");
}

}  // namespace mgso::synth
