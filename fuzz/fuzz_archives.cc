// Binary inputs: DSO's images.zip and the image files themselves, decoded through MGSO's
// wrappers (mgso/image/image_io.h).

#include <vector>

#include "mgso/image/image_io.h"
#include "mgso/io/zip_archive.h"

#include "fuzz/fuzz_targets.h"
#include "fuzz/fuzz_util.h"

namespace mgso::fuzz {
namespace {

// A DSO folder holds thousands of images; a few members show how each is read.
constexpr std::size_t kMaxMembersRead = 8;

}  // namespace

int FuzzZipArchive(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = FreshScratchFolder("zip") / "images.zip";
  WriteFile(path, data, size);
  ExpectOnlyInputErrors([&] {
    const io::ZipArchive archive(path);
    std::size_t read = 0;
    for (const std::string& name : archive.names()) {
      if (read++ == kMaxMembersRead) break;
      ExpectOnlyInputErrors([&] { archive.Read(name); });
    }
  });
  return 0;
}

int FuzzImageDecode(const std::uint8_t* data, std::size_t size) {
  ExpectOnlyInputErrors(
      [&] { DecodeImageRgb(std::vector<std::uint8_t>(data, data + size), "fuzz.png"); });
  const std::filesystem::path path = FreshScratchFolder("image") / "image.png";
  WriteFile(path, data, size);
  ExpectOnlyInputErrors([&] { ReadImageGray(path); });
  ExpectOnlyInputErrors([&] { ReadImageU16(path); });
  return 0;
}

}  // namespace mgso::fuzz
