#include "mgso/io/dso_dataset.h"

#include <cstdio>
#include <sstream>

#include <gtest/gtest.h>

#ifdef MGSO_HAVE_LIBZIP
#include <zip.h>
#endif

#include "mgso/io/config.h"
#include "mgso/io/open_dataset.h"
#include "mgso/io/zip_archive.h"
#include "mgso/testing/dataset_test_util.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::io {
namespace {

using testing::ExpectInputError;
using testing::ExpectPoseNear;
using testing::PinholeCameraText;
using testing::TestPose;

constexpr int kWidth = 20;
constexpr int kHeight = 12;

ImageU8 GrayImage(int frame) { return testing::GrayPatternImage(kWidth, kHeight, frame); }

std::string ImageName(int i) {
  char name[32];
  std::snprintf(name, sizeof(name), "%05d.png", i);
  return name;
}

std::string ResponseLine() {
  std::ostringstream line;
  for (int i = 0; i < 256; ++i) line << (i * 1.5 + 0.25 * i * i / 255.0) << " ";
  return line.str() + "\n";
}

class DsoDatasetTest : public ::testing::Test {
 protected:
  std::filesystem::path WriteSequence(int frames) {
    auto folder = dir_.path() / "sequence_01";
    dir_.WriteFile("sequence_01/camera.txt", PinholeCameraText(kWidth, kHeight));
    std::filesystem::create_directories(folder / "images");
    for (int i = 0; i < frames; ++i) WriteImage(folder / "images" / ImageName(i), GrayImage(i));
    // Not an image: ignored.
    dir_.WriteFile("sequence_01/images/notes.txt", "hello\n");
    return folder;
  }

