#include "mgso/io/euroc_dataset.h"

#include <cstdint>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "mgso/io/euroc_files.h"
#include "mgso/io/open_dataset.h"
#include "mgso/testing/dataset_test_util.h"
#include "mgso/testing/temp_dir.h"

namespace mgso::io {
namespace {

using testing::ExpectInputError;
using testing::WritePatternImage;

constexpr int kEurocWidth = 40;
constexpr int kEurocHeight = 30;
constexpr std::int64_t kBaseNs = 1403715273262142976;
constexpr std::int64_t kMs = 1'000'000;

// V1_01_easy's cam0 T_BS (row-major).
constexpr double kTbs[16] = {0.0148655429818,
                             -0.999880929698,
                             0.00414029679422,
                             -0.0216401454975,
                             0.999557249008,
                             0.0149672133247,
                             0.025715529948,
                             -0.064676986768,
                             -0.0257744366974,
                             0.00375618835797,
                             0.999660727178,
                             0.00981073058949,
                             0.0,
                             0.0,
                             0.0,
                             1.0};

Mat4d TbsMatrix() {
  Mat4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = kTbs[4 * r + c];
  }
  return m;
}

std::string SensorYaml(const std::string& intrinsics = "[30.5, 31.5, 19.5, 14.5]",
                       const std::string& distortion = "radial-tangential",
                       const std::string& t_bs_last_row = "0.0, 0.0, 0.0, 1.0") {
  std::ostringstream out;
  out.precision(17);
  out << "%YAML:1.0\n# General sensor definitions.\nsensor_type: camera\ncomment: test\n\n"
      << "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int i = 0; i < 12; ++i) out << kTbs[i] << ", ";
  out << t_bs_last_row << "]\n\nrate_hz: 20\nresolution: [" << kEurocWidth << ", " << kEurocHeight
      << "]\ncamera_model: pinhole\nintrinsics: " << intrinsics << " #fu, fv, cu, cv\n"
      << "distortion_model: " << distortion << "\n"
      << "distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n";
  return out.str();
}

// A slowly turning, moving body (small steps, so that interpolating body or camera poses
// agrees to far below the test tolerance).
SE3d BodyPose(int j) {
  const Vec3d axis = Vec3d(0.2, 0.9, -0.3).normalized();
  return SE3d(SO3d::Exp(axis * (0.4 + 0.0004 * j)), Vec3d(0.8 + 0.001 * j, 2.2, 0.9 - 0.0005 * j));
}

Mat4d Matrix(const Quatd& q, const Vec3d& t) {
  Mat4d m = Mat4d::Identity();
  m.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

class EurocDatasetTest : public ::testing::Test {
 protected:
  // seq/mav0 with 4 images: image 0 at a ground-truth sample, the others 2 ms after one.
  std::filesystem::path WriteSequence() {
    const auto cam0 = dir_.path() / "seq/mav0/cam0";
    dir_.WriteFile("seq/mav0/cam0/sensor.yaml", SensorYaml());
    std::string csv = "#timestamp [ns],filename\n";
    for (int i = 0; i < 4; ++i) {
      const std::int64_t ns = ImageNs(i);
      csv += std::to_string(ns) + "," + std::to_string(ns) + ".png\n";
      WritePatternImage(cam0 / "data" / (std::to_string(ns) + ".png"), kEurocWidth, kEurocHeight,
                        i);
    }
    dir_.WriteFile("seq/mav0/cam0/data.csv", csv);
    return dir_.path() / "seq";
  }

  static std::int64_t ImageNs(int i) { return kBaseNs + i * 50 * kMs + (i == 0 ? 0 : 2 * kMs); }
  // 200 Hz ground truth from 10 ms before the first image.
  static std::int64_t GroundTruthNs(int j) { return kBaseNs - 10 * kMs + j * 5 * kMs; }

  // state_groundtruth_estimate0/data.csv with EuRoC's 17 columns.
  void WriteStateGroundTruth(int rows) {
    std::ostringstream csv;
    csv.precision(17);
    csv << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
           "q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], "
           "b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], "
           "b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n";
    for (int j = 0; j < rows; ++j) {
      const SE3d pose = BodyPose(j);
      const Quatd& q = pose.unit_quaternion();
      const Vec3d& t = pose.translation();
      csv << GroundTruthNs(j) << "," << t.x() << "," << t.y() << "," << t.z() << "," << q.w() << ","
          << q.x() << "," << q.y() << "," << q.z()
          << ",0.1,0.2,0.3,-0.002,0.02,0.07,-0.01,0.1,0.07\n";
    }
    dir_.WriteFile("seq/mav0/state_groundtruth_estimate0/data.csv", csv.str());
  }

  ::mgso::testing::ScopedTempDir dir_;
};

TEST_F(EurocDatasetTest, ReadsSensorYaml) {
  const auto path = dir_.WriteFile("sensor.yaml", SensorYaml());
  const EurocCameraSensor sensor = ReadEurocCameraSensor(path);
  EXPECT_EQ(sensor.camera.width, kEurocWidth);
  EXPECT_EQ(sensor.camera.height, kEurocHeight);
  EXPECT_EQ(ModelName(sensor.camera), "RadTan");
  EXPECT_EQ(Params(sensor.camera),
            (std::vector<double>{30.5, 31.5, 19.5, 14.5, -0.28340811, 0.07395907, 0.00019359,
                                 1.76187114e-05, 0.0}));
  EXPECT_LT((sensor.body_from_cam.matrix() - TbsMatrix()).norm(), 1e-9);
  EXPECT_EQ(sensor.rate_hz, 20.0);

  const auto equidistant =
      dir_.WriteFile("equi.yaml", SensorYaml("[30, 31, 19, 14]", "equidistant"));
  EXPECT_EQ(ModelName(ReadEurocCameraSensor(equidistant).camera), "EquiDistant");
}

TEST_F(EurocDatasetTest, BadSensorYamlNamesFileAndLine) {
  const auto path = dir_.WriteFile("sensor.yaml", SensorYaml("[30.5, 31.5, 19.5]"));
  // Line 14 of the file (the %YAML line counts).
  ExpectInputError([&] { ReadEurocCameraSensor(path); }, {path.string() + ":14", "intrinsics"});
  dir_.WriteFile("sensor.yaml", SensorYaml("[30, 31, 19, 14]", "fisheye"));
  ExpectInputError([&] { ReadEurocCameraSensor(path); }, {path.string() + ":15", "fisheye"});
  dir_.WriteFile("sensor.yaml", SensorYaml("[30, 31, 19, 14]", "radtan", "0, 0, 1, 1"));
  ExpectInputError([&] { ReadEurocCameraSensor(path); }, {path.string() + ":9", "T_BS"});
  std::string text = SensorYaml();
  text.erase(text.find("intrinsics"),
             text.find('\n', text.find("intrinsics")) - text.find("intrinsics"));
  dir_.WriteFile("sensor.yaml", text);
  ExpectInputError([&] { ReadEurocCameraSensor(path); }, {path.string(), "'intrinsics'"});
  dir_.WriteFile("sensor.yaml", "%YAML:1.0\nresolution: [1, 2\n");
  ExpectInputError([&] { ReadEurocCameraSensor(path); }, {path.string(), "YAML"});
}

TEST(EurocFiles, ParsesNanosecondTimestamps) {
  EXPECT_EQ(ParseNanoseconds("1403715274312143104", "f", 1), 1403715274312143104);
  EXPECT_EQ(ParseNanoseconds("1403715274312143104.0000000000", "f", 1), 1403715274312143104);
  EXPECT_EQ(ParseNanoseconds("12.7", "f", 1), 13);
  ExpectInputError([] { ParseNanoseconds("12a", "file.csv", 7); }, {"file.csv:7", "12a"});
  ExpectInputError([] { ParseNanoseconds("1.2e9", "file.csv", 7); }, {"file.csv:7"});
  EXPECT_NEAR(NanosecondsToSeconds(1403715274312143104) - 1403715274.0, 0.312143104, 3e-7);
  // The whole seconds and the fraction are exact before the one rounding of the sum.
  EXPECT_EQ(NanosecondsToSeconds(1'500'000'000), 1.5);
}

TEST_F(EurocDatasetTest, BodyGroundTruthBecomesCameraPoses) {
  const auto folder = WriteSequence();
  WriteStateGroundTruth(40);  // 200 Hz over 195 ms: covers the 4 images
  const auto dataset = OpenDataset(folder);
  EXPECT_EQ(dataset->info().format, "euroc");
  EXPECT_EQ(dataset->info().name, "seq");
  EXPECT_EQ(dataset->info().fps, 20.0);
  EXPECT_EQ(dataset->info().calibration.output, UndistortSpec::Crop(kEurocWidth, kEurocHeight));
  ASSERT_EQ(dataset->size(), 4);
  ASSERT_EQ(dataset->ground_truth().size(), 40u);
  EXPECT_TRUE(dataset->info().grayscale == false);

  const Mat4d t_bs = TbsMatrix();
  for (int i = 0; i < 4; ++i) {
    const Frame frame = dataset->ReadFrame(i);
    EXPECT_EQ(frame.timestamp, NanosecondsToSeconds(ImageNs(i)));
    ASSERT_TRUE(frame.world_from_cam.has_value());
    // The body pose at the image time, from the two samples around it (or the exact one),
    // then world_from_cam = world_from_body · T_BS as 4×4 matrices.
    const std::int64_t offset = ImageNs(i) - GroundTruthNs(0);
    const int j = static_cast<int>(offset / (5 * kMs));
    const double alpha = static_cast<double>(offset % (5 * kMs)) / (5 * kMs);
    EXPECT_EQ(alpha, i == 0 ? 0.0 : 0.4);
    const SE3d a = BodyPose(j);
    const SE3d b = BodyPose(j + 1);
    const Quatd q = a.unit_quaternion().slerp(alpha, b.unit_quaternion());
    const Vec3d t = (1 - alpha) * a.translation() + alpha * b.translation();
    const Mat4d expected = Matrix(q, t) * t_bs;
    // Seconds at 1.4e9 s resolve 0.24 µs, so alpha is known to ~5e-5 of a 5 ms step: a
    // micrometre here.
    EXPECT_LT((frame.world_from_cam->matrix() - expected).norm(), 1e-6) << "frame " << i;
  }
}

TEST_F(EurocDatasetTest, GroundTruthSensorExtrinsicsAreApplied) {
  const auto folder = WriteSequence();
  WriteStateGroundTruth(40);
  // The estimate is of a sensor S' displaced from the body: world_from_body =
  // world_from_S' · (T_BS')⁻¹.
  dir_.WriteFile("seq/mav0/state_groundtruth_estimate0/sensor.yaml",
                 "%YAML:1.0\nT_BS:\n  cols: 4\n  rows: 4\n  data: [0, -1, 0, 0.5,\n"
                 "    1, 0, 0, 0,\n    0, 0, 1, 0.25,\n    0, 0, 0, 1]\n");
  Mat4d t_bs_gt;
  t_bs_gt << 0, -1, 0, 0.5, 1, 0, 0, 0, 0, 0, 1, 0.25, 0, 0, 0, 1;
  const auto dataset = OpenDataset(folder);
  const Frame frame = dataset->ReadFrame(0);
  const SE3d& sample = BodyPose(2);  // image 0 is at ground-truth row 2
  const Mat4d expected =
      Matrix(sample.unit_quaternion(), sample.translation()) * t_bs_gt.inverse() * TbsMatrix();
  EXPECT_LT((frame.world_from_cam->matrix() - expected).norm(), 1e-9);
}

TEST_F(EurocDatasetTest, PicksTheCameraGroundTruthFileThatFitsTheImages) {
  const auto folder = WriteSequence();
  // Three cam0 pose files: one covering only image 0, one covering all images exactly, one
  // covering them plus a long tail. The tight full cover wins.
  const auto write = [&](const std::string& name, std::int64_t first_ns, std::int64_t last_ns,
                         double x) {
    std::string csv = "#timestamp [ns],x,y,z,qw,qx,qy,qz\n";
    for (std::int64_t ns = first_ns; ns <= last_ns; ns += 5 * kMs) {
      csv += std::to_string(ns) + ".0000000000," + std::to_string(x) + ",0,0,1,0,0,0\n";
    }
    dir_.WriteFile("seq/" + name, csv);
  };
  write("S_GT_left_cam_short.txt", ImageNs(0), ImageNs(0) + 10 * kMs, 1.0);
  write("S_GT_left_cam_micro.txt", ImageNs(0), ImageNs(3) + 5 * kMs, 2.0);
  write("S_GT_left_cam_full.txt", ImageNs(0) - 1000 * kMs, ImageNs(3) + 1000 * kMs, 3.0);
  const auto dataset = OpenDataset(folder);
  EXPECT_EQ(std::filesystem::path(dataset->info().ground_truth_source).filename(),
            "S_GT_left_cam_micro.txt");
  EXPECT_EQ(dataset->ReadFrame(0).world_from_cam->translation().x(), 2.0);
  // The mav0 folder itself opens the same sequence, with the root's files.
  const auto from_mav0 = OpenDataset(folder / "mav0");
  EXPECT_EQ(from_mav0->info().name, "seq");
  EXPECT_EQ(from_mav0->ground_truth().size(), dataset->ground_truth().size());
  // A ground-truth option replaces them (TUM format, seconds).
  const auto tum = dir_.WriteFile(
      "gt.txt", std::to_string(NanosecondsToSeconds(ImageNs(0))) + " 7 0 0 0 0 0 1\n");
  DatasetOptions options;
  options.ground_truth = tum.string();
  options.gt_tolerance_s = 0.001;
  const auto overridden = OpenDataset(folder, options);
  EXPECT_EQ(overridden->ReadFrame(0).world_from_cam->translation().x(), 7.0);
  EXPECT_FALSE(overridden->PeekFrame(1)->world_from_cam.has_value());
}

TEST_F(EurocDatasetTest, BadFilesNameFileAndLine) {
  const auto folder = WriteSequence();
  const auto csv_path = folder / "mav0/cam0/data.csv";
  const std::string csv = csv_path.string();
  const std::string header = "#timestamp [ns],filename\n";
  const std::string first =
      std::to_string(ImageNs(0)) + "," + std::to_string(ImageNs(0)) + ".png\n";
  dir_.WriteFile("seq/mav0/cam0/data.csv", header + first + "1403715273312143104,nope.png\n");
  ExpectInputError([&] { OpenDataset(folder); }, {csv + ":3", "nope.png"});
  dir_.WriteFile("seq/mav0/cam0/data.csv", header + first + first);
  ExpectInputError([&] { OpenDataset(folder); }, {csv + ":3", "repeats"});
  dir_.WriteFile("seq/mav0/cam0/data.csv", header + first + "x1,y.png\n");
  ExpectInputError([&] { OpenDataset(folder); }, {csv + ":3", "x1"});
  dir_.WriteFile("seq/mav0/cam0/data.csv", header);
  ExpectInputError([&] { OpenDataset(folder); }, {csv, "no images"});

  dir_.WriteFile("seq/mav0/cam0/data.csv", header + first);
  WriteStateGroundTruth(3);
  const auto gt = folder / "mav0/state_groundtruth_estimate0/data.csv";
  std::ofstream(gt, std::ios::app) << "1403715273262142976,1,2,3\n";
  ExpectInputError([&] { OpenDataset(folder); }, {gt.string() + ":5", "8"});

  dir_.WriteFile("seq/mav0/state_groundtruth_estimate0/data.csv", "#t\n");
  std::filesystem::remove(folder / "mav0/cam0/sensor.yaml");
  ExpectInputError([&] { OpenDataset(folder); }, {"sensor.yaml"});
}

// The real V1_01_easy files (first 95 frames) shipped beside the project.
class EurocMicroTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = ::mgso::testing::SharedDataDir() / "euroc_v101_micro";
    if (!std::filesystem::is_directory(root_ / "mav0")) {
      GTEST_SKIP() << "no EuRoC sample at " << root_;
    }
  }
  std::filesystem::path root_;
};

struct CsvPose {
  std::int64_t ns = 0;
  Vec3d t;
  Vec4d wxyz;
};

// The raw rows of the cam0 ground-truth file, parsed here on their own.
std::vector<CsvPose> ReadRawRows(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<CsvPose> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream stream(line);
    std::string field;
    while (std::getline(stream, field, ',')) fields.push_back(field);
    CsvPose row;
    row.ns = std::stoll(fields[0].substr(0, fields[0].find('.')));
    row.t = Vec3d(std::stod(fields[1]), std::stod(fields[2]), std::stod(fields[3]));
    row.wxyz = Vec4d(std::stod(fields[4]), std::stod(fields[5]), std::stod(fields[6]),
                     std::stod(fields[7]));
    rows.push_back(row);
  }
  return rows;
}

std::vector<std::int64_t> ReadImageNs(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::int64_t> times;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != '#')
      times.push_back(std::stoll(line.substr(0, line.find(','))));
  }
  return times;
}

