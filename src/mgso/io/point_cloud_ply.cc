#include "mgso/io/point_cloud_ply.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

#include "mgso/io/config.h"
#include "mgso/io/text_lines.h"
#include "mgso/util/error.h"
#include "mgso/util/file_read.h"

namespace mgso::io {
namespace {

struct Property {
  std::string name;
  std::string type;
  int size = 0;
};

int TypeSize(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
      type == "float32") {
    return 4;
  }
  if (type == "double" || type == "float64") return 8;
  return 0;
}

double ReadValue(const char* p, const std::string& type) {
  auto get = [&](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<double>(v);
  };
  if (type == "char" || type == "int8") return get(std::int8_t{});
  if (type == "uchar" || type == "uint8") return get(std::uint8_t{});
  if (type == "short" || type == "int16") return get(std::int16_t{});
  if (type == "ushort" || type == "uint16") return get(std::uint16_t{});
  if (type == "int" || type == "int32") return get(std::int32_t{});
  if (type == "uint" || type == "uint32") return get(std::uint32_t{});
  if (type == "float" || type == "float32") return get(float{});
  return get(double{});
}

// An integer property's value, or nullopt when it does not fit T (converting such a double
// to an integer is undefined behaviour).
template <typename T>
std::optional<T> IntegerValue(double value) {
  if (!(value >= static_cast<double>(std::numeric_limits<T>::min()) &&
        value <= static_cast<double>(std::numeric_limits<T>::max()))) {
    return std::nullopt;
  }
  return static_cast<T>(value);
}

// Sets the point's field `name` (others are ignored); false if the value does not fit it.
bool AssignProperty(const std::string& name, double value, CloudPoint* point) {
  const auto assign = [&](auto& field) {
    using Field = std::remove_reference_t<decltype(field)>;
    if constexpr (std::is_integral_v<Field>) {
      const std::optional<Field> integer = IntegerValue<Field>(value);
      if (!integer) return false;
      field = *integer;
    } else {
      field = static_cast<Field>(value);
    }
    return true;
  };
  if (name == "x") return assign(point->position.x());
  if (name == "y") return assign(point->position.y());
  if (name == "z") return assign(point->position.z());
  if (name == "red") return assign(point->rgb[0]);
  if (name == "green") return assign(point->rgb[1]);
  if (name == "blue") return assign(point->rgb[2]);
  if (name == "source") return assign(point->source);
  if (name == "keyframe") return assign(point->keyframe);
  if (name == "confidence") return assign(point->confidence);
  return true;
}

[[noreturn]] void ThrowOutOfRange(const std::string& source, std::size_t vertex,
                                  const std::string& property, double value) {
  throw InputError(source, "vertex " + std::to_string(vertex) + ": " + property + " " +
                               std::to_string(value) + " is out of its range");
}

// One line per vertex with one number per property: a line with more or fewer is malformed
// (reading the body as one stream of numbers let a 5- and a 7-number line pass as two 6s).
void ReadAsciiVertices(const std::string& body, int header_lines,
                       const std::vector<Property>& properties, const std::string& source,
                       std::vector<CloudPoint>& points) {
  std::vector<TextLine> lines = SplitDataLines(body);
  if (lines.size() < points.size()) {
    throw InputError(source, "has " + std::to_string(lines.size()) + " vertex lines for its " +
                                 std::to_string(points.size()) + " vertices");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    TextLine& line = lines[i];
    line.number += header_lines;
    const std::vector<double> values = ParseNumbers(line, source);
    if (values.size() != properties.size()) {
      throw InputError(source, line.number,
                       "vertex " + std::to_string(i) + " has " + std::to_string(values.size()) +
                           " values for " + std::to_string(properties.size()) + " properties");
    }
    for (std::size_t k = 0; k < values.size(); ++k) {
      if (!AssignProperty(properties[k].name, values[k], &points[i])) {
        ThrowOutOfRange(source, i, properties[k].name, values[k]);
      }
    }
  }
}

// NaN or infinite positions would reach the map (train --init) as Gaussians nowhere.
void RequireFinitePoints(const std::vector<CloudPoint>& points, const std::string& source) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CloudPoint& point = points[i];
    for (int axis = 0; axis < 3; ++axis) {
      if (!std::isfinite(point.position[axis])) {
        throw InputError(source, "vertex " + std::to_string(i) + ": property " +
                                     std::string(1, "xyz"[axis]) + " is not a finite number");
      }
    }
    if (!std::isfinite(point.confidence)) {
      throw InputError(source,
                       "vertex " + std::to_string(i) + ": property confidence is not finite");
    }
  }
}

}  // namespace

