#pragma once
// Little binary writer and reader for the render cache's files (render_cache.h): plain
// values and float arrays in the machine's own byte order (a cache never leaves the machine
// that wrote it). The reader never reads past the end: it reports failure instead.

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

namespace mgso::synth {

class ByteWriter {
 public:
  template <typename T>
  void Value(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <typename T>
  void Array(const T* values, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    Value<std::uint64_t>(count);
    bytes_.append(reinterpret_cast<const char*>(values), count * sizeof(T));
  }
  void String(std::string_view text) { Array(text.data(), text.size()); }

  const std::string& bytes() const { return bytes_; }
  std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}

  template <typename T>
  bool Value(T* value) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (bytes_.size() - offset_ < sizeof(T)) return false;
    std::memcpy(value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return true;
  }
  // Reads a count and then that many values into `out` (a std::vector or std::string).
  template <typename Container>
  bool Array(Container* out) {
    using T = typename Container::value_type;
    std::uint64_t count = 0;
    if (!Value(&count) || count > (bytes_.size() - offset_) / sizeof(T)) return false;
    out->resize(count);
    // (memcpy from or to a null pointer is undefined even for 0 bytes: UBSan.)
    if (count > 0) std::memcpy(out->data(), bytes_.data() + offset_, count * sizeof(T));
    offset_ += count * sizeof(T);
    return true;
  }
  bool at_end() const { return offset_ == bytes_.size(); }

 private:
  std::string_view bytes_;
  std::size_t offset_ = 0;
};

}  // namespace mgso::synth
