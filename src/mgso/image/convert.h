#pragma once
// Pixel-type conversions between the 8-bit inputs and the float images the odometry and
// the splatting engine work on.

#include "mgso/image/image.h"

namespace mgso {

// Luma with the weights OpenCV's and DSO's grayscale reading use: 0.299 R + 0.587 G + 0.114 B,
// in [0, 255].
ImageF RgbToGray(const ImageRgb8& rgb);
ImageF ToFloat(const ImageU8& image);                                     // [0, 255]
ImageRgbF ToFloatRgb(const ImageRgb8& rgb, float scale = 1.0f / 255.0f);  // default [0, 1]
ImageRgb8 GrayToRgb(const ImageU8& gray);
// Rounds and clamps to [0, 255]; `scale` maps the float range onto it (255 for [0, 1]).
ImageRgb8 ToRgb8(const ImageRgbF& rgb, float scale = 255.0f);
ImageU8 ToU8(const ImageF& image, float scale = 1.0f);

}  // namespace mgso