void WritePointCloudPly(const std::filesystem::path& path, const std::vector<CloudPoint>& points) {
  std::ostringstream out;
  out << "ply\nformat binary_little_endian 1.0\ncomment written by mgso\n"
      << "element vertex " << points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property uchar source\nproperty int keyframe\nproperty float confidence\n"
      << "end_header\n";
  std::string body(points.size() * 24, '\0');
  char* p = body.data();
  for (const CloudPoint& point : points) {
    std::memcpy(p, point.position.data(), 12);
    std::memcpy(p + 12, point.rgb.data(), 3);
    p[15] = static_cast<char>(point.source);
    std::memcpy(p + 16, &point.keyframe, 4);
    std::memcpy(p + 20, &point.confidence, 4);
    p += 24;
  }
  WriteTextFileAtomic(path, out.str() + body);
}

std::vector<CloudPoint> ReadPointCloudPly(const std::filesystem::path& path) {
  return ParsePointCloudPly(ReadTextFile(path, MaxInMemoryFileBytes()), path.string());
}

std::vector<CloudPoint> ParsePointCloudPly(const std::string& data, const std::string& source) {
  std::istringstream header(data);
  std::string line;
  if (!std::getline(header, line) || line.rfind("ply", 0) != 0) {
    throw InputError(source, 1, "not a PLY file (no 'ply' magic)");
  }
  std::string format;
  std::size_t vertex_count = 0;
  bool in_vertex = false;
  std::vector<Property> properties;
  int line_number = 1;
  while (std::getline(header, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream tokens(line);
    std::string keyword;
    tokens >> keyword;
    if (keyword == "format") {
      tokens >> format;
    } else if (keyword == "element") {
      std::string name;
      tokens >> name;
      in_vertex = name == "vertex";
      if (in_vertex && !(tokens >> vertex_count)) {
        throw InputError(source, line_number, "bad vertex count");
      }
      std::size_t count = 0;
      if (!in_vertex && vertex_count == 0 && (tokens >> count) && count > 0) {
        throw InputError(source, line_number,
                         "element '" + name + "' before the vertices is not supported");
      }
    } else if (keyword == "property" && in_vertex) {
      Property property;
      tokens >> property.type;
      if (property.type == "list")
        throw InputError(source, line_number, "list properties are not supported in vertices");
      tokens >> property.name;
      property.size = TypeSize(property.type);
      if (property.size == 0) {
        throw InputError(source, line_number, "unknown property type '" + property.type + "'");
      }
      properties.push_back(property);
    } else if (keyword == "end_header") {
      break;
    }
  }
  if (!header) throw InputError(source, "no end_header line");
  for (const char* axis : {"x", "y", "z"}) {
    if (std::none_of(properties.begin(), properties.end(),
                     [&](const Property& p) { return p.name == axis; })) {
      throw InputError(source, std::string("the vertices have no property '") + axis + "'");
    }
  }
  // tellg() fails when "end_header" ends the file without a newline: the body is empty.
  const std::streampos header_end = header.tellg();
  const std::size_t body_start =
      header_end < 0 ? data.size() : static_cast<std::size_t>(header_end);
  // Every vertex takes at least 2 bytes (a digit and a separator, or a 1-byte property), so a
  // count beyond the file's size is malformed: check before allocating for it.
  if (vertex_count > data.size() - body_start) {
    throw InputError(source,
                     "file is shorter than its " + std::to_string(vertex_count) + " vertices");
  }
  std::vector<CloudPoint> points(vertex_count);
  if (format == "binary_little_endian") {
    int stride = 0;
    for (const Property& p : properties) stride += p.size;
    if (data.size() < body_start + vertex_count * stride) {
      throw InputError(source,
                       "file is shorter than its " + std::to_string(vertex_count) + " vertices");
    }
    const char* p = data.data() + body_start;
    for (std::size_t i = 0; i < vertex_count; ++i) {
      for (const Property& property : properties) {
        const double value = ReadValue(p, property.type);
        if (!AssignProperty(property.name, value, &points[i])) {
          ThrowOutOfRange(source, i, property.name, value);
        }
        p += property.size;
      }
    }
  } else if (format == "ascii") {
    ReadAsciiVertices(data.substr(body_start), line_number, properties, source, points);
  } else {
    throw InputError(source, "unsupported PLY format '" + format + "'");
  }
  RequireFinitePoints(points, source);
  return points;
}

}  // namespace mgso::io
