#include "mgso/util/file_read.h"

#include <cerrno>
#include <fstream>
#include <system_error>

#include <unistd.h>

#include "mgso/util/error.h"

namespace mgso {
namespace {

std::string Bytes(std::uintmax_t n) {
  if (n >= (std::uintmax_t{1} << 20)) return std::to_string(n >> 20) + " MiB";
  return std::to_string(n) + " bytes";
}

[[noreturn]] void ThrowTooLarge(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  throw InputError(path.string(),
                   "is larger than the limit of " + Bytes(max_bytes) + " for this kind of file");
}

}  // namespace

std::uintmax_t PhysicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 0;
  return static_cast<std::uintmax_t>(pages) * static_cast<std::uintmax_t>(page_size);
}

std::uintmax_t MaxInMemoryFileBytes() {
  const std::uintmax_t memory = PhysicalMemoryBytes();
  return memory > 0 ? memory / 2 : std::uintmax_t{4} << 30;
}

std::uintmax_t CheckReadableFile(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec.value() == ELOOP) {
    throw InputError(path.string(), "cannot be opened: a loop of symbolic links");
  }
  if (status.type() == fs::file_type::not_found) {
    throw InputError(path.string(), "file does not exist");
  }
  if (ec) throw InputError(path.string(), "cannot be opened: " + ec.message());
  if (status.type() == fs::file_type::directory) {
    throw InputError(path.string(), "is a folder, expected a file");
  }
  if (status.type() == fs::file_type::fifo) return 0;
  if (status.type() != fs::file_type::regular) {
    throw InputError(path.string(), "is not a regular file (a device or socket)");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path.string(), "cannot be read: " + ec.message());
  if (size > max_bytes) ThrowTooLarge(path, max_bytes);
  return size;
}

std::string ReadFileChecked(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  const std::uintmax_t size = CheckReadableFile(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot be opened");
  if (size > 0) {
    // One read sized from the file (a growing stream buffer copies large maps many times).
    std::string text(static_cast<std::size_t>(size), '\0');
    in.read(text.data(), static_cast<std::streamsize>(size));
    if (in.bad() || static_cast<std::uintmax_t>(in.gcount()) != size) {
      throw InputError(path.string(), "read failed");
    }
    return text;
  }
  // A pipe (or an empty file): read in blocks, at most one byte past the limit.
  std::string text;
  char block[1 << 16];
  while (in.read(block, sizeof(block)) || in.gcount() > 0) {
    text.append(block, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) ThrowTooLarge(path, max_bytes);
  }
  if (in.bad()) throw InputError(path.string(), "read failed");
  return text;
}

}  // namespace mgso