  ::mgso::testing::ScopedTempDir dir_;
};

TEST_F(DsoDatasetTest, ReadsTimesExposuresPhotometricsGroundTruthAndDepth) {
  const auto folder = WriteSequence(3);
  dir_.WriteFile("sequence_01/times.txt",
                 "00000 100.0 10.5\n00001 100.05 11.0\n00002 100.1 12.25\n");
  dir_.WriteFile("sequence_01/pcalib.txt", ResponseLine());
  WriteImage(folder / "vignette.png", ImageU8(kWidth, kHeight, 200));
  std::ostringstream gt;
  gt.precision(17);
  for (int k = 0; k < 3; ++k) {
    const SE3d pose = TestPose(k);
    const Quatd& q = pose.unit_quaternion();
    gt << 100.0 + 0.05 * k + 0.003 << " " << pose.translation().x() << " " << pose.translation().y()
       << " " << pose.translation().z() << " " << q.x() << " " << q.y() << " " << q.z() << " "
       << q.w() << "\n";
  }
  dir_.WriteFile("sequence_01/groundtruth.txt", gt.str());
  std::filesystem::create_directories(folder / "depth");
  WriteImage(folder / "depth" / ImageName(0), ImageU16(kWidth, kHeight, 2000));
  dir_.WriteFile("sequence_01/depth_scale.txt", "1000\n");

  const auto dataset = OpenDataset(folder);
  const SequenceInfo& info = dataset->info();
  EXPECT_EQ(info.format, "dso");
  EXPECT_EQ(info.name, "sequence_01");
  EXPECT_TRUE(info.grayscale);
  EXPECT_TRUE(info.photometric.has_response());
  EXPECT_TRUE(info.photometric.has_vignette());
  EXPECT_NEAR(info.fps, 20.0, 1e-9);  // measured from times.txt
  EXPECT_EQ(info.depth_scale, 1000.0);
  ASSERT_EQ(dataset->size(), 3);
  const double exposures[3] = {10.5, 11.0, 12.25};
  for (int i = 0; i < 3; ++i) {
    const Frame frame = dataset->ReadFrame(i);
    EXPECT_DOUBLE_EQ(frame.timestamp, 100.0 + 0.05 * i);
    EXPECT_EQ(frame.exposure_ms, exposures[i]);
    EXPECT_EQ(frame.rgb(4, 2, 0), 20 * i + 4);
    EXPECT_EQ(frame.rgb(4, 2, 2), 20 * i + 4);
    ASSERT_TRUE(frame.world_from_cam.has_value());
    ExpectPoseNear(*frame.world_from_cam, TestPose(i), 1e-12);
  }
  EXPECT_FLOAT_EQ((*dataset->ReadDepth(0))(1, 1), 2.0f);
  EXPECT_FALSE(dataset->ReadDepth(1).has_value());
}

TEST_F(DsoDatasetTest, WithoutTimesFramesAreEvenlySpaced) {
  const auto folder = WriteSequence(3);
  const auto dataset = OpenDsoDataset(folder, {});
  EXPECT_EQ(dataset->info().fps, 30.0);
  EXPECT_DOUBLE_EQ(dataset->PeekFrame(2)->timestamp, 2 / 30.0);
  EXPECT_FALSE(dataset->PeekFrame(2)->exposure_ms.has_value());
  EXPECT_FALSE(dataset->info().photometric.has_response());
  DatasetOptions options;
  options.fps = 10;
  const auto slow = OpenDsoDataset(folder, options);
  EXPECT_EQ(slow->info().fps, 10.0);
  EXPECT_DOUBLE_EQ(slow->PeekFrame(2)->timestamp, 0.2);
}

TEST_F(DsoDatasetTest, BadTimesNameFileAndLine) {
  const auto folder = WriteSequence(3);
  const std::string times = (folder / "times.txt").string();
  dir_.WriteFile("sequence_01/times.txt", "0 1.0\n1 2.0\n");
  ExpectInputError([&] { OpenDsoDataset(folder, {}); }, {times, "2 lines for 3 images"});
  dir_.WriteFile("sequence_01/times.txt", "0 1.0\n1 x\n2 3.0\n");
  ExpectInputError([&] { OpenDsoDataset(folder, {}); }, {times + ":2", "'x'"});
  dir_.WriteFile("sequence_01/times.txt", "0 1.0\n1 3.0\n2 2.0\n");
  ExpectInputError([&] { OpenDsoDataset(folder, {}); }, {times + ":3", "back in time"});
  dir_.WriteFile("sequence_01/times.txt", "0 1.0 5\n1 2.0\n2 3.0 5\n");
  ExpectInputError([&] { OpenDsoDataset(folder, {}); }, {times + ":2", "exposure"});
  dir_.WriteFile("sequence_01/times.txt", "0 1.0 1 2\n1 2.0\n2 3.0\n");
  ExpectInputError([&] { OpenDsoDataset(folder, {}); }, {times + ":1"});
}

// One image missing (00001.png) and a different line missing (id 2): the counts agree, but
// every timestamp after the gap would belong to the wrong image.
TEST_F(DsoDatasetTest, TimesIdsMustMatchTheImages) {
  const auto folder = WriteSequence(4);
  std::filesystem::remove(folder / "images" / ImageName(1));
  const std::string times = (folder / "times.txt").string();
  dir_.WriteFile("sequence_01/times.txt", "0 1.0\n1 2.0\n3 4.0\n");
  ExpectInputError([&] { OpenDsoDataset(folder, {}); },
                   {times + ":2", "id '1'", "00002.png", "missing"});
  dir_.WriteFile("sequence_01/times.txt", "00000 1.0\n2 3.0\n3 4.0\n");
  const auto dataset = OpenDsoDataset(folder, {});
  EXPECT_DOUBLE_EQ(dataset->PeekFrame(1)->timestamp, 3.0);
}

TEST_F(DsoDatasetTest, BadFoldersAndImages) {
  const auto folder = WriteSequence(3);
  // A wrong-sized image fails when it is read, naming it.
  WriteImage(folder / "images" / ImageName(2), ImageU8(kWidth + 1, kHeight));
  const auto dataset = OpenDsoDataset(folder, {});
  ExpectInputError([&] { dataset->ReadFrame(2); }, {ImageName(2), "21x12"});
  // A vignette of another size.
  WriteImage(folder / "vignette.png", ImageU8(5, 5, 255));
  ExpectInputError([&] { OpenDsoDataset(folder, {}); }, {"vignette.png"});
  std::filesystem::remove(folder / "vignette.png");
  // No calibration.
  std::filesystem::remove(folder / "camera.txt");
  ExpectInputError([&] { OpenDsoDataset(folder, {}); }, {"camera.txt", "--calib"});
  // An empty image folder.
  const auto empty = dir_.path() / "empty";
  std::filesystem::create_directories(empty / "images");
  dir_.WriteFile("empty/camera.txt", PinholeCameraText(kWidth, kHeight));
  ExpectInputError([&] { OpenDsoDataset(empty, {}); }, {"images", "no images"});
}

#ifdef MGSO_HAVE_LIBZIP

// Writes the given members into a zip file (stored as given; libzip compresses them).
void WriteZip(const std::filesystem::path& path,
              const std::vector<std::pair<std::string, std::string>>& members) {
  int error = 0;
  zip_t* archive = zip_open(path.string().c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  ASSERT_NE(archive, nullptr);
  for (const auto& [name, bytes] : members) {
    // libzip reads the buffer at zip_close; the strings outlive it.
    zip_source_t* source = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    ASSERT_NE(source, nullptr);
    ASSERT_GE(zip_file_add(archive, name.c_str(), source, ZIP_FL_OVERWRITE), 0);
  }
  ASSERT_EQ(zip_close(archive), 0);
}

TEST_F(DsoDatasetTest, ReadsImagesFromAZip) {
  const auto folder = WriteSequence(3);
  std::vector<std::pair<std::string, std::string>> members;
  // Out of order in the archive: frames follow the sorted names.
  for (int i : {2, 0, 1}) {
    members.emplace_back(ImageName(i), ReadTextFile(folder / "images" / ImageName(i)));
  }
  members.emplace_back("readme.txt", "not an image");
  std::filesystem::remove_all(folder / "images");
  WriteZip(folder / "images.zip", members);

  const auto dataset = OpenDataset(folder);
  EXPECT_EQ(dataset->info().format, "dso");
  ASSERT_EQ(dataset->size(), 3);
  EXPECT_TRUE(dataset->info().grayscale);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(dataset->ReadFrame(i).rgb(3, 1, 1), 20 * i + 3);
  EXPECT_NE(dataset->ReadFrame(1).source.find("images.zip:00001.png"), std::string::npos);

  // A corrupt member fails at ReadFrame, naming archive and member.
  members[0].second = members[0].second.substr(0, members[0].second.size() / 2);
  WriteZip(folder / "images.zip", members);
  const auto corrupt = OpenDataset(folder);
  ExpectInputError([&] { corrupt->ReadFrame(2); }, {"images.zip:00002.png"});
}

TEST_F(DsoDatasetTest, NotAZipArchive) {
  const auto path = dir_.WriteFile("bad.zip", "this is not a zip file");
  ExpectInputError([&] { ZipArchive archive(path); }, {"bad.zip", "zip"});
}

#else

TEST_F(DsoDatasetTest, ZipNeedsLibzip) {
  const auto folder = WriteSequence(1);
  std::filesystem::remove_all(folder / "images");
  dir_.WriteFile("sequence_01/images.zip", "PK");
  EXPECT_FALSE(ZipArchive::Supported());
  ExpectInputError([&] { OpenDsoDataset(folder, {}); }, {"images.zip", "without libzip"});
}

#endif  // MGSO_HAVE_LIBZIP

}  // namespace
}  // namespace mgso::io
