#include "mgso/io/config.h"

#include <fstream>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "mgso/util/atomic_file.h"
#include "mgso/util/error.h"
#include "mgso/util/file_read.h"

namespace mgso::io {
namespace {

void CollectLeaves(const YAML::Node& node, const std::string& prefix, const std::string& source,
                   std::vector<std::pair<std::string, std::string>>& out) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      for (const auto& item : node) {
        // A key may be any node in YAML ("[a]: 1"); option names are plain words.
        if (!item.first.IsScalar()) {
          throw InputError(source, item.first.Mark().line + 1,
                           "a key under '" + prefix + "' is not a plain name");
        }
        const std::string key = item.first.Scalar();
        CollectLeaves(item.second, prefix.empty() ? key : prefix + "." + key, source, out);
      }
      break;
    case YAML::NodeType::Sequence: {
      std::string text = "[";
      bool first = true;
      for (const auto& element : node) {
        if (!element.IsScalar()) {
          throw InputError(source, element.Mark().line + 1,
                           "'" + prefix + "': only lists of plain values are supported");
        }
        if (!first) text += ", ";
        text += element.Scalar();
        first = false;
      }
      out.emplace_back(prefix, text + "]");
      break;
    }
    case YAML::NodeType::Scalar:
      out.emplace_back(prefix, node.Scalar());
      break;
    case YAML::NodeType::Null:
      if (!prefix.empty()) {
        throw InputError(source, node.Mark().line + 1, "'" + prefix + "' has no value");
      }
      break;
    case YAML::NodeType::Undefined:
      break;
  }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> ReadYamlLeaves(const std::string& text,
                                                                const std::string& source) {
  std::string body = text;
  // OpenCV-style files start with "%YAML:1.0", which yaml-cpp rejects as a directive.
  if (body.rfind("%YAML:", 0) == 0) body = body.substr(body.find('\n') + 1);
  YAML::Node root;
  try {
    root = YAML::Load(body);
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line + 1, "malformed YAML: " + e.msg);
  }
  std::vector<std::pair<std::string, std::string>> out;
  if (!root.IsMap() && !root.IsNull()) {
    throw InputError(source, "expected a map of option groups at the top level");
  }
  CollectLeaves(root, "", source, out);
  return out;
}

std::string FlatOptionsToYaml(const std::vector<std::pair<std::string, std::string>>& flat) {
  // Emit groups in first-seen order by walking the dotted keys with a stack of open groups.
  std::ostringstream out;
  std::vector<std::string> open;
  for (const auto& [key, value] : flat) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true) {
      const auto dot = key.find('.', start);
      parts.push_back(key.substr(start, dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    open.resize(common);
    for (std::size_t i = common; i + 1 < parts.size(); ++i) {
      out << std::string(2 * i, ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    YAML::Emitter scalar;
    scalar << value;
    const bool is_list = !value.empty() && value.front() == '[';
    out << std::string(2 * (parts.size() - 1), ' ') << parts.back() << ": "
        << (is_list ? value : std::string(scalar.c_str())) << "\n";
  }
  return out.str();
}

std::string ReadTextFile(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  return ReadFileChecked(path, max_bytes);
}

void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& text) {
  WriteFileAtomic(path, text);
}

}  // namespace mgso::io
