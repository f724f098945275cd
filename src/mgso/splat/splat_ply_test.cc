#include "mgso/splat/splat_ply.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mgso/io/config.h"
#include "mgso/testing/expect_error.h"
#include "mgso/testing/temp_dir.h"
#include "mgso/util/error.h"
#include "mgso/util/random.h"

namespace mgso::splat {
namespace {

namespace fs = std::filesystem;

Gaussians RandomGaussians(int n, int degree, std::uint64_t seed) {
  SplitMix64 rng(seed);
  Gaussians g = Gaussians::Zeros(n, degree);
  for (int p = 0; p < kNumParams; ++p) {
    for (float& x : g.Data(static_cast<Param>(p))) {
      x = static_cast<float>(rng.Uniform() * 4.0 - 2.0);
    }
  }
  return g;
}

// Values whose bits a lossy path would change.
void AddOddValues(Gaussians* g) {
  g->position[0] = -0.0f;
  g->position[1] = 1e-40f;  // subnormal
  g->color[0] = std::numeric_limits<float>::max();
  g->opacity_logit[0] = std::numeric_limits<float>::lowest();
  g->log_scale[0] = 0.1f;  // not exact in binary, exact as float bits
}

void ExpectBitEqual(const Gaussians& a, const Gaussians& b) {
  ASSERT_EQ(a.sh_degree, b.sh_degree);
  ASSERT_EQ(a.size(), b.size());
  for (int p = 0; p < kNumParams; ++p) {
    const auto param = static_cast<Param>(p);
    ASSERT_EQ(a.Data(param).size(), b.Data(param).size()) << "param " << p;
    if (a.Data(param).empty()) continue;  // memcmp of null pointers is undefined
    EXPECT_EQ(std::memcmp(a.Data(param).data(), b.Data(param).data(),
                          a.Data(param).size() * sizeof(float)),
              0)
        << "param " << p;
  }
}

// The header 3DGS's save_ply (plyfile) writes: the names of construct_list_of_attributes.
std::string StandardHeader(int n, int f_rest) {
  std::string names = "x y z nx ny nz f_dc_0 f_dc_1 f_dc_2 ";
  for (int i = 0; i < f_rest; ++i) names += "f_rest_" + std::to_string(i) + " ";
  names += "opacity scale_0 scale_1 scale_2 rot_0 rot_1 rot_2 rot_3";
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) + "\n";
  std::size_t start = 0;
  while (start < names.size()) {
    const std::size_t end = std::min(names.find(' ', start), names.size());
    header += "property float " + names.substr(start, end - start) + "\n";
    start = end + 1;
  }
  return header + "end_header\n";
}

// The floats of record i of a written file.
std::vector<float> Record(const std::string& file, int i, int floats_per_record) {
  const std::size_t body = file.find("end_header\n") + 11;
  std::vector<float> record(static_cast<std::size_t>(floats_per_record));
  std::memcpy(record.data(),
              file.data() + body + 4 * static_cast<std::size_t>(i * floats_per_record),
              record.size() * 4);
  return record;
}

template <typename T>
void Put(std::string* out, T value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// The reader's InputError names the file and the problem.
void ExpectInputErrorNamingFile(const fs::path& path, const std::string& problem) {
  mgso::testing::ExpectInputError([&] { ReadSplatPly(path); }, {path.string(), problem});
}

class SplatPlyTest : public ::testing::Test {
 protected:
  testing::ScopedTempDir dir_;
  fs::path Path(const std::string& name) const { return dir_.path() / name; }
};

TEST_F(SplatPlyTest, WritesTheStandardHeaderAndRecordSize) {
  for (int degree = 0; degree <= 3; ++degree) {
    const Gaussians g = RandomGaussians(7, degree, 1);
    const fs::path path = Path("map" + std::to_string(degree) + ".ply");
    WriteSplatPly(path, g);
    const std::string file = io::ReadTextFile(path);
    const int f_rest = 3 * ShRestCoefficients(degree);
    const std::string header = StandardHeader(7, f_rest);
    ASSERT_EQ(file.substr(0, header.size()), header) << "degree " << degree;
    EXPECT_EQ(file.size(), header.size() + 4 * (17 + f_rest) * 7);
    EXPECT_EQ(fs::file_size(path), SplatPlyFileSize(g));
    EXPECT_EQ(SplatPlyHeader(7, f_rest), header);
  }
  // The layout's own sizes: 68 B per Gaussian at degree 0, 248 B at degree 3.
  EXPECT_EQ(SplatPlyFileSize(Gaussians::Zeros(1000, 0)) - SplatPlyHeader(1000, 0).size(), 68000u);
  EXPECT_EQ(SplatPlyFileSize(Gaussians::Zeros(1000, 3)) - SplatPlyHeader(1000, 45).size(), 248000u);
  // The header: 410 + digits(N) bytes at degree 0, 1525 + digits(N) at degree 3.
  EXPECT_EQ(SplatPlyHeader(5000, 0).size(), 410u + 4);
  EXPECT_EQ(SplatPlyHeader(5000, 45).size(), 1525u + 4);
  EXPECT_FALSE(fs::exists(Path("map0.ply.tmp")));  // written through a rename
}

TEST_F(SplatPlyTest, RecordHoldsTheRawParametersAndZeroNormals) {
  const Gaussians g = RandomGaussians(3, 0, 2);
  WriteSplatPly(Path("map.ply"), g);
  const std::vector<float> r = Record(io::ReadTextFile(Path("map.ply")), 2, 17);
  const std::vector<float> expected = {g.position[6],
                                       g.position[7],
                                       g.position[8],
                                       0,
                                       0,
                                       0,
                                       g.color[6],
                                       g.color[7],
                                       g.color[8],
                                       g.opacity_logit[2],
                                       g.log_scale[6],
                                       g.log_scale[7],
                                       g.log_scale[8],
                                       g.rotation[8],
                                       g.rotation[9],
                                       g.rotation[10],
                                       g.rotation[11]};
  EXPECT_EQ(r, expected);
}

TEST_F(SplatPlyTest, BinaryRoundTripIsBitExact) {
  for (int degree = 0; degree <= 3; ++degree) {
    Gaussians g = RandomGaussians(11, degree, 3 + static_cast<std::uint64_t>(degree));
    AddOddValues(&g);
    const fs::path path = Path("map.ply");
    WriteSplatPly(path, g);
    ExpectBitEqual(ReadSplatPly(path), g);
  }
  // An empty map too.
  WriteSplatPly(Path("empty.ply"), Gaussians::Zeros(0, 3));
  EXPECT_EQ(ReadSplatPly(Path("empty.ply")).size(), 0);
  EXPECT_EQ(ReadSplatPly(Path("empty.ply")).sh_degree, 3);
}

TEST_F(SplatPlyTest, FRestIsChannelMajor) {
  // Degree 3: coefficient k = 2 (band index 3) of green is f_rest_{1·15 + 2} = f_rest_17.
  Gaussians g = Gaussians::Zeros(2, 3);
  g.sh_rest[45 + 3 * 2 + 1] = 7.5f;  // row 1, our layout 3k + ch
  WriteSplatPly(Path("map.ply"), g);
  std::vector<float> r = Record(io::ReadTextFile(Path("map.ply")), 1, 62);
  for (int j = 0; j < 45; ++j) {
    EXPECT_EQ(r[9 + static_cast<std::size_t>(j)], j == 17 ? 7.5f : 0.0f) << "f_rest_" << j;
  }
  // Degree 1: coefficient k = 0 of blue is f_rest_{2·3 + 0} = f_rest_6.
  Gaussians g1 = Gaussians::Zeros(1, 1);
  g1.sh_rest[3 * 0 + 2] = -3.0f;
  WriteSplatPly(Path("map1.ply"), g1);
  r = Record(io::ReadTextFile(Path("map1.ply")), 0, 26);
  for (int j = 0; j < 9; ++j) EXPECT_EQ(r[9 + static_cast<std::size_t>(j)], j == 6 ? -3.0f : 0.0f);
}

TEST_F(SplatPlyTest, FRestZerosSwitchWritesTheDegree3Layout) {
  const Gaussians g = RandomGaussians(5, 0, 4);
  WriteSplatPly(Path("map.ply"), g, /*write_f_rest_zeros=*/true);
  const std::string file = io::ReadTextFile(Path("map.ply"));
  const std::string header = StandardHeader(5, 45);
  ASSERT_EQ(file.substr(0, header.size()), header);
  EXPECT_EQ(file.size(), header.size() + 248 * 5);
  EXPECT_EQ(fs::file_size(Path("map.ply")), SplatPlyFileSize(g, true));
  const Gaussians back = ReadSplatPly(Path("map.ply"));
  EXPECT_EQ(back.sh_degree, 3);
  EXPECT_EQ(back.sh_rest, std::vector<float>(5 * 45, 0.0f));
  EXPECT_EQ(back.position, g.position);
  EXPECT_EQ(back.color, g.color);
  EXPECT_EQ(back.rotation, g.rotation);
  EXPECT_EQ(back.opacity_logit, g.opacity_logit);
  EXPECT_EQ(back.log_scale, g.log_scale);

  // Degree 1 is padded: its band-1 coefficients keep their degree-3 places.
  Gaussians g1 = Gaussians::Zeros(1, 1);
  g1.sh_rest[3 * 1 + 2] = 0.5f;  // k = 1, blue → f_rest_{2·15 + 1}
  WriteSplatPly(Path("map1.ply"), g1, true);
  const std::vector<float> r = Record(io::ReadTextFile(Path("map1.ply")), 0, 62);
  for (int j = 0; j < 45; ++j) EXPECT_EQ(r[9 + static_cast<std::size_t>(j)], j == 31 ? 0.5f : 0.0f);
  const Gaussians back1 = ReadSplatPly(Path("map1.ply"));
  EXPECT_EQ(back1.sh_degree, 3);
  EXPECT_EQ(back1.sh_rest[3 * 1 + 2], 0.5f);
}

TEST_F(SplatPlyTest, ReadsAsciiWithCommentsExtraPropertiesAndAnyOrder) {
  // Degree 1 (9 f_rest), properties shuffled, extras, comments, CRLF, double types.
  std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment written by some viewer\r\nobj_info test\r\n"
      "element vertex 2\r\n";
  const std::vector<std::string> names = {
      "rot_3",    "f_rest_8", "x",        "opacity",  "scale_2",   "red",      "f_dc_1",
      "f_rest_0", "f_rest_1", "f_rest_2", "f_rest_3", "f_rest_4",  "f_rest_5", "f_rest_6",
      "f_rest_7", "y",        "nx",       "z",        "f_dc_0",    "f_dc_2",   "scale_0",
      "scale_1",  "rot_0",    "rot_1",    "rot_2",    "confidence"};
  for (const std::string& name : names) {
    text += std::string("property ") +
            (name == "red" ? "uchar "
             : name == "x" ? "double "
                           : "float ") +
            name + "\r\n";
  }
  text += "element face 0\r\nproperty list uchar int vertex_indices\r\nend_header\r\n";
  // Row i, property at position j has value (i+1)·100 + j (red 7).
  for (int i = 0; i < 2; ++i) {
    for (std::size_t j = 0; j < names.size(); ++j) {
      text += names[j] == "red" ? "7" : std::to_string((i + 1) * 100 + static_cast<int>(j));
      text += j + 1 < names.size() ? " " : "\r\n";
    }
  }
  const fs::path path = dir_.WriteFile("ascii.ply", text);
  const Gaussians g = ReadSplatPly(path);
  ASSERT_EQ(g.size(), 2);
  ASSERT_EQ(g.sh_degree, 1);
  auto value = [&](int i, const std::string& name) {
    const auto j = std::find(names.begin(), names.end(), name) - names.begin();
    return static_cast<float>((i + 1) * 100 + j);
  };
  for (int i = 0; i < 2; ++i) {
    const auto r = static_cast<std::size_t>(i);
    EXPECT_EQ(g.position[3 * r], value(i, "x"));
    EXPECT_EQ(g.position[3 * r + 2], value(i, "z"));
    EXPECT_EQ(g.color[3 * r + 1], value(i, "f_dc_1"));
    EXPECT_EQ(g.opacity_logit[r], value(i, "opacity"));
    EXPECT_EQ(g.log_scale[3 * r + 2], value(i, "scale_2"));
    EXPECT_EQ(g.rotation[4 * r + 3], value(i, "rot_3"));
    EXPECT_EQ(g.rotation[4 * r], value(i, "rot_0"));
    for (int j = 0; j < 9; ++j) {
      // f_rest_j is coefficient j % 3 of channel j / 3.
      EXPECT_EQ(
          g.sh_rest[9 * r + 3 * static_cast<std::size_t>(j % 3) + static_cast<std::size_t>(j / 3)],
          value(i, "f_rest_" + std::to_string(j)));
    }
  }
}

TEST_F(SplatPlyTest, ReadsBinaryWithDoublesAndExtraProperties) {
  const Gaussians g = RandomGaussians(3, 0, 5);
  // Same values, written as another tool might: doubles, an extra uchar, reordered.
  std::string file =
      "ply\nformat binary_little_endian 1.0\ncomment other tool\nelement vertex 3\n"
      "property double x\nproperty double y\nproperty double z\nproperty uchar flags\n"
      "property float rot_0\nproperty float rot_1\nproperty float rot_2\nproperty float rot_3\n"
      "property double opacity\nproperty float scale_0\nproperty float scale_1\n"
      "property float scale_2\nproperty float f_dc_0\nproperty float f_dc_1\n"
      "property float f_dc_2\nend_header\n";
  for (std::size_t i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) Put<double>(&file, g.position[3 * i + k]);
    Put<std::uint8_t>(&file, 255);
    for (int k = 0; k < 4; ++k) Put<float>(&file, g.rotation[4 * i + k]);
    Put<double>(&file, g.opacity_logit[i]);
    for (int k = 0; k < 3; ++k) Put<float>(&file, g.log_scale[3 * i + k]);
    for (int k = 0; k < 3; ++k) Put<float>(&file, g.color[3 * i + k]);
  }
  ExpectBitEqual(ReadSplatPly(dir_.WriteFile("other.ply", file)), g);
}

TEST_F(SplatPlyTest, MalformedInputNamesTheFileAndProblem) {
  const std::string good_header = StandardHeader(2, 0);
  const std::string good_body(2 * 68, '\0');
  auto write = [&](const std::string& name, const std::string& content) {
    return dir_.WriteFile(name, content);
  };
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    return s.replace(s.find(from), from.size(), to);
  };
  ExpectInputErrorNamingFile(Path("missing.ply"), "does not exist");
  ExpectInputErrorNamingFile(write("empty.ply", ""), "no 'ply' magic");
  ExpectInputErrorNamingFile(write("magic.ply", "PLY\n" + good_header.substr(4) + good_body),
                             "no 'ply' magic");
  ExpectInputErrorNamingFile(write("noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"),
                             "end_header");
  ExpectInputErrorNamingFile(
      write("missing_rot.ply", replace(good_header, "property float rot_3\n", "") + good_body),
      "missing required property 'rot_3'");
  ExpectInputErrorNamingFile(
      write("missing_x.ply",
            replace(good_header, "property float x\n", "property float q\n") + good_body),
      "missing required property 'x'");
  ExpectInputErrorNamingFile(write("short.ply", good_header + good_body.substr(0, 100)),
                             "shorter than its 2 vertices");
  ExpectInputErrorNamingFile(
      write("huge.ply", replace(good_header, "vertex 2", "vertex 100000000000000") + good_body),
      "shorter than its 100000000000000 vertices");
  ExpectInputErrorNamingFile(
      write("big_endian.ply",
            replace(good_header, "binary_little_endian", "binary_big_endian") + good_body),
      "unsupported PLY format 'binary_big_endian'");
  ExpectInputErrorNamingFile(
      write("f_rest.ply",
            replace(good_header, "property float opacity\n",
                    "property float f_rest_0\nproperty float f_rest_1\nproperty float opacity\n") +
                std::string(2 * 76, '\0')),
      "2 f_rest properties");
  ExpectInputErrorNamingFile(write("list.ply", replace(good_header, "property float nx\n",
                                                       "property list uchar int nx\n") +
                                                   good_body),
                             "list properties");
  ExpectInputErrorNamingFile(
      write("count.ply", replace(good_header, "vertex 2", "vertex -2") + good_body), "valid count");
  ExpectInputErrorNamingFile(
      write("type.ply", replace(good_header, "float x\n", "quad x\n") + good_body),
      "unknown property type 'quad'");
  ExpectInputErrorNamingFile(
      write("dup.ply", replace(good_header, "float nx\n", "float x\n") + good_body),
      "duplicate property 'x'");
  const std::string ascii_header = replace(good_header, "binary_little_endian", "ascii");
  ExpectInputErrorNamingFile(write("ascii.ply", ascii_header + "1 2 3 4 5 6 7 8 9 10 11 12 13 14 "
                                                               "15 16 17\n1 2 3\n"),
                             "vertex 1 has 3 values for 17 properties");
  ExpectInputErrorNamingFile(write("ascii_bad.ply", ascii_header +
                                                        "1 2 3 4 5 6 7 8 9 10 11 12 "
                                                        "13 14 15 16 abc\n" +
                                                        std::string(60, ' ')),
                             "vertex 0: property rot_3 is 'abc', not a number");
  // A 16- and an 18-number line are 34 numbers, as two good lines are: still malformed.
  ExpectInputErrorNamingFile(
      write("ascii_split.ply", ascii_header + "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16\n"
                                              "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18\n"),
      "ascii_split.ply:22: vertex 0 has 16 values for 17 properties");
}

