#include "mgso/image/image_io.h"

#include <fstream>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mgso/image/opencv_bridge.h"
#include "mgso/util/atomic_file.h"

namespace mgso {
namespace {

std::vector<std::uint8_t> ReadBytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string(), "file does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string(), "not a file");
  // One read of the whole file (iterating a stream buffer byte by byte cost 2 % of a
  // real-time run's CPU).
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path.string(), "cannot be read");
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path.string(), "cannot be read");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
    throw InputError(path.string(), "cannot be read");
  }
  return bytes;
}

// Decoding from memory makes a truncated file an error, not a silently short image.
cv::Mat DecodeRaw(const std::vector<std::uint8_t>& bytes, const std::string& source, int flags) {
  if (bytes.empty()) throw InputError(source, "is empty");
  cv::Mat mat;
  try {
    mat = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw InputError(source, std::string("cannot be decoded as an image: ") + e.what());
  }
  if (mat.empty()) {
    throw InputError(source, "cannot be decoded as an image (corrupt or truncated?)");
  }
  return mat;
}

cv::Mat ReadRaw(const std::filesystem::path& path, int flags) {
  return DecodeRaw(ReadBytes(path), path.string(), flags);
}

void FillInfo(const cv::Mat& mat, ReadImageInfo* info) {
  if (info == nullptr) return;
  info->source_channels = mat.channels();
  info->source_depth_bits = mat.depth() == CV_16U ? 16 : 8;
}

cv::Mat To8Bit(const cv::Mat& mat) {
  if (mat.depth() == CV_8U) return mat;
  cv::Mat out;
  mat.convertTo(out, CV_8U, mat.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  return out;
}

std::vector<std::uint8_t> Encode(const cv::Mat& mat, const std::string& extension,
                                 const std::string& source) {
  if (extension.empty()) throw InputError(source, "has no file extension to choose a format");
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(extension, mat, bytes)) throw InputError(source, "cannot encode image");
  } catch (const cv::Exception& e) {
    throw InputError(source, std::string("cannot encode image: ") + e.what());
  }
  return bytes;
}

void WriteEncoded(const std::filesystem::path& path, const cv::Mat& mat) {
  const std::vector<std::uint8_t> bytes = Encode(mat, path.extension().string(), path.string());
  // Whole or absent after any stop (mgso/util/atomic_file.h).
  WriteFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace

ImageRgb8 ReadImageRgb(const std::filesystem::path& path, ReadImageInfo* info) {
  return DecodeImageRgb(ReadBytes(path), path.string(), info);
}

ImageRgb8 DecodeImageRgb(const std::vector<std::uint8_t>& bytes, const std::string& source,
                         ReadImageInfo* info) {
  const cv::Mat raw = DecodeRaw(bytes, source, cv::IMREAD_UNCHANGED);
  FillInfo(raw, info);
  return CvMatToRgb8(raw, source);
}

ImageRgb8 CvMatToRgb8(const cv::Mat& mat, const std::string& source) {
  if (mat.depth() != CV_8U && mat.depth() != CV_16U) {
    throw InputError(source, "unsupported pixel type (expected 8- or 16-bit)");
  }
  const cv::Mat bgr = To8Bit(mat);
  cv::Mat rgb;
  switch (bgr.channels()) {
    case 1:
      cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
      break;
    case 3:
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      break;
    case 4:
      cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
      break;
    default:
      throw InputError(source, "unsupported channel count " + std::to_string(bgr.channels()));
  }
  return FromCvMat<std::uint8_t, 3>(rgb);
}

ImageU8 ReadImageGray(const std::filesystem::path& path, ReadImageInfo* info) {
  const cv::Mat raw = ReadRaw(path, cv::IMREAD_UNCHANGED);
  FillInfo(raw, info);
  cv::Mat bgr = To8Bit(raw);
  cv::Mat gray;
  switch (bgr.channels()) {
    case 1:
      gray = bgr;
      break;
    case 3:
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(bgr, gray, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw InputError(path.string(),
                       "unsupported channel count " + std::to_string(bgr.channels()));
  }
  return FromCvMat<std::uint8_t, 1>(gray);
}

ImageU16 ReadImageU16(const std::filesystem::path& path) {
  cv::Mat raw = ReadRaw(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (raw.depth() == CV_8U) raw.convertTo(raw, CV_16U);
  if (raw.depth() != CV_16U || raw.channels() != 1) {
    throw InputError(path.string(), "expected a single-channel 8- or 16-bit image");
  }
  return FromCvMat<std::uint16_t, 1>(raw);
}

void WriteImage(const std::filesystem::path& path, const ImageU8& image) {
  WriteEncoded(path, AsCvMat(image));
}

void WriteImage(const std::filesystem::path& path, const ImageRgb8& image) {
  cv::Mat bgr;
  cv::cvtColor(AsCvMat(image), bgr, cv::COLOR_RGB2BGR);
  WriteEncoded(path, bgr);
}

void WriteImage(const std::filesystem::path& path, const ImageU16& image) {
  WriteEncoded(path, AsCvMat(image));
}

std::vector<std::uint8_t> EncodeImage(const ImageRgb8& image, const std::string& extension) {
  cv::Mat bgr;
  cv::cvtColor(AsCvMat(image), bgr, cv::COLOR_RGB2BGR);
  return Encode(bgr, extension, "image encoded as " + extension);
}

}  // namespace mgso
