#include "mgso/io/zip_archive.h"

#include <algorithm>

#include "mgso/util/error.h"

#ifdef MGSO_HAVE_LIBZIP
#include <zip.h>
#endif

namespace mgso::io {

#ifdef MGSO_HAVE_LIBZIP

namespace {
// Reading a member: the buffer reserved up front from the entry's size (beyond it, the
// vector grows as data arrives), and the chunk read at a time.
constexpr zip_uint64_t kMaxReserveBytes = zip_uint64_t{64} << 20;
constexpr std::size_t kReadChunkBytes = std::size_t{64} << 10;
}  // namespace

struct ZipArchive::Handle {
  zip_t* archive = nullptr;
};

bool ZipArchive::Supported() { return true; }

ZipArchive::ZipArchive(const std::filesystem::path& path)
    : path_(path), handle_(std::make_unique<Handle>()) {
  int error = 0;
  handle_->archive = zip_open(path.string().c_str(), ZIP_RDONLY, &error);
  if (handle_->archive == nullptr) {
    zip_error_t zip_error;
    zip_error_init_with_code(&zip_error, error);
    const std::string message = zip_error_strerror(&zip_error);
    zip_error_fini(&zip_error);
    throw InputError(path.string(), "cannot be opened as a zip archive: " + message);
  }
  const zip_int64_t count = zip_get_num_entries(handle_->archive, 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    const char* name = zip_get_name(handle_->archive, static_cast<zip_uint64_t>(i), 0);
    if (name == nullptr) continue;
    const std::string text(name);
    if (!text.empty() && text.back() != '/') names_.push_back(text);
  }
}

ZipArchive::~ZipArchive() {
  if (handle_ && handle_->archive != nullptr) zip_discard(handle_->archive);
}

std::vector<std::uint8_t> ZipArchive::Read(const std::string& name) const {
  const std::string source = path_.string() + ":" + name;
  std::lock_guard<std::mutex> lock(mutex_);
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_stat(handle_->archive, name.c_str(), 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE)) {
    throw InputError(source, "is not in the archive");
  }
  zip_file_t* file = zip_fopen(handle_->archive, name.c_str(), 0);
  if (file == nullptr) {
    throw InputError(source, std::string("cannot be opened: ") + zip_strerror(handle_->archive));
  }
  // The size in the archive's directory is only a claim: read in chunks, so that a corrupt or
  // hostile archive costs the memory its data really decompresses to, not what it claims.
  std::vector<std::uint8_t> bytes;
  bytes.reserve(static_cast<std::size_t>(std::min<zip_uint64_t>(stat.size, kMaxReserveBytes)));
  std::uint8_t chunk[kReadChunkBytes];
  zip_int64_t read = 0;
  while (static_cast<zip_uint64_t>(bytes.size()) <= stat.size &&
         (read = zip_fread(file, chunk, sizeof(chunk))) > 0) {
    bytes.insert(bytes.end(), chunk, chunk + read);
  }
  const std::string error = read < 0 ? zip_file_strerror(file) : "";
  zip_fclose(file);
  if (read < 0) throw InputError(source, "cannot be read: " + error);
  if (static_cast<zip_uint64_t>(bytes.size()) != stat.size) {
    throw InputError(source, "holds " + std::to_string(bytes.size()) + " bytes, its entry says " +
                                 std::to_string(stat.size) + " (corrupt or truncated)");
  }
  return bytes;
}

#else  // !MGSO_HAVE_LIBZIP

struct ZipArchive::Handle {};

bool ZipArchive::Supported() { return false; }

ZipArchive::ZipArchive(const std::filesystem::path& path) : path_(path) {
  throw InputError(path.string(),
                   "MGSO was built without libzip, so it cannot read zip archives; install "
                   "libzip-dev and rebuild, or unzip the archive into images/");
}

ZipArchive::~ZipArchive() = default;

std::vector<std::uint8_t> ZipArchive::Read(const std::string& name) const {
  throw InputError(path_.string() + ":" + name, "MGSO was built without libzip");
}

#endif  // MGSO_HAVE_LIBZIP

}  // namespace mgso::io
