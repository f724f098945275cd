#pragma once
// Reading and writing images through OpenCV (PNG, JPEG, ...). Errors are InputErrors that
// name the file: missing, unreadable or truncated files never return an empty image.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mgso/image/image.h"

namespace mgso {

struct ReadImageInfo {
  int source_channels = 0;  // channels in the file (1 = grayscale, 3 = colour, 4 = with alpha)
  int source_depth_bits = 0;
};

// Colour image as RGB (a grayscale file is replicated into the three channels).
ImageRgb8 ReadImageRgb(const std::filesystem::path& path, ReadImageInfo* info = nullptr);
// Decodes an image held in memory (e.g. an archive member) exactly as ReadImageRgb reads a
// file; `source` names it in errors.
ImageRgb8 DecodeImageRgb(const std::vector<std::uint8_t>& bytes, const std::string& source,
                         ReadImageInfo* info = nullptr);
// 8-bit grayscale (colour files are converted with 0.299 R + 0.587 G + 0.114 B).
ImageU8 ReadImageGray(const std::filesystem::path& path, ReadImageInfo* info = nullptr);
// 16-bit single-channel image (e.g. TUM depth, scale 5000 per metre), or an 8-bit one widened.
ImageU16 ReadImageU16(const std::filesystem::path& path);

// Writers create nothing partial: the image is encoded in memory, then written.
void WriteImage(const std::filesystem::path& path, const ImageU8& image);
void WriteImage(const std::filesystem::path& path, const ImageRgb8& image);
void WriteImage(const std::filesystem::path& path, const ImageU16& image);
// Encodes in memory in the format of a file extension (".png", ".jpg").
std::vector<std::uint8_t> EncodeImage(const ImageRgb8& image, const std::string& extension);

}  // namespace mgso
