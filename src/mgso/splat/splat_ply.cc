#include "mgso/splat/splat_ply.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "mgso/io/config.h"
#include "mgso/util/error.h"
#include "mgso/util/file_read.h"

namespace mgso::splat {
namespace {

// The body is written and read with memcpy of host floats.
static_assert(std::endian::native == std::endian::little,
              "splat_ply assumes a little-endian host (the 3DGS layout is little-endian)");

constexpr int kMaxFRest = 45;  // degree 3

// ---------------------------------------------------------------------------------------
// Writing.

int WrittenFRestCount(const Gaussians& g, bool write_f_rest_zeros) {
  return write_f_rest_zeros ? kMaxFRest : 3 * ShRestCoefficients(g.sh_degree);
}

void CheckShape(const Gaussians& g) {
  MGSO_CHECK(g.sh_degree >= 0 && g.sh_degree <= 3, "SH degree " << g.sh_degree);
  const auto n = static_cast<std::size_t>(g.size());
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    MGSO_CHECK(g.Data(param).size() == n * static_cast<std::size_t>(g.Dims(param)),
               "Gaussians array " << p << " has " << g.Data(param).size() << " values for " << n
                                  << " rows");
  }
}

// One record: x y z nx ny nz f_dc_0..2 f_rest (channel-major) opacity scale_0..2 rot_0..3.
float* WriteRecord(const Gaussians& g, int i, int f_rest_per_channel, float* out) {
  const auto row = static_cast<std::size_t>(i);
  out = std::copy_n(g.position.data() + 3 * row, 3, out);
  out = std::fill_n(out, 3, 0.0f);  // normals
  out = std::copy_n(g.color.data() + 3 * row, 3, out);
  // Our store is coefficient-major (3k + ch), the file channel-major (ch·K + k).
  const int k_stored = ShRestCoefficients(g.sh_degree);
  const float* rest = g.sh_rest.data() + static_cast<std::size_t>(3 * k_stored) * row;
  for (int ch = 0; ch < 3; ++ch) {
    for (int k = 0; k < f_rest_per_channel; ++k) *out++ = k < k_stored ? rest[3 * k + ch] : 0.0f;
  }
  *out++ = g.opacity_logit[row];
  out = std::copy_n(g.log_scale.data() + 3 * row, 3, out);
  return std::copy_n(g.rotation.data() + 4 * row, 4, out);
}

// ---------------------------------------------------------------------------------------
// Reading.

enum class Scalar { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<Scalar> ParseScalar(std::string_view type) {
  if (type == "char" || type == "int8") return Scalar::kInt8;
  if (type == "uchar" || type == "uint8") return Scalar::kUint8;
  if (type == "short" || type == "int16") return Scalar::kInt16;
  if (type == "ushort" || type == "uint16") return Scalar::kUint16;
  if (type == "int" || type == "int32") return Scalar::kInt32;
  if (type == "uint" || type == "uint32") return Scalar::kUint32;
  if (type == "float" || type == "float32") return Scalar::kFloat32;
  if (type == "double" || type == "float64") return Scalar::kFloat64;
  return std::nullopt;
}

int ScalarSize(Scalar s) {
  switch (s) {
    case Scalar::kInt8:
    case Scalar::kUint8:
      return 1;
    case Scalar::kInt16:
    case Scalar::kUint16:
      return 2;
    case Scalar::kInt32:
    case Scalar::kUint32:
    case Scalar::kFloat32:
      return 4;
    case Scalar::kFloat64:
      return 8;
  }
  return 0;
}

template <typename T>
float Load(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return static_cast<float>(value);
}

struct Property {
  std::string name;
  Scalar type = Scalar::kFloat32;
  int line = 0;
};

struct Header {
  std::string format;
  std::size_t vertex_count = 0;
  std::vector<Property> properties;  // of the vertex element, in file order
  std::size_t body_start = 0;
};

std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

// Parses one header line after the magic; returns true at end_header.
bool ParseHeaderLine(std::string_view line, int line_number, const std::string& source,
                     bool* in_vertex, bool* seen_vertex, Header* header) {
  const std::vector<std::string_view> tokens = Tokens(line);
  if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info") return false;
  const std::string_view keyword = tokens[0];
  if (keyword == "end_header") return true;
  if (keyword == "format") {
    if (tokens.size() < 2) throw InputError(source, line_number, "format line without a format");
    header->format = std::string(tokens[1]);
  } else if (keyword == "element") {
    std::size_t count = 0;
    if (tokens.size() < 3 ||
        std::from_chars(tokens[2].data(), tokens[2].data() + tokens[2].size(), count).ec !=
            std::errc()) {
      throw InputError(source, line_number, "element line without a valid count");
    }
    *in_vertex = tokens[1] == "vertex";
    if (*in_vertex) {
      if (*seen_vertex) throw InputError(source, line_number, "a second vertex element");
      *seen_vertex = true;
      header->vertex_count = count;
    } else if (!*seen_vertex && count > 0) {
      throw InputError(
          source, line_number,
          "element '" + std::string(tokens[1]) + "' before the vertices is not supported");
    }
  } else if (keyword == "property" && *in_vertex) {
    if (tokens.size() >= 2 && tokens[1] == "list") {
      throw InputError(source, line_number, "list properties are not supported in vertices");
    }
    if (tokens.size() < 3) throw InputError(source, line_number, "property line without a name");
    const std::optional<Scalar> type = ParseScalar(tokens[1]);
    if (!type) {
      throw InputError(source, line_number,
                       "unknown property type '" + std::string(tokens[1]) + "'");
    }
    const std::string name(tokens[2]);
    if (std::any_of(header->properties.begin(), header->properties.end(),
                    [&](const Property& p) { return p.name == name; })) {
      throw InputError(source, line_number, "duplicate property '" + name + "'");
    }
    header->properties.push_back({name, *type, line_number});
  }
  return false;
}

Header ParseHeader(const std::string& data, const std::string& source) {
  Header header;
  bool in_vertex = false;
  bool seen_vertex = false;
  std::size_t pos = 0;
  for (int line_number = 1;; ++line_number) {
    const std::size_t end = data.find('\n', pos);
    if (end == std::string::npos) {
      if (line_number == 1) throw InputError(source, 1, "not a PLY file (no 'ply' magic)");
      throw InputError(source, "no end_header line");
    }
    std::string_view line(data.data() + pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end + 1;
    if (line_number == 1) {
      if (line != "ply") throw InputError(source, 1, "not a PLY file (no 'ply' magic)");
      continue;
    }
    if (ParseHeaderLine(line, line_number, source, &in_vertex, &seen_vertex, &header)) break;
  }
  header.body_start = pos;
  if (header.format.empty()) throw InputError(source, "no format line");
  if (header.format != "binary_little_endian" && header.format != "ascii") {
    throw InputError(
        source, "unsupported PLY format '" + header.format + "' (ascii or binary_little_endian)");
  }
  if (!seen_vertex) throw InputError(source, "no vertex element");
  return header;
}

// Where each file property goes in the Gaussians: array, and offset within the row.
struct Column {
  Scalar type = Scalar::kFloat32;
  std::vector<float>* array = nullptr;  // null: ignored property
  int dims = 0;
  int offset = 0;
};

// The index of a property "<prefix><index>", if the name has that form.
std::optional<int> SuffixIndex(std::string_view name, std::string_view prefix) {
  if (name.size() <= prefix.size() || name.substr(0, prefix.size()) != prefix) return std::nullopt;
  int index = 0;
  const char* first = name.data() + prefix.size();
  if (*first == '0' && name.size() > prefix.size() + 1) return std::nullopt;  // "f_rest_01"
  const char* last = name.data() + name.size();
  const auto [ptr, ec] = std::from_chars(first, last, index);
  if (ec != std::errc() || ptr != last || index < 0) return std::nullopt;
  return index;
}

// The SH degree the f_rest properties give: 3K of them, indices 0..3K−1.
int DegreeFromFRest(const Header& header, const std::string& source) {
  std::vector<int> indices;
  for (const Property& p : header.properties) {
    if (p.name.rfind("f_rest_", 0) != 0) continue;
    const std::optional<int> index = SuffixIndex(p.name, "f_rest_");
    if (!index) throw InputError(source, p.line, "malformed property name '" + p.name + "'");
    indices.push_back(*index);
  }
  const int count = static_cast<int>(indices.size());
  int degree = -1;
  for (int d = 0; d <= 3; ++d) {
    if (count == 3 * ShRestCoefficients(d)) degree = d;
  }
  if (degree < 0) {
    throw InputError(
        source, "has " + std::to_string(count) + " f_rest properties; expected 0, 9, 24 or 45");
  }
  // Names are unique, so count distinct indices all below `count` are exactly 0..count−1.
  if (std::any_of(indices.begin(), indices.end(), [&](int i) { return i >= count; })) {
    throw InputError(source, "f_rest properties are not numbered 0.." + std::to_string(count - 1));
  }
  return degree;
}

void CheckRequiredProperties(const Header& header, const std::string& source) {
  const char* required[] = {"x",      "y",       "z",       "f_dc_0",  "f_dc_1",
                            "f_dc_2", "opacity", "scale_0", "scale_1", "scale_2",
                            "rot_0",  "rot_1",   "rot_2",   "rot_3"};
  for (const char* name : required) {
    if (std::none_of(header.properties.begin(), header.properties.end(),
                     [&](const Property& p) { return p.name == name; })) {
      throw InputError(source, std::string("missing required property '") + name + "'");
    }
  }
}

std::vector<Column> MapColumns(const Header& header, Gaussians* g) {
  const int k = ShRestCoefficients(g->sh_degree);
  struct Target {
    std::string_view prefix;
    Param param;
    int count;
  };
  const Target targets[] = {{"f_dc_", Param::kColor, 3},
                            {"scale_", Param::kLogScale, 3},
                            {"rot_", Param::kRotation, 4},
                            {"f_rest_", Param::kShRest, 3 * k}};
  std::vector<Column> columns;
  for (const Property& p : header.properties) {
    Column column;
    column.type = p.type;
    auto assign = [&](Param param, int offset) {
      column.array = &g->Data(param);
      column.dims = g->Dims(param);
      column.offset = offset;
    };
    if (p.name == "x" || p.name == "y" || p.name == "z") {
      assign(Param::kPosition, p.name[0] - 'x');
    } else if (p.name == "opacity") {
      assign(Param::kOpacity, 0);
    } else {
      for (const Target& target : targets) {
        const std::optional<int> index = SuffixIndex(p.name, target.prefix);
        if (!index || *index >= target.count) continue;
        // f_rest_j is coefficient j % K of channel j / K; we store 3k + ch.
        const int offset = target.param == Param::kShRest ? 3 * (*index % k) + *index / k : *index;
        assign(target.param, offset);
      }
    }
    columns.push_back(column);
  }
  return columns;
}

// Converts one column of n records of the given type and stride to floats at dst[i·step].
template <typename T>
void LoadColumn(const char* src, std::size_t stride, std::size_t n, float* dst, std::size_t step) {
  for (std::size_t i = 0; i < n; ++i) dst[i * step] = Load<T>(src + i * stride);
}

void LoadColumn(Scalar type, const char* src, std::size_t stride, std::size_t n, float* dst,
                std::size_t step) {
  switch (type) {
    case Scalar::kInt8:
      return LoadColumn<std::int8_t>(src, stride, n, dst, step);
    case Scalar::kUint8:
      return LoadColumn<std::uint8_t>(src, stride, n, dst, step);
    case Scalar::kInt16:
      return LoadColumn<std::int16_t>(src, stride, n, dst, step);
    case Scalar::kUint16:
      return LoadColumn<std::uint16_t>(src, stride, n, dst, step);
    case Scalar::kInt32:
      return LoadColumn<std::int32_t>(src, stride, n, dst, step);
    case Scalar::kUint32:
      return LoadColumn<std::uint32_t>(src, stride, n, dst, step);
    case Scalar::kFloat32:
      return LoadColumn<float>(src, stride, n, dst, step);  // bit for bit, NaNs included
    case Scalar::kFloat64:
      return LoadColumn<double>(src, stride, n, dst, step);
  }
}

void ReadBinaryBody(const std::string& data, const Header& header,
                    const std::vector<Column>& columns, const std::string& source) {
  std::size_t stride = 0;
  for (const Property& p : header.properties) {
    stride += static_cast<std::size_t>(ScalarSize(p.type));
  }
  const std::size_t available = data.size() - header.body_start;
  if (header.vertex_count > available / stride) {
    throw InputError(source, "file is shorter than its " + std::to_string(header.vertex_count) +
                                 " vertices (" + std::to_string(available) + " bytes of " +
                                 std::to_string(stride) + " per vertex)");
  }
  // Column by column within blocks of records that stay in cache, so that the type switch
  // is per column and block rather than per value.
  constexpr std::size_t kBlock = 1024;
  for (std::size_t start = 0; start < header.vertex_count; start += kBlock) {
    const std::size_t n = std::min(kBlock, header.vertex_count - start);
    const char* record = data.data() + header.body_start + start * stride;
    std::size_t byte_offset = 0;
    for (const Column& column : columns) {
      if (column.array != nullptr) {
        const auto step = static_cast<std::size_t>(column.dims);
        float* dst = column.array->data() + start * step + static_cast<std::size_t>(column.offset);
        LoadColumn(column.type, record + byte_offset, stride, n, dst, step);
      }
      byte_offset += static_cast<std::size_t>(ScalarSize(column.type));
    }
  }
}

// One line per vertex with one number per property: a line with more or fewer is malformed
// (reading the body as one stream of numbers let a 5- and a 7-number line pass as two 6s).
void ReadAsciiBody(const std::string& data, const Header& header,
                   const std::vector<Column>& columns, const std::string& source) {
  std::string_view body(data);
  body.remove_prefix(header.body_start);
  int line_number = static_cast<int>(std::count(
      data.begin(), data.begin() + static_cast<std::ptrdiff_t>(header.body_start), '\n'));
  for (std::size_t i = 0; i < header.vertex_count;) {
    if (body.empty()) {
      throw InputError(source, "ends after " + std::to_string(i) + " of its " +
                                   std::to_string(header.vertex_count) + " vertices");
    }
    const std::size_t eol = std::min(body.find('\n'), body.size());
    std::string_view line = body.substr(0, eol);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> tokens = Tokens(line);
    body.remove_prefix(std::min(eol + 1, body.size()));
    ++line_number;
    if (tokens.empty()) continue;  // a blank line
    if (tokens.size() != columns.size()) {
      throw InputError(source, line_number,
                       "vertex " + std::to_string(i) + " has " + std::to_string(tokens.size()) +
                           " values for " + std::to_string(columns.size()) + " properties");
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const std::string_view token = tokens[c];
      double value = 0;
      const auto [next, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
      if (ec != std::errc() || next != token.data() + token.size()) {
        throw InputError(source, line_number,
                         "vertex " + std::to_string(i) + ": property " + header.properties[c].name +
                             " is '" + std::string(token.substr(0, 40)) + "', not a number");
      }
      const Column& column = columns[c];
      if (column.array != nullptr) {
        (*column.array)[i * static_cast<std::size_t>(column.dims) +
                        static_cast<std::size_t>(column.offset)] = static_cast<float>(value);
      }
    }
    ++i;
  }
}

// A NaN or infinite parameter would render as nothing or everywhere, and train on as NaN:
// refused with the vertex and the property that has it.
void RequireFiniteValues(const Header& header, const std::vector<Column>& columns,
                         const std::string& source) {
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const Column& column = columns[c];
    if (column.array == nullptr) continue;
    const std::vector<float>& values = *column.array;
    const auto dims = static_cast<std::size_t>(column.dims);
    for (std::size_t k = static_cast<std::size_t>(column.offset); k < values.size(); k += dims) {
      if (!std::isfinite(values[k])) {
        throw InputError(source, "vertex " + std::to_string(k / dims) + ": property " +
                                     header.properties[c].name + " is " +
                                     (std::isnan(values[k]) ? "NaN" : "infinite") +
                                     ", not a finite number");
      }
    }
  }
}

}  // namespace

std::string SplatPlyHeader(std::int64_t n, int f_rest_count) {
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) + "\n";
  auto property = [&](const std::string& name) { header += "property float " + name + "\n"; };
  for (const char* name : {"x", "y", "z", "nx", "ny", "nz"}) property(name);
  for (int i = 0; i < 3; ++i) property("f_dc_" + std::to_string(i));
  for (int i = 0; i < f_rest_count; ++i) property("f_rest_" + std::to_string(i));
  property("opacity");
  for (int i = 0; i < 3; ++i) property("scale_" + std::to_string(i));
  for (int i = 0; i < 4; ++i) property("rot_" + std::to_string(i));
  return header + "end_header\n";
}

std::uintmax_t SplatPlyFileSize(const Gaussians& gaussians, bool write_f_rest_zeros) {
  const int f_rest = WrittenFRestCount(gaussians, write_f_rest_zeros);
  return SplatPlyHeader(gaussians.size(), f_rest).size() +
         sizeof(float) * static_cast<std::uintmax_t>(17 + f_rest) *
             static_cast<std::uintmax_t>(gaussians.size());
}

void WriteSplatPly(const std::filesystem::path& path, const Gaussians& gaussians,
                   bool write_f_rest_zeros) {
  CheckShape(gaussians);
  const int f_rest = WrittenFRestCount(gaussians, write_f_rest_zeros);
  const std::size_t record_bytes = sizeof(float) * static_cast<std::size_t>(17 + f_rest);
  std::string content = SplatPlyHeader(gaussians.size(), f_rest);
  std::size_t offset = content.size();
  content.resize(offset + record_bytes * static_cast<std::size_t>(gaussians.size()));
  float record[17 + kMaxFRest];
  for (int i = 0; i < gaussians.size(); ++i, offset += record_bytes) {
    WriteRecord(gaussians, i, f_rest / 3, record);
    std::memcpy(content.data() + offset, record, record_bytes);
  }
  io::WriteTextFileAtomic(path, content);
}

Gaussians ReadSplatPly(const std::filesystem::path& path) {
  return ParseSplatPly(io::ReadTextFile(path, MaxInMemoryFileBytes()), path.string());
}

Gaussians ParseSplatPly(const std::string& data, const std::string& source) {
  const Header header = ParseHeader(data, source);
  CheckRequiredProperties(header, source);
  const int degree = DegreeFromFRest(header, source);
  // Every property of every vertex takes at least one byte in either format, so a count
  // beyond that is malformed: checked before allocating for it.
  const std::size_t available = data.size() - header.body_start;
  if (header.vertex_count > available / header.properties.size() ||
      header.vertex_count > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw InputError(
        source, "file is shorter than its " + std::to_string(header.vertex_count) + " vertices");
  }
  Gaussians g = Gaussians::Zeros(static_cast<int>(header.vertex_count), degree);
  const std::vector<Column> columns = MapColumns(header, &g);
  if (header.format == "binary_little_endian") {
    ReadBinaryBody(data, header, columns, source);
  } else {
    ReadAsciiBody(data, header, columns, source);
  }
  RequireFiniteValues(header, columns, source);
  return g;
}

}  // namespace mgso::splat