// NaN or infinite positions, scales or opacities (train --init wrote maps with NaN vertices,
// eval render reported a PSNR of them): refused naming the vertex and the property.
TEST_F(SplatPlyTest, NonFiniteValuesNameTheVertexAndProperty) {
  Gaussians g = RandomGaussians(3, 0, 7);
  g.opacity_logit[1] = std::numeric_limits<float>::quiet_NaN();
  WriteSplatPly(Path("nan.ply"), g);
  ExpectInputErrorNamingFile(Path("nan.ply"), "vertex 1: property opacity is NaN");
  g = RandomGaussians(3, 0, 7);
  g.log_scale[3 * 2 + 1] = std::numeric_limits<float>::infinity();
  WriteSplatPly(Path("inf.ply"), g);
  ExpectInputErrorNamingFile(Path("inf.ply"), "vertex 2: property scale_1 is infinite");
  g = RandomGaussians(3, 0, 7);
  g.position[2] = -std::numeric_limits<float>::infinity();
  WriteSplatPly(Path("pos.ply"), g);
  ExpectInputErrorNamingFile(Path("pos.ply"), "vertex 0: property z is infinite");
  std::string ascii = StandardHeader(1, 0);
  ascii.replace(ascii.find("binary_little_endian"), 20, "ascii");
  ExpectInputErrorNamingFile(
      dir_.WriteFile("nan_ascii.ply", ascii + "nan 0 0 0 0 0 0 0 0 0 0 0 0 1 0 0 0\n"),
      "vertex 0: property x is NaN");
}

}  // namespace
}  // namespace mgso::splat
