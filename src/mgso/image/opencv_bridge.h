#pragma once
// Zero-copy views of MGSO images as cv::Mat, and copies back. Include only from .cc files:
// OpenCV headers stay out of the public headers.

#include <cstring>
#include <string>

#include <opencv2/core.hpp>

#include "mgso/image/image.h"

namespace mgso {

template <typename T>
constexpr int CvDepth() {
  if constexpr (std::is_same_v<T, std::uint8_t>) return CV_8U;
  if constexpr (std::is_same_v<T, std::uint16_t>) return CV_16U;
  if constexpr (std::is_same_v<T, float>) return CV_32F;
  if constexpr (std::is_same_v<T, double>) return CV_64F;
  return -1;
}

// A cv::Mat header over the image's buffer (valid while the image lives and is not resized).
template <typename T, int C>
cv::Mat AsCvMat(Image<T, C>& image) {
  return cv::Mat(image.height(), image.width(), CV_MAKETYPE(CvDepth<T>(), C), image.data());
}
template <typename T, int C>
cv::Mat AsCvMat(const Image<T, C>& image) {
  return cv::Mat(image.height(), image.width(), CV_MAKETYPE(CvDepth<T>(), C),
                 const_cast<T*>(image.data()));
}

// Copies a cv::Mat of matching type into a new image.
template <typename T, int C>
Image<T, C> FromCvMat(const cv::Mat& mat) {
  MGSO_CHECK(mat.type() == CV_MAKETYPE(CvDepth<T>(), C), "cv::Mat type mismatch");
  Image<T, C> image(mat.cols, mat.rows);
  const std::size_t row_bytes = sizeof(T) * C * static_cast<std::size_t>(mat.cols);
  for (int y = 0; y < mat.rows; ++y) std::memcpy(image.row(y), mat.ptr(y), row_bytes);
  return image;
}

// Any 8- or 16-bit OpenCV image (gray, BGR or BGRA, as imread and VideoCapture give them) as
// RGB; 16-bit values are scaled to 8 bits. InputError(source, ...) for other layouts.
ImageRgb8 CvMatToRgb8(const cv::Mat& mat, const std::string& source);

}  // namespace mgso
