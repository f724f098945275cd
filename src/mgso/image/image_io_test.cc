#include "mgso/image/image_io.h"

#include <fstream>

#include <gtest/gtest.h>

#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"

namespace mgso {
namespace {

TEST(ImageIo, PngRoundTripRgbGrayAnd16Bit) {
  testing::ScopedTempDir dir;
  ImageRgb8 rgb(7, 5);
  for (std::size_t i = 0; i < rgb.num_values(); ++i) rgb.data()[i] = static_cast<uint8_t>(i * 7);
  WriteImage(dir.path() / "rgb.png", rgb);
  ReadImageInfo info;
  const ImageRgb8 back = ReadImageRgb(dir.path() / "rgb.png", &info);
  EXPECT_EQ(info.source_channels, 3);
  ASSERT_TRUE(back.SameSize(rgb));
  for (std::size_t i = 0; i < rgb.num_values(); ++i) ASSERT_EQ(back.data()[i], rgb.data()[i]);
  // Channel order is RGB, not OpenCV's BGR.
  EXPECT_EQ(back(0, 0, 0), rgb(0, 0, 0));
  EXPECT_EQ(back(0, 0, 2), rgb(0, 0, 2));

  ImageU16 depth(4, 4);
  depth(1, 2) = 51234;
  WriteImage(dir.path() / "depth.png", depth);
  EXPECT_EQ(ReadImageU16(dir.path() / "depth.png")(1, 2), 51234);

  ImageU8 gray(3, 3, 200);
  WriteImage(dir.path() / "gray.png", gray);
  const ImageRgb8 gray_as_rgb = ReadImageRgb(dir.path() / "gray.png", &info);
  EXPECT_EQ(info.source_channels, 1);
  EXPECT_EQ(gray_as_rgb(1, 1, 2), 200);
  EXPECT_EQ(ReadImageGray(dir.path() / "gray.png")(2, 2), 200);
}

TEST(ImageIo, EncodedInMemoryDecodesToTheSameRgb) {
  ImageRgb8 rgb(6, 4);
  for (std::size_t i = 0; i < rgb.num_values(); ++i) rgb.data()[i] = static_cast<uint8_t>(i * 11);
  const std::vector<std::uint8_t> png = EncodeImage(rgb, ".png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');  // \x89PNG
  const ImageRgb8 back = DecodeImageRgb(png, "memory");
  ASSERT_TRUE(back.SameSize(rgb));
  for (std::size_t i = 0; i < rgb.num_values(); ++i) ASSERT_EQ(back.data()[i], rgb.data()[i]);
  const std::vector<std::uint8_t> jpeg = EncodeImage(rgb, ".jpg");
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);
  EXPECT_THROW(EncodeImage(rgb, ".nosuchformat"), InputError);
  EXPECT_THROW(EncodeImage(rgb, ""), InputError);
}

TEST(ImageIo, BadFilesGiveErrorsNamingTheFile) {
  testing::ScopedTempDir dir;
  const auto missing = dir.path() / "missing.png";
  try {
    ReadImageRgb(missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
  const auto junk = dir.WriteFile("junk.png", "this is not a png");
  EXPECT_THROW(ReadImageRgb(junk), InputError);
  const auto empty = dir.WriteFile("empty.png", "");
  EXPECT_THROW(ReadImageGray(empty), InputError);

  // A truncated PNG (first half of a real one) must not decode into a short image.
  ImageRgb8 big(64, 64, 100);
  for (std::size_t i = 0; i < big.num_values(); ++i) big.data()[i] = static_cast<uint8_t>(i * 13);
  WriteImage(dir.path() / "full.png", big);
  std::ifstream in(dir.path() / "full.png", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto truncated = dir.WriteFile("truncated.png", bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(ReadImageRgb(truncated), InputError);
}

}  // namespace
}  // namespace mgso