TEST_F(EurocMicroTest, ReadsTheRealSequence) {
  const auto dataset = OpenDataset(root_);
  const SequenceInfo& info = dataset->info();
  EXPECT_EQ(info.format, "euroc");
  EXPECT_EQ(info.name, "euroc_v101_micro");
  ASSERT_EQ(dataset->size(), 95);
  EXPECT_EQ(info.fps, 20.0);
  EXPECT_EQ(ModelName(info.calibration.input), "RadTan");
  EXPECT_EQ(Params(info.calibration.input),
            (std::vector<double>{458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907,
                                 0.00019359, 1.76187114e-05, 0.0}));
  EXPECT_EQ(info.calibration.input.width, 752);
  EXPECT_EQ(info.calibration.input.height, 480);
  EXPECT_EQ(info.calibration.output, UndistortSpec::Crop(752, 480));
  EXPECT_TRUE(info.grayscale);
  EXPECT_EQ(std::filesystem::path(info.ground_truth_source).filename(),
            "V101_GT_left_cam_micro.txt");

  const EurocCameraSensor sensor = ReadEurocCameraSensor(root_ / "mav0/cam0/sensor.yaml");
  EXPECT_LT((sensor.body_from_cam.matrix() - TbsMatrix()).norm(), 1e-9);

  const std::vector<CsvPose> rows = ReadRawRows(root_ / "V101_GT_left_cam_micro.txt");
  ASSERT_EQ(rows.size(), 74u);
  EXPECT_EQ(dataset->ground_truth().size(), 74u);
  const std::vector<std::int64_t> images = ReadImageNs(root_ / "mav0/cam0/data.csv");
  ASSERT_EQ(images.size(), 95u);
  int matched = 0;
  int with_pose = 0;
  for (int i = 0; i < 95; ++i) {
    const FrameMetadata frame = *dataset->PeekFrame(i);
    with_pose += frame.world_from_cam.has_value();
    for (const CsvPose& row : rows) {
      if (row.ns != images[static_cast<std::size_t>(i)]) continue;
      // An image at a ground-truth timestamp gets that row's pose, unchanged.
      ASSERT_TRUE(frame.world_from_cam.has_value()) << "frame " << i;
      EXPECT_LT((frame.world_from_cam->translation() - row.t).norm(), 1e-12);
      const Quatd q = frame.world_from_cam->unit_quaternion();
      const Vec4d wxyz(q.w(), q.x(), q.y(), q.z());
      EXPECT_LT(
          std::min((wxyz - row.wxyz.normalized()).norm(), (wxyz + row.wxyz.normalized()).norm()),
          1e-12);
      ++matched;
    }
  }
  EXPECT_EQ(matched, 74);
  EXPECT_EQ(with_pose, 74);  // the first 21 images precede the ground truth by > 20 ms
  EXPECT_FALSE(dataset->PeekFrame(0)->world_from_cam.has_value());

  const Frame frame = dataset->ReadFrame(94);
  EXPECT_EQ(frame.rgb.width(), 752);
  EXPECT_EQ(frame.rgb(100, 100, 0), frame.rgb(100, 100, 1));  // gray replicated
  EXPECT_EQ(frame.timestamp, NanosecondsToSeconds(images.back()));
}

TEST_F(EurocMicroTest, OpensFromTheMav0Folder) {
  const auto dataset = OpenDataset(root_ / "mav0");
  EXPECT_EQ(dataset->info().name, "euroc_v101_micro");
  EXPECT_EQ(dataset->size(), 95);
  EXPECT_EQ(dataset->ground_truth().size(), 74u);
}

}  // namespace
}  // namespace mgso::io
