// Tests of georient/point_cloud.hpp: round trips per format, preserved properties, byte order,
// truncation, and chunked streaming. Test files are generated in a temporary directory; the
// reference clouds in ../shared/data (beside the checkout) are read by path (tests skip when they
// are absent).
#include "georient/point_cloud.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "georient/cloud_map.hpp"
#include "georient/error.hpp"
#include "georient/geodesy.hpp"
#include "georient/transform_file.hpp"
#include "georient/workflow.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Independent of the library: explicit byte order, no host assumption.
template <typename T>
void put_bytes(std::string& out, T value, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  const std::uint16_t one = 1;
  const bool host_little = *reinterpret_cast<const unsigned char*>(&one) == 1;
  if (host_little == big_endian) std::reverse(b, b + sizeof(T));
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

template <typename T>
T get_bytes(const std::string& in, std::size_t offset, bool big_endian) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, in.data() + offset, sizeof(T));
  const std::uint16_t one = 1;
  const bool host_little = *reinterpret_cast<const unsigned char*>(&one) == 1;
  if (host_little == big_endian) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

class PointCloudTest : public testing::TempDirTest {
 protected:
  std::size_t num_entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir_), {}));
  }

  // A binary PLY: float x y z, uchar red, short label, then `faces` triangles (list uchar int).
  static std::string binary_ply(bool big_endian, int vertices, int faces, int truncate_to = -1) {
    std::string s = "ply\nformat ";
    s += big_endian ? "binary_big_endian" : "binary_little_endian";
    s += " 1.0\ncomment test cloud\nelement vertex " + std::to_string(vertices) +
         "\nproperty uchar red\nproperty float x\nproperty float y\nproperty float z\n"
         "property short label\n";
    if (faces > 0) {
      s += "element face " + std::to_string(faces) + "\nproperty list uchar int vertex_indices\n";
    }
    s += "end_header\n";
    const int stop = truncate_to >= 0 ? truncate_to : vertices;
    for (int i = 0; i < stop; ++i) {
      put_bytes<std::uint8_t>(s, static_cast<std::uint8_t>(i % 251), big_endian);
      put_bytes<float>(s, 0.5f * i, big_endian);
      put_bytes<float>(s, -1.25f * i, big_endian);
      put_bytes<float>(s, 1000.0f + i, big_endian);
      put_bytes<std::int16_t>(s, static_cast<std::int16_t>(-i), big_endian);
    }
    if (truncate_to >= 0) s += "xyz";  // a partial record
    for (int f = 0; f < faces && truncate_to < 0; ++f) {
      put_bytes<std::uint8_t>(s, 3, big_endian);
      for (int k = 0; k < 3; ++k) put_bytes<std::int32_t>(s, (f + k) % vertices, big_endian);
    }
    return s;
  }
};

const auto kShift = [](PointCloudChunk& c) { c.xyz.colwise() += Eigen::Vector3d(1.0, 2.0, 3.0); };
const auto kIdentity = [](PointCloudChunk&) {};

TEST_F(PointCloudTest, TextPreservesEverythingButCoordinates) {
  const std::string in = path("in.xyz");
  put(in,
      "# a comment\n"
      "X Y Z intensity label\n"
      "1.5 2.25 -3 0.75 ground\n"
      "\t10  20\t30 1 roof   \n"
      "\n"
      "# trailing comment\n"
      "0.5,1,2,extra, more\r\n"
      "# end\n");
  const std::int64_t n = transform_point_cloud(in, path("out.xyz"), kShift).points;
  EXPECT_EQ(n, 3);
  EXPECT_EQ(slurp(path("out.xyz")),
            "# a comment\n"
            "X Y Z intensity label\n"
            "2.5 4.25 0 0.75 ground\n"
            "\t11  22\t33 1 roof   \n"
            "\n"
            "# trailing comment\n"
            "1.5,3,5,extra, more\r\n"
            "# end\n");
}

TEST_F(PointCloudTest, TextIdentityIsByteExactForShortestNumbers) {
  const std::string text = "1 2 3 a\n-0.1 1e+100 5e-324 b\n123456.789 5200000.0625 -7 c\n";
  put(path("in.txt"), text);
  transform_point_cloud(path("in.txt"), path("out.txt"), kIdentity);
  EXPECT_EQ(slurp(path("out.txt")), text);
  const Eigen::Matrix3Xd xyz = read_point_cloud_xyz(path("out.txt"));
  ASSERT_EQ(xyz.cols(), 3);
  EXPECT_EQ(xyz(1, 2), 5200000.0625);
  EXPECT_EQ(xyz(2, 1), 5e-324);
}

TEST_F(PointCloudTest, TextErrorsNameLineAndColumn) {
  put(path("bad.xyz"), "# c\n1 2 3\n4 5 6\n7 8 12.5x\n");
  try {
    transform_point_cloud(path("bad.xyz"), path("out.xyz"), kIdentity);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path("bad.xyz") + ":4: column 3 (\"12.5x\"): not a number");
  }
  EXPECT_FALSE(fs::exists(path("out.xyz")));
  put(path("cols.xyz"), "1 2 3 4\n1 2 3\n");
  EXPECT_THROW(
      {
        try {
          read_point_cloud_xyz(path("cols.xyz"));
        } catch (const Error& e) {
          EXPECT_EQ(std::string(e.what()),
                    path("cols.xyz") + ":2: 3 columns, expected 4 as on line 1");
          throw;
        }
      },
      Error);
  put(path("two.xyz"), "1 2\n");
  EXPECT_THAT([&] { read_point_cloud_xyz(path("two.xyz")); },
              ::testing::ThrowsMessage<Error>(HasSubstr(":1: 2 columns, expected at least 3")));
  put(path("header2.xyz"), "x y z\nx y z\n");
  EXPECT_THAT([&] { read_point_cloud_xyz(path("header2.xyz")); },
              ::testing::ThrowsMessage<Error>(HasSubstr(":2: column 1 (\"x\"): not a number")));
  put(path("sign.xyz"), "1 +-2 3\n");  // one sign only (text.hpp): not read as -2
  EXPECT_THAT([&] { read_point_cloud_xyz(path("sign.xyz")); },
              ::testing::ThrowsMessage<Error>(HasSubstr(":1: column 2 (\"+-2\"): not a number")));
}

TEST_F(PointCloudTest, PlyAsciiKeepsPropertiesAndFaces) {
  const std::string in = path("in.ply");
  put(in,
      "ply\nformat ascii 1.0\ncomment made by hand\n"
      "element vertex 3\nproperty float nx\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0.25 1 2 3 255\n"
      "-0.5 4 5 6 0\n"
      "1e-3 7 8 9 17\n"
      "3 0 1 2\n");
  EXPECT_EQ(transform_point_cloud(in, path("out.ply"), kShift).points, 3);
  EXPECT_EQ(slurp(path("out.ply")),
            "ply\nformat ascii 1.0\ncomment made by hand\n"
            "element vertex 3\nproperty float nx\nproperty double x\nproperty double y\n"
            "property double z\nproperty uchar red\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "0.25 2 4 6 255\n"
            "-0.5 5 7 9 0\n"
            "1e-3 8 10 12 17\n"
            "3 0 1 2\n");
}

TEST_F(PointCloudTest, BinaryLittleEndianRoundTripPreservesBytes) {
  const int nv = 100, nf = 7;
  const std::string input = binary_ply(false, nv, nf);
  put(path("in.ply"), input);
  EXPECT_EQ(transform_point_cloud(path("in.ply"), path("out.ply"), kShift).points, nv);
  const std::string out = slurp(path("out.ply"));
  const std::string header_end = "end_header\n";
  const std::size_t in_data = input.find(header_end) + header_end.size();
  const std::size_t out_data = out.find(header_end) + header_end.size();
  EXPECT_THAT(out.substr(0, out_data), HasSubstr("property uchar red\nproperty double x\n"
                                                 "property double y\nproperty double z\n"
                                                 "property short label\nelement face 7\n"));
  const std::size_t in_rec = 1 + 3 * 4 + 2, out_rec = 1 + 3 * 8 + 2;
  ASSERT_EQ(out.size() - out_data, nv * out_rec + (input.size() - in_data - nv * in_rec));
  for (int i = 0; i < nv; ++i) {
    const std::size_t a = in_data + i * in_rec, b = out_data + i * out_rec;
    EXPECT_EQ(out[b], input[a]);                                // red, byte for byte
    EXPECT_EQ(out.substr(b + 25, 2), input.substr(a + 13, 2));  // label
    EXPECT_EQ(get_bytes<double>(out, b + 1, false), 0.5 * i + 1.0);
    EXPECT_EQ(get_bytes<double>(out, b + 9, false), -1.25 * i + 2.0);
    EXPECT_EQ(get_bytes<double>(out, b + 17, false), 1000.0 + i + 3.0);
  }
  // The faces after the vertices are copied unchanged.
  EXPECT_EQ(out.substr(out_data + nv * out_rec), input.substr(in_data + nv * in_rec));
}

TEST_F(PointCloudTest, BigEndianIsDecodedAndWrittenBigEndian) {
  // Hand-made: one vertex, float x = 1.5 is 3F C0 00 00 in big-endian IEEE 754.
  std::string s =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nproperty ushort k\nend_header\n";
  s += std::string("\x3F\xC0\x00\x00", 4) + std::string("\xC0\x00\x00\x00", 4) +  // 1.5, -2
       std::string("\x00\x00\x00\x00", 4) + std::string("\x01\x02", 2);           // 0, 258
  put(path("be.ply"), s);
  EXPECT_EQ(detect_point_cloud_format(path("be.ply")), PointCloudFormat::kPlyBinaryBigEndian);
  const Eigen::Matrix3Xd xyz = read_point_cloud_xyz(path("be.ply"));
  ASSERT_EQ(xyz.cols(), 1);
  EXPECT_EQ(xyz.col(0), Eigen::Vector3d(1.5, -2.0, 0.0));
  transform_point_cloud(path("be.ply"), path("out.ply"), kIdentity);
  const std::string out = slurp(path("out.ply"));
  const std::size_t d = out.find("end_header\n") + 11;
  // double 1.5 is 3F F8 00 .. 00 big-endian; the ushort keeps its bytes 01 02.
  EXPECT_EQ(out.substr(d, 8), std::string("\x3F\xF8\x00\x00\x00\x00\x00\x00", 8));
  EXPECT_EQ(out.substr(d + 24), std::string("\x01\x02", 2));
  // Converted to ascii: ushort 258.
  PointCloudOptions to_ascii;
  to_ascii.output_format = PointCloudFormat::kPlyAscii;
  transform_point_cloud(path("be.ply"), path("a.ply"), kIdentity, to_ascii);
  EXPECT_THAT(slurp(path("a.ply")), ::testing::EndsWith("end_header\n1.5 -2 0 258\n"));
}

TEST_F(PointCloudTest, ConversionsBetweenEncodingsAreExact) {
  const int nv = 50;
  put(path("le.ply"), binary_ply(false, nv, 0));
  PointCloudOptions o;
  o.output_format = PointCloudFormat::kPlyBinaryBigEndian;
  transform_point_cloud(path("le.ply"), path("be.ply"), kIdentity, o);
  o.output_format = PointCloudFormat::kPlyAscii;
  transform_point_cloud(path("be.ply"), path("ascii.ply"), kIdentity, o);
  o.output_format = PointCloudFormat::kPlyBinaryLittleEndian;
  transform_point_cloud(path("ascii.ply"), path("le2.ply"), kIdentity, o);
  o.output_format = PointCloudFormat::kText;
  transform_point_cloud(path("le2.ply"), path("t.xyz"), kIdentity, o);
  // LE -> BE -> ascii -> LE: every non-coordinate byte is back; x, y, z are doubles now.
  const std::string a = slurp(path("be.ply")), b = slurp(path("le2.ply"));
  const std::size_t da = a.find("end_header\n") + 11, db = b.find("end_header\n") + 11;
  ASSERT_EQ(a.size() - da, b.size() - db);
  const std::size_t rec = 1 + 3 * 8 + 2;  // red, x y z as doubles, label
  for (int i = 0; i < nv; ++i) {
    const std::size_t ra = da + i * rec, rb = db + i * rec;
    EXPECT_EQ(a[ra], b[rb]);
    EXPECT_EQ(get_bytes<std::int16_t>(a, ra + 25, true),
              get_bytes<std::int16_t>(b, rb + 25, false));
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(get_bytes<double>(a, ra + 1 + sizeof(double) * k, true),
                get_bytes<double>(b, rb + 1 + sizeof(double) * k, false));
    }
  }
  const std::string text = slurp(path("t.xyz"));
  EXPECT_THAT(text, ::testing::StartsWith("x y z red label\n0 -0 1000 0 0\n0.5 -1.25 1001 1 -1\n"));
  const Eigen::Matrix3Xd xyz = read_point_cloud_xyz(path("t.xyz"));
  ASSERT_EQ(xyz.cols(), nv);
  EXPECT_EQ(xyz(2, nv - 1), 1000.0 + nv - 1);
  // Text -> PLY: the vertex count is known before the header is written.
  o.output_format = PointCloudFormat::kPlyBinaryLittleEndian;
  transform_point_cloud(path("t.xyz"), path("t.ply"), kIdentity, o);
  EXPECT_THAT(slurp(path("t.ply")), HasSubstr("element vertex 50\n"));
  EXPECT_EQ(read_point_cloud_xyz(path("t.ply")), xyz);
}

TEST_F(PointCloudTest, FacesCannotBeConvertedBetweenEncodings) {
  put(path("f.ply"), binary_ply(false, 10, 2));
  PointCloudOptions o;
  o.output_format = PointCloudFormat::kPlyAscii;
  EXPECT_THAT([&] { transform_point_cloud(path("f.ply"), path("o.ply"), kIdentity, o); },
              ::testing::ThrowsMessage<Error>(HasSubstr("element \"face\" can be copied only")));
  EXPECT_EQ(num_entries(), 1u);
}

TEST_F(PointCloudTest, TruncatedBinaryIsRejectedAndLeavesNoOutput) {
  put(path("t.ply"), binary_ply(false, 5000, 0, 1234));
  try {
    transform_point_cloud(path("t.ply"), path("out.ply"), kIdentity);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path("t.ply") + ": truncated: vertex 1234 of 5000"));
  }
  EXPECT_FALSE(fs::exists(path("out.ply")));
  EXPECT_EQ(num_entries(), 1u);  // no temporary left either
  EXPECT_THAT([&] { read_point_cloud_xyz(path("t.ply")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("truncated: vertex 1234 of 5000")));
}

TEST_F(PointCloudTest, HeaderErrors) {
  put(path("i64.ply"),
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty int64 x\nend_header\n1\n");
  EXPECT_THAT([&] { read_point_cloud_xyz(path("i64.ply")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("property \"x\" has unsupported type "
                                                        "\"int64\"")));
  put(path("noend.ply"), "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n");
  EXPECT_THAT([&] { read_point_cloud_xyz(path("noend.ply")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no end_header")));
  put(path("noz.ply"),
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "end_header\n1 2\n");
  EXPECT_THAT([&] { read_point_cloud_xyz(path("noz.ply")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("has no property z")));
  put(path("fmt.ply"), "ply\nformat binary_middle_endian 1.0\nend_header\n");
  EXPECT_THAT([&] { read_point_cloud_xyz(path("fmt.ply")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("bad PLY header line 2")));
  put(path("count.ply"),
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n4 5\n");
  EXPECT_THAT([&] { read_point_cloud_xyz(path("count.ply")); },
              ::testing::ThrowsMessage<Error>(HasSubstr(":9: vertex 1: 2 values, expected 3")));
}

TEST_F(PointCloudTest, StreamsInChunks) {
  // ~2 M points in 65536-point chunks: every chunk is full except the last, they arrive in file
  // order, and every point is written once.
  const int nv = 2000003;
  put(path("big.ply"), binary_ply(false, nv, 0));
  std::vector<Eigen::Index> sizes;
  double expected_next_x = 0.0;
  bool in_order = true;
  const auto map = [&](PointCloudChunk& c) {
    Eigen::Matrix3Xd& xyz = c.xyz;
    sizes.push_back(xyz.cols());
    if (xyz(0, 0) != expected_next_x) in_order = false;
    expected_next_x = xyz(0, xyz.cols() - 1) + 0.5;
    xyz.row(2).array() -= 1000.0;
  };
  EXPECT_EQ(transform_point_cloud(path("big.ply"), path("out.ply"), map).points, nv);
  ASSERT_EQ(sizes.size(), 31u);  // ceil(2000003 / 65536)
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) EXPECT_EQ(sizes[i], 65536);
  EXPECT_EQ(sizes.back(), nv - 30 * 65536);
  EXPECT_TRUE(in_order);
  const Eigen::Matrix3Xd out = read_point_cloud_xyz(path("out.ply"));
  ASSERT_EQ(out.cols(), nv);
  for (const int i : {0, 65535, 65536, 1234567, nv - 1}) {
    EXPECT_EQ(out(0, i), 0.5 * i);
    EXPECT_EQ(out(2, i), static_cast<double>(static_cast<float>(1000.0f + i)) - 1000.0);
  }
}

TEST_F(PointCloudTest, ManyCommentsAreStreamedInOrder) {
  // More comment lines than a chunk holds, between points and at the end: all copied, in order.
  std::string text = "1 2 3\n";
  for (int i = 0; i < 25; ++i) text += "# c" + std::to_string(i) + "\n";
  text += "4 5 6\n";
  for (int i = 0; i < 25; ++i) text += "# d" + std::to_string(i) + "\n";
  put(path("c.xyz"), text);
  PointCloudOptions o;
  o.chunk_size = 4;
  std::vector<Eigen::Index> sizes;
  EXPECT_EQ(transform_point_cloud(
                path("c.xyz"), path("c_out.xyz"),
                [&](PointCloudChunk& c) { sizes.push_back(c.xyz.cols()); }, o)
                .points,
            2);
  EXPECT_EQ(slurp(path("c_out.xyz")), text);
  EXPECT_EQ(std::accumulate(sizes.begin(), sizes.end(), Eigen::Index{0}), 2);
  EXPECT_GT(sizes.size(), 2u);  // the comments were split over chunks of at most 4 lines
  EXPECT_EQ(read_point_cloud_xyz(path("c.xyz")).cols(), 2);
}

TEST_F(PointCloudTest, MapChangingThePointCountIsRejected) {
  put(path("a.xyz"), "1 2 3\n");
  const auto bad = [](PointCloudChunk& c) { c.xyz.resize(3, 0); };
  EXPECT_THROW(transform_point_cloud(path("a.xyz"), path("b.xyz"), bad), Error);
  EXPECT_EQ(num_entries(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Recognising the input (issue 13, item 2)

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(PointCloudTest, UnrecognisedTextIsAnErrorNamingLineAndCause) {
  const struct {
    const char* name;
    std::string text;
    std::string message;
  } cases[] = {
      {"hello.xyz", "hello world foo\n",
       ":1: column 1 (\"hello\"): not a number, and the line is not a header"},
      {"semi.xyz", "1.0;2.0;3.0\n", ":1: 1 column, expected at least 3 (x y z) (';' is not a"},
      {"x3.xyz", "1 2 3x\n4 5 6\n", ":1: column 3 (\"3x\"): not a number"},
      {"big.xyz", "1 2 1e400\n", ":1: column 3 (\"1e400\"): out of the range of a double"},
      {"inf.xyz", "x y z\n1 2 3\n1 inf 3\n", ":3: column 2 (\"inf\"): not a finite number"},
      {"nan.xyz", "1 2 3\nnan 2 3\n", ":2: column 1 (\"nan\"): not a finite number"},
      {"name.xyz", "id x y z\n", ":1: column 1 (\"id\"): not a number, and the line is not a"},
      {"empty.xyz", "", ": empty file, no points"},
      {"comments.xyz", "# only\n\n# comments\n", ": no points (3 lines"},
      {"header.xyz", "x y z\n", ": no points (1 lines"},
      {"nul.xyz", std::string("1 2 3\n4 5\0 6\n", 12),
       ":2: NUL byte at byte 4 of the line (a binary file?): \"4 5\\x00 6\""},
      {"hdrcols.xyz", "x y z nx ny nz\n1 2 3 0 0\n",
       ":2: 5 columns, expected 6 as named by the "
       "header on line 1"},
  };
  for (const auto& c : cases) {
    put(path(c.name), c.text);
    EXPECT_THAT(error_of([&] { transform_point_cloud(path(c.name), path("out.xyz"), kIdentity); }),
                HasSubstr(path(c.name) + c.message))
        << c.name;
    EXPECT_THAT(error_of([&] { read_point_cloud_xyz(path(c.name)); }),
                HasSubstr(path(c.name) + c.message))
        << c.name;
    EXPECT_FALSE(fs::exists(path("out.xyz"))) << c.name;
  }
  // Leica PTS: a first line with the point count, checked.
  put(path("a.pts"), "2\n1 2 3 -5 10 20 30\n4 5 6 -4 11 21 31\n");
  EXPECT_EQ(transform_point_cloud(path("a.pts"), path("a_out.pts"), kShift).points, 2);
  EXPECT_EQ(slurp(path("a_out.pts")), "2\n2 4 6 -5 10 20 30\n5 7 9 -4 11 21 31\n");
  put(path("b.pts"), "3\n1 2 3 -5 10 20 30\n4 5 6 -4 11 21 31\n");
  EXPECT_THAT(error_of([&] { read_point_cloud_xyz(path("b.pts")); }),
              HasSubstr(path("b.pts") + ":1: the point count line says 3 points, the file has 2"));
  // A UTF-8 byte order mark before the header is not part of the first name.
  put(path("bom.xyz"), "\xEF\xBB\xBFx y z\n1 2 3\n");
  EXPECT_EQ(read_point_cloud_xyz(path("bom.xyz")).col(0), Eigen::Vector3d(1, 2, 3));
  // A header is only a line naming x y z first and further names (CloudCompare's //X accepted).
  put(path("cc.txt"), "//X,Y,Z,R,G,B,Nx,Ny,Nz\n1,2,3,10,20,30,1,0,0\n");
  const PointCloudResult r = transform_point_cloud(path("cc.txt"), path("cc_out.txt"), kShift);
  EXPECT_EQ(r.points, 1);
  EXPECT_EQ(r.normals, "Nx Ny Nz");
  EXPECT_EQ(slurp(path("cc_out.txt")), "//X,Y,Z,R,G,B,Nx,Ny,Nz\n2,4,6,10,20,30,1,0,0\n");
}

TEST_F(PointCloudTest, BinaryFormatsAreRecognisedByTheirMagicBytes) {
  // LAS: read as LAS whatever the extension (here too short for a LAS header); asking for text
  // is an error naming both.
  put(path("scan.xyz"), std::string("LASF\0\0\0\0\x01\x02", 10));
  EXPECT_EQ(sniff_file_magic(path("scan.xyz")), FileMagic::kLas);
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("scan.xyz"), path("o.xyz"), kIdentity); }),
              HasSubstr(path("scan.xyz") + ": truncated LAS header: the file has 10 bytes"));
  PointCloudOptions as_text;
  as_text.input_format = PointCloudFormat::kText;
  EXPECT_THAT(
      error_of([&] { transform_point_cloud(path("scan.xyz"), path("o.xyz"), kIdentity, as_text); }),
      HasSubstr(path("scan.xyz") + ": the file is LAS (by its first bytes), not text"));
  EXPECT_THAT(error_of([&] { detect_point_cloud_format(path("scan.xyz")); }),
              HasSubstr("truncated LAS header"));
  // A PLY named .xyz is read as PLY; asking for text is an error naming both.
  put(path("cloud.xyz"), binary_ply(false, 3, 0));
  EXPECT_EQ(detect_point_cloud_format(path("cloud.xyz")), PointCloudFormat::kPlyBinaryLittleEndian);
  EXPECT_EQ(read_point_cloud_xyz(path("cloud.xyz")).cols(), 3);
  PointCloudOptions text;
  text.input_format = PointCloudFormat::kText;
  EXPECT_THAT(
      error_of([&] { transform_point_cloud(path("cloud.xyz"), path("o.xyz"), kIdentity, text); }),
      HasSubstr("the file is PLY (by its first bytes), not text as asked for"));
  put(path("c.txt"),
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
      "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_EQ(detect_point_cloud_format(path("c.txt")), PointCloudFormat::kPcdAscii);
  EXPECT_FALSE(fs::exists(path("o.xyz")));
}

// ---------------------------------------------------------------------------------------------
// PLY element counts (item 4)

TEST_F(PointCloudTest, PlyDataBeyondTheDeclaredElementsIsAnError) {
  // Binary: 5 vertices written, 4 declared.
  std::string b = binary_ply(false, 5, 0);
  b.replace(b.find("element vertex 5"), 16, "element vertex 4");
  put(path("under.ply"), b);
  const std::size_t data = b.find("end_header\n") + 11;
  const std::string offset = std::to_string(data + 4 * 15);
  EXPECT_THAT(
      error_of([&] { transform_point_cloud(path("under.ply"), path("o.ply"), kIdentity); }),
      HasSubstr(path("under.ply") + ": data after the last declared record, at byte offset " +
                offset + " (the header declares 4 vertices"));
  EXPECT_THAT(error_of([&] { read_point_cloud_xyz(path("under.ply")); }),
              HasSubstr("byte offset " + offset));
  // Binary with faces: one byte of garbage after the last face.
  put(path("faces.ply"), binary_ply(false, 6, 2) + "!");
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("faces.ply"), path("o.ply"), kIdentity); }),
              HasSubstr("data after the last declared record"));
  // Ascii: a fourth vertex line after 3 declared.
  put(path("under_a.ply"),
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n4 5 6\n7 8 9\n10 11 12\n\n");
  EXPECT_THAT(
      error_of([&] { transform_point_cloud(path("under_a.ply"), path("o.ply"), kIdentity); }),
      HasSubstr(path("under_a.ply") + ":11: data after the last declared record (the "
                                      "header declares 3 vertices"));
  // Ascii with a face element: a vertex line where a face is expected is not a face.
  put(path("under_f.ply"),
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "1 2 3\n4 5 6\n7.5 8 9\n3 0 1 0\n");
  EXPECT_THAT(
      error_of([&] { transform_point_cloud(path("under_f.ply"), path("o.ply"), kIdentity); }),
      HasSubstr(":12: element face 0: list length of \"vertex_indices\" is not a count"));
  // A corrupt list length of 2^32 - 1 items: an error naming the element, not 16 GB allocated.
  std::string big =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uint int vertex_indices\nend_header\n";
  for (int k = 0; k < 3; ++k) put_bytes<float>(big, 1.0f, false);
  put_bytes<std::uint32_t>(big, 0xFFFFFFFFu, false);
  big += "abcd";
  put(path("biglist.ply"), big);
  EXPECT_THAT(
      error_of([&] { transform_point_cloud(path("biglist.ply"), path("o.ply"), kIdentity); }),
      HasSubstr(path("biglist.ply") + ": truncated: element face 0 of 1"));
  // The faces themselves are checked and copied when correct.
  put(path("ok_f.ply"),
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "1 2 3\n4 5 6\n3 0 1 0\n");
  EXPECT_EQ(transform_point_cloud(path("ok_f.ply"), path("o.ply"), kIdentity).points, 2);
  EXPECT_THAT(slurp(path("o.ply")), ::testing::EndsWith("1 2 3\n4 5 6\n3 0 1 0\n"));
  fs::remove(path("o.ply"));
  EXPECT_EQ(num_entries(), 6u);  // the inputs only
}

// ---------------------------------------------------------------------------------------------
// Non-finite values (item 5) and huge ones (item 6)

TEST_F(PointCloudTest, NonFiniteValuesNameFileRecordAndValue) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  const std::size_t data = s.size();
  for (int i = 0; i < 3; ++i) {
    put_bytes<double>(s, 1.0, false);
    put_bytes<double>(s, i == 2 ? std::numeric_limits<double>::infinity() : 2.0, false);
    put_bytes<double>(s, 3.0, false);
  }
  put(path("inf.ply"), s);
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("inf.ply"), path("o.ply"), kIdentity); }),
              HasSubstr(path("inf.ply") + ": vertex 2 (byte offset " + std::to_string(data + 48) +
                        "): property \"y\" is inf, not a finite number"));
  put(path("nan_a.ply"),
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n1 2 3\n1 2 nan\n");
  EXPECT_THAT(error_of([&] { read_point_cloud_xyz(path("nan_a.ply")); }),
              HasSubstr(path("nan_a.ply") + ":9: vertex 1: property \"z\" is nan, not a finite"));
  // A finite point the map sends outside the range of a double: named with its record.
  put(path("far.xyz"), "1 2 3\n1e300 0 0\n");
  const auto blow_up = [](PointCloudChunk& c) { c.xyz *= 1e10; };
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("far.xyz"), path("o.xyz"), blow_up); }),
              HasSubstr(path("far.xyz") +
                        ":2: the transform maps the point outside the range of a double, to "
                        "(inf, 0, 0)"));
  EXPECT_FALSE(fs::exists(path("o.xyz")));
  EXPECT_FALSE(fs::exists(path("o.ply")));
}

TEST_F(PointCloudTest, HugeCoordinatesAreWrittenInFullAndReadBackExactly) {
  // 1e200-sized values, and values needing all 17 significant digits, through every writer.
  put(path("huge.xyz"),
      "x y z nx ny nz\n1e200 -1.2345678901234567e200 5e-324 0 0 1\n"
      "-1.7976931348623157e308 1.7976931348623157e308 0.1 0.6 0.8 0\n");
  const Eigen::Matrix3Xd in = read_point_cloud_xyz(path("huge.xyz"));
  const auto third = [](PointCloudChunk& c) { c.xyz /= 3.0; };  // inexact: full digits needed
  const Eigen::Matrix3Xd expected = in / 3.0;
  for (const PointCloudFormat f :
       {PointCloudFormat::kText, PointCloudFormat::kCsv, PointCloudFormat::kPlyAscii,
        PointCloudFormat::kPlyBinaryLittleEndian, PointCloudFormat::kPlyBinaryBigEndian,
        PointCloudFormat::kPcdAscii, PointCloudFormat::kPcdBinary}) {
    PointCloudOptions o;
    o.output_format = f;
    const std::string out = path(std::string("huge_") + point_cloud_format_name(f));
    transform_point_cloud(path("huge.xyz"), out, third, o);
    EXPECT_EQ(read_point_cloud_xyz(out), expected) << point_cloud_format_name(f);
    EXPECT_EQ(detect_point_cloud_format(out),
              f == PointCloudFormat::kCsv ? PointCloudFormat::kText : f);
  }
}

// ---------------------------------------------------------------------------------------------
// Normals (item 3)

// A text cloud with normals: x y z nx ny nz label.
std::string normal_cloud(const Eigen::Matrix3Xd& p, const Eigen::Matrix3Xd& n) {
  std::string s = "x y z nx ny nz label\n";
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    for (int k = 0; k < 3; ++k) s += std::to_string(p(k, i)) + " ";
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %d\n", n(0, i), n(1, i), n(2, i),
                  static_cast<int>(7 * i));
    s += buf;
  }
  return s;
}

// Reads back "x y z nx ny nz label" text: the normals.
Eigen::Matrix3Xd read_normals(const std::string& text, std::vector<std::string>* labels) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    double x, y, z, a, b, c;
    std::string label;
    ls >> x >> y >> z >> a >> b >> c;
    ls >> label;  // absent in 6-column files
    v.insert(v.end(), {a, b, c});
    if (labels) labels->push_back(label);
  }
  return Eigen::Map<const Eigen::Matrix3Xd>(v.data(), 3, static_cast<Eigen::Index>(v.size() / 3));
}

Eigen::Matrix3Xd random_unit(std::mt19937_64& rng, Eigen::Index n) {
  Eigen::Matrix3Xd u = testing::random_points(rng, n, 1.0);
  u.colwise().normalize();
  return u;
}

TEST_F(PointCloudTest, NormalsAreRotatedBySimilarityInEveryFormat) {
  std::mt19937_64 rng(13);
  const Eigen::Index n = 200;
  const Eigen::Matrix3Xd p = testing::random_points(rng, n, 50.0);
  const Eigen::Matrix3Xd nrm = random_unit(rng, n);
  put(path("n.xyz"), normal_cloud(p, nrm));
  const Eigen::Matrix3d r = testing::random_rotation(rng);
  const double s = 3.7;
  const Eigen::Vector3d t(1000.0, -20.0, 5.0);
  const auto map = [&](PointCloudChunk& c) { apply_affine(s * r, t, c); };
  // text -> PLY (double normals) -> PCD binary -> PCD ascii -> text: the normals are R n at each
  // step, the labels are kept.
  PointCloudOptions o;
  o.output_format = PointCloudFormat::kPlyBinaryBigEndian;
  EXPECT_EQ(transform_point_cloud(path("n.xyz"), path("n.ply"), map, o).normals, "nx ny nz");
  o.output_format = PointCloudFormat::kPcdBinary;
  transform_point_cloud(path("n.ply"), path("n.pcd"), kIdentity, o);
  o.output_format = PointCloudFormat::kPcdAscii;
  transform_point_cloud(path("n.pcd"), path("n2.pcd"), kIdentity, o);
  o.output_format = PointCloudFormat::kText;
  transform_point_cloud(path("n2.pcd"), path("n_out.xyz"), kIdentity, o);
  const std::string text = slurp(path("n_out.xyz"));
  EXPECT_THAT(text, ::testing::StartsWith("x y z nx ny nz label\n"));
  std::vector<std::string> labels;
  const Eigen::Matrix3Xd got = read_normals(text, &labels);
  ASSERT_EQ(got.cols(), n);
  EXPECT_LT(testing::max_abs_diff(got, r * nrm), 1e-12);
  EXPECT_EQ(labels[17], "119");
  EXPECT_LT(testing::max_abs_diff(
                read_point_cloud_xyz(path("n_out.xyz")),
                Eigen::Matrix3Xd((s * r * read_point_cloud_xyz(path("n.xyz"))).colwise() + t)),
            1e-9);
  // And in one step, text -> text.
  transform_point_cloud(path("n.xyz"), path("n1.xyz"), map);
  EXPECT_LT(testing::max_abs_diff(read_normals(slurp(path("n1.xyz")), nullptr), r * nrm), 1e-12);
}

TEST_F(PointCloudTest, AffineNormalsStayPerpendicularToTheMappedSurface) {
  // A plane through the origin with normal n, tangents t1, t2; the shear maps the tangents to
  // A t1, A t2, and the mapped normal must be perpendicular to both (and of unit length).
  std::mt19937_64 rng(7);
  Eigen::Matrix3d a;
  a << 1.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.3, 0.0, 2.0;  // shear and anisotropic scale
  const Eigen::Index n = 100;
  const Eigen::Matrix3Xd nrm = random_unit(rng, n);
  put(path("a.xyz"), normal_cloud(testing::random_points(rng, n, 10.0), nrm));
  transform_point_cloud(path("a.xyz"), path("a_out.xyz"),
                        [&](PointCloudChunk& c) { apply_affine(a, Eigen::Vector3d::Zero(), c); });
  const Eigen::Matrix3Xd got = read_normals(slurp(path("a_out.xyz")), nullptr);
  ASSERT_EQ(got.cols(), n);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d ni = nrm.col(i);
    const Eigen::Vector3d t1 = ni.unitOrthogonal(), t2 = ni.cross(t1);
    worst = std::max({worst, std::abs(got.col(i).dot((a * t1).normalized())),
                      std::abs(got.col(i).dot((a * t2).normalized())),
                      std::abs(got.col(i).norm() - 1.0)});
    EXPECT_GT(got.col(i).dot(a * ni), 0.0);  // the same side of the surface
  }
  EXPECT_LT(worst, 1e-12);
  // The plain rotation R n would not be perpendicular: the test can fail.
  const Eigen::Vector3d n0 = nrm.col(0), t0 = n0.unitOrthogonal();
  EXPECT_GT(std::abs((a * n0).normalized().dot((a * t0).normalized())), 1e-3);
}

TEST_F(PointCloudTest, FloatNormalsAndOtherPropertiesOfPlyAndPcd) {
  // PLY float normals come back as floats (rounded R n); red and label byte for byte.
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty uchar red\nend_header\n";
  for (int i = 0; i < 2; ++i) {
    for (const float v : {1.0f * i, 2.0f, 3.0f, 1.0f, 0.0f, 0.0f}) put_bytes<float>(s, v, false);
    put_bytes<std::uint8_t>(s, static_cast<std::uint8_t>(200 + i), false);
  }
  put(path("f.ply"), s);
  Eigen::Matrix3d rz;  // 90 degrees about z: (1, 0, 0) -> (0, 1, 0)
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  PointCloudOptions o;
  o.output_format = PointCloudFormat::kPcdAscii;
  transform_point_cloud(
      path("f.ply"), path("f.pcd"),
      [&](PointCloudChunk& c) { apply_affine(rz, Eigen::Vector3d::Zero(), c); }, o);
  EXPECT_EQ(slurp(path("f.pcd")),
            "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            "FIELDS x y z nx ny nz red\nSIZE 8 8 8 4 4 4 1\nTYPE F F F F F F U\n"
            "COUNT 1 1 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n"
            "DATA ascii\n-2 0 3 0 1 0 200\n-2 1 3 0 1 0 201\n");
}

TEST_F(PointCloudTest, NormalsKeepTheirLengthAndAnIdentityKeepsThemExactly) {
  // Float normals that are not exactly unit (as any float normal): an identity map gives back
  // their bytes; a rotation keeps the length of a non-unit (here 2) normal.
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nend_header\n";
  const std::size_t data = s.size();
  for (const float v :
       {1.0f, 2.0f, 3.0f, 0.1f, 0.2f, 0.97467943f, 4.0f, 5.0f, 6.0f, 0.0f, 0.0f, 0.0f}) {
    put_bytes<float>(s, v, false);
  }
  put(path("n.ply"), s);
  transform_point_cloud(path("n.ply"), path("id.ply"), [](PointCloudChunk& c) {
    apply_affine(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), c);
  });
  const std::string out = slurp(path("id.ply"));
  const std::size_t d = out.find("end_header\n") + 11;
  EXPECT_EQ(out.substr(d + 24, 12), s.substr(data + 12, 12));     // first normal, byte for byte
  EXPECT_EQ(out.substr(d + 36 + 24, 12), std::string(12, '\0'));  // zero stays zero
  put(path("two.xyz"), "x y z nx ny nz\n0 0 0 0 0 2\n");
  std::mt19937_64 rng(5);
  const Eigen::Matrix3d r = testing::random_rotation(rng);
  transform_point_cloud(path("two.xyz"), path("two_out.xyz"), [&](PointCloudChunk& c) {
    apply_affine(0.5 * r, Eigen::Vector3d::Zero(), c);
  });
  EXPECT_LT(testing::max_abs_diff(read_normals(slurp(path("two_out.xyz")), nullptr),
                                  Eigen::Vector3d(2.0 * r.col(2))),
            1e-15);
}

// A transform file for the frame tests: similarity s R in the fit frame.
TransformFile frame_transform(const std::string& fit, const Eigen::Matrix3d& r, double s) {
  TransformFile tf;
  tf.type = TransformType::kSimilarity;
  tf.similarity.scale = s;
  tf.similarity.rotation = r;
  tf.similarity.translation = Eigen::Vector3d(10.0, -5.0, 2.0);
  tf.source_frame = "local";
  tf.target_frame = fit;
  return tf;
}

TEST(PointCloudMap, NormalsThroughFrameChangesFollowTheJacobian) {
  std::mt19937_64 rng(42);
  const Eigen::Matrix3d r = testing::random_rotation(rng);
  const double s = 1.5;
  const std::string enu = "enu:47.3,9.4,420";  // far from utm:32N's central meridian (9 deg E)
  PointCloudChunk c;
  c.xyz = testing::random_points(rng, 50, 300.0);
  c.normals = random_unit(rng, 50);
  const PointCloudChunk in = c;

  // One frame: R n for a similarity (to the last bit for the identity), A^-T n for an affine.
  {
    PointCloudChunk e = in;
    CloudMap(frame_transform("local", r, s), parse_frame("local"))(e);
    EXPECT_LT(testing::max_abs_diff(e.normals, r * in.normals), 1e-15);
    EXPECT_LT(testing::max_abs_diff(e.xyz, Eigen::Matrix3Xd((s * r * in.xyz).colwise() +
                                                            Eigen::Vector3d(10.0, -5.0, 2.0))),
              1e-12);
    PointCloudChunk same = in;
    TransformFile identity = frame_transform("local", Eigen::Matrix3d::Identity(), 1.0);
    identity.similarity.translation.setZero();
    CloudMap(identity, parse_frame("local"))(same);
    EXPECT_EQ(same.normals, in.normals);
    TransformFile affine;
    affine.type = TransformType::kAffine;
    Eigen::Matrix3d a;
    a << 2.0, 0.7, 0.0, 0.0, 1.0, -0.4, 0.1, 0.0, 0.5;
    affine.affine = AffineTransform(a, Eigen::Vector3d::Zero());
    PointCloudChunk sheared = in;
    CloudMap(affine, parse_frame("local"))(sheared);
    for (Eigen::Index i = 0; i < in.normals.cols(); ++i) {
      const Eigen::Vector3d t = Eigen::Vector3d(in.normals.col(i)).unitOrthogonal();
      EXPECT_LT(std::abs(sheared.normals.col(i).dot((a * t).normalized())), 1e-12);
      EXPECT_NEAR(sheared.normals.col(i).norm(), 1.0, 1e-15);
    }
  }
  // ENU -> ECEF: a rigid frame change, normals rotated by R_enu^T (s R) exactly.
  {
    PointCloudChunk e = in;
    CloudMap(frame_transform(enu, r, s), parse_frame("ecef"))(e);
    const Eigen::Matrix3d to_ecef = LocalTangentFrame(parse_frame(enu)).rotation().transpose();
    EXPECT_LT(testing::max_abs_diff(e.normals, to_ecef * r * in.normals), 1e-12);
  }
  // ENU -> UTM 32N: J^-T per point. Check against the point map itself: the image of every
  // tangent direction (central differences of the mapped points, 1 m steps) is perpendicular to
  // the mapped normal.
  const TransformFile tf = frame_transform(enu, r, s);
  const CloudMap utm(tf, parse_frame("utm:32N"));
  PointCloudChunk u = in;
  utm(u);
  const auto map_point = [&](const Eigen::Vector3d& p) {
    PointCloudChunk one;
    one.xyz = p;
    one.normals.resize(3, 0);
    utm(one);
    return Eigen::Vector3d(one.xyz.col(0));
  };
  double worst = 0.0;
  for (Eigen::Index i = 0; i < in.xyz.cols(); ++i) {
    const Eigen::Vector3d p = in.xyz.col(i), ni = in.normals.col(i);
    EXPECT_EQ(u.xyz.col(i), map_point(p));
    const Eigen::Vector3d t1 = ni.unitOrthogonal(), t2 = ni.cross(t1);
    for (const Eigen::Vector3d& t : {t1, t2}) {
      const Eigen::Vector3d image = (map_point(p + t) - map_point(p - t)) / 2.0;
      worst = std::max(worst, std::abs(u.normals.col(i).dot(image.normalized())));
    }
    EXPECT_NEAR(u.normals.col(i).norm(), 1.0, 1e-15);
  }
  EXPECT_LT(worst, 1e-8);
  // The grid convergence: a vertical wall facing true north, at the ENU origin, faces grid
  // bearing -gamma in UTM: (E, N) = (-sin g, cos g).
  TransformFile id = frame_transform(enu, Eigen::Matrix3d::Identity(), 1.0);
  id.similarity.translation.setZero();
  PointCloudChunk wall;
  wall.xyz = Eigen::Vector3d::Zero();
  wall.normals = Eigen::Vector3d(0.0, 1.0, 0.0);
  CloudMap(id, parse_frame("utm:32N"))(wall);
  const double g = grid_scale(parse_frame("utm:32N"), 47.3, 9.4).convergence_deg * M_PI / 180.0;
  EXPECT_GT(std::abs(g), 0.004);  // about 0.3 degrees here: the check can fail
  EXPECT_NEAR(wall.normals(0, 0), -std::sin(g), 1e-9);
  EXPECT_NEAR(wall.normals(1, 0), std::cos(g), 1e-9);
  EXPECT_NEAR(wall.normals(2, 0), 0.0, 1e-12);
  // Normals in geodetic coordinates: refused.
  PointCloudChunk geo = in;
  EXPECT_THAT(error_of([&] { CloudMap(tf, parse_frame("geodetic"))(geo); }),
              HasSubstr("normals, which cannot be expressed in geodetic coordinates"));
}

TEST(PointCloudMap, PointsMatchApplyTransformInEveryOutputFrame) {
  // The cloud path and the coordinate path (apply_transform) map points the same way.
  std::mt19937_64 rng(3);
  const TransformFile tf =
      frame_transform("enu:47.3,9.4,420", testing::random_rotation(rng), 1.0 + 1e-5);
  const Eigen::Matrix3Xd p = testing::random_points(rng, 40, 500.0);
  for (const char* out : {"enu:47.3,9.4,420", "ecef", "geodetic", "utm:32N", "utm:33N"}) {
    PointCloudChunk c;
    c.xyz = p;
    c.normals.resize(3, 0);
    CloudMap(tf, parse_frame(out))(c);
    const Eigen::Matrix3Xd expected = apply_transform(tf, parse_frame(out), p);
    const double tolerance = std::string(out) == "geodetic" ? 1e-12 : 1e-8;  // deg : m
    EXPECT_LT(testing::max_abs_diff(c.xyz, expected), tolerance) << out;
  }
}

TEST_F(PointCloudTest, APointTheFrameChangeCannotMapIsNamedWithItsLine) {
  put(path("far.xyz"), "# one point\n1 2 3\n");
  const CloudMap map(frame_transform("enu:47.3,9.4,420", Eigen::Matrix3d::Identity(), 1.0),
                     parse_frame("utm:40N"));  // 30 zones away
  EXPECT_THAT(error_of([&] {
                transform_point_cloud(path("far.xyz"), path("o.xyz"),
                                      [&](PointCloudChunk& c) { map(c); });
              }),
              HasSubstr(path("far.xyz") + ":2: "));
  EXPECT_FALSE(fs::exists(path("o.xyz")));
}

// ---------------------------------------------------------------------------------------------
// PCD (item 8)

std::string pcd_header(const std::string& data, int points, const std::string& extra = "") {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
         "FIELDS x y z normal_x normal_y normal_z rgb label\nSIZE 4 4 4 4 4 4 4 8\n"
         "TYPE F F F F F F F U\nCOUNT 1 1 1 1 1 1 1 1\n" +
         extra + "WIDTH " + std::to_string(points) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(points) + "\nDATA " +
         data + "\n";
}

TEST_F(PointCloudTest, PcdIsStreamedAsciiAndBinaryAndKeepsNoReturnPoints) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  put(path("a.pcd"), pcd_header("ascii", 3) +
                         "1 2 3 1 0 0 4.2108e+06 18446744073709551615\n"
                         "nan nan nan nan nan nan 4.2108e+06 7\n"
                         "4 5 6 0 0 1 1.5 9007199254740993\n");
  Eigen::Matrix3d rz;
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const auto map = [&](PointCloudChunk& c) {
    EXPECT_EQ(c.xyz.cols(), 2);  // the no-return point is not handed to the map
    apply_affine(rz, Eigen::Vector3d(0, 0, 10), c);
  };
  const PointCloudResult r = transform_point_cloud(path("a.pcd"), path("b.pcd"), map);
  // (a computed inverse may carry -0 entries: the sign of a zero is not part of the check)
  const auto no_negative_zero = [](std::string text) {
    for (std::size_t at; (at = text.find(" -0 ")) != std::string::npos;) text.replace(at, 4, " 0 ");
    return text;
  };
  EXPECT_EQ(r.points, 3);
  EXPECT_EQ(r.no_return, 1);
  EXPECT_EQ(r.normals, "normal_x normal_y normal_z");
  EXPECT_EQ(no_negative_zero(slurp(path("b.pcd"))),
            "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            "FIELDS x y z normal_x normal_y normal_z rgb label\nSIZE 8 8 8 4 4 4 4 8\n"
            "TYPE F F F F F F F U\nCOUNT 1 1 1 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\n"
            "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
            "-2 1 13 0 1 0 4.2108e+06 18446744073709551615\n"
            "nan nan nan nan nan nan 4.2108e+06 7\n"
            "-5 4 16 0 0 1 1.5 9007199254740993\n");
  // ascii -> binary -> ascii: the same records (64-bit integers exact, the NaN point kept; the
  // float rgb in float's shortest form).
  PointCloudOptions o;
  o.output_format = PointCloudFormat::kPcdBinary;
  transform_point_cloud(path("b.pcd"), path("c.pcd"), kIdentity, o);
  EXPECT_THAT(slurp(path("c.pcd")), HasSubstr("\nDATA binary\n"));
  EXPECT_EQ(slurp(path("c.pcd")).size(),
            slurp(path("c.pcd")).find("DATA binary\n") + 12 + 3 * (3 * 8 + 4 * 4 + 8));
  o.output_format = PointCloudFormat::kPcdAscii;
  transform_point_cloud(path("c.pcd"), path("d.pcd"), kIdentity, o);
  std::string b = slurp(path("b.pcd"));
  for (std::size_t at; (at = b.find("4.2108e+06")) != std::string::npos;)
    b.replace(at, 10, "4210800");
  EXPECT_EQ(slurp(path("d.pcd")), b);
  const Eigen::Matrix3Xd xyz = read_point_cloud_xyz(path("c.pcd"));
  ASSERT_EQ(xyz.cols(), 2);  // the reader leaves no-return points out
  EXPECT_EQ(xyz.col(1), Eigen::Vector3d(-5, 4, 16));
  // To PLY or text, a no-return point is an error naming it, never dropped.
  o.output_format = PointCloudFormat::kCsv;
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("a.pcd"), path("e.csv"), kIdentity, o); }),
              HasSubstr(path("a.pcd") + ":13: point 1: a NaN \"no return\" point"));
  o.output_format = PointCloudFormat::kText;
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("c.pcd"), path("e.xyz"), kIdentity, o); }),
              HasSubstr(path("c.pcd") + ": point 1 (byte offset "));
  // PLY cannot hold the 64-bit label.
  put(path("ok.pcd"), pcd_header("ascii", 1) + "1 2 3 1 0 0 1 5\n");
  o.output_format = PointCloudFormat::kPlyBinaryLittleEndian;
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("ok.pcd"), path("e.ply"), kIdentity, o); }),
              HasSubstr("field \"label\" has a 64-bit integer type, which PLY cannot hold"));
  EXPECT_FALSE(fs::exists(path("e.ply")));
  EXPECT_FALSE(fs::exists(path("e.xyz")));
  EXPECT_FALSE(fs::exists(path("e.csv")));
  // A point with only some coordinates NaN is not a no-return point: an error.
  put(path("part.pcd"), pcd_header("ascii", 1) + "1 nan 3 1 0 0 1 5\n");
  EXPECT_THAT(error_of([&] { read_point_cloud_xyz(path("part.pcd")); }),
              HasSubstr(":12: point 0: field \"y\" is nan, not a finite number"));
  (void)nan;
}

TEST_F(PointCloudTest, PcdHeaderAndDataErrors) {
  const std::string xyz = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
  const struct {
    const char* name;
    std::string text;
    std::string message;
  } cases[] = {
      {"wh.pcd", xyz + "COUNT 1 1 1\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n1 2 3\n",
       ": bad PCD header: WIDTH 2 x HEIGHT 2 is not POINTS 3"},
      {"count.pcd", xyz + "COUNT 1 1 3\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3 4 5\n",
       ": PCD field \"z\" has COUNT 3; only COUNT 1 is supported"},
      {"comp.pcd", xyz + "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary_compressed\n",
       ":10: PCD DATA binary_compressed is not supported"},
      {"view.pcd",
       xyz + "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 1 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n"
             "1 2 3\n",
       ":9: VIEWPOINT is not the identity"},
      {"type.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nPOINTS 1\n"
       "DATA ascii\n1 2 3\n",
       ": PCD field \"z\": TYPE F SIZE 2 is not supported"},
      {"over.pcd", xyz + "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n4 5 6\n",
       ":12: data after the last declared record (the header declares POINTS 1"},
      {"short.pcd", xyz + "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n",
       ": truncated: point 1 of 2 (end of file after line 11)"},
      {"half.pcd", xyz + "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\nnan 2 3\n",
       ":11: point 0: field \"x\" is nan, not a finite number"},
      {"bin.pcd",
       xyz + "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n" + std::string(20, '\0'),
       ": truncated: point 1 of 2 (byte offset "},
      {"bin2.pcd",
       xyz + "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n" + std::string(13, '\0'),
       ": data after the last declared record, at byte offset "},
  };
  for (const auto& c : cases) {
    put(path(c.name), c.text);
    EXPECT_THAT(error_of([&] { transform_point_cloud(path(c.name), path("o.pcd"), kIdentity); }),
                HasSubstr(path(c.name) + c.message))
        << c.name;
    EXPECT_FALSE(fs::exists(path("o.pcd"))) << c.name;
  }
}

TEST_F(PointCloudTest, EveryFormatWritesEveryOther) {
  // A cloud with double normals and a uchar and a float attribute, through all 8 x 8 pairs:
  // coordinates and normals exact (identity map), attributes equal.
  std::string s =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
      "property double z\nproperty double nx\nproperty double ny\nproperty double nz\n"
      "property uchar red\nproperty float quality\nend_header\n"
      "0.1 2 3 0.6 0.8 0 255 0.25\n-4 5.5 1e10 0 0 1 0 -1.5\n7 8 9 1 0 0 17 3\n";
  put(path("src.ply"), s);
  const std::vector<PointCloudFormat> formats = {PointCloudFormat::kText,
                                                 PointCloudFormat::kCsv,
                                                 PointCloudFormat::kPlyAscii,
                                                 PointCloudFormat::kPlyBinaryLittleEndian,
                                                 PointCloudFormat::kPlyBinaryBigEndian,
                                                 PointCloudFormat::kPcdAscii,
                                                 PointCloudFormat::kPcdBinary};
  const Eigen::Matrix3Xd xyz = read_point_cloud_xyz(path("src.ply"));
  for (const PointCloudFormat a : formats) {
    PointCloudOptions o;
    o.output_format = a;
    const std::string pa = path(std::string("a_") + point_cloud_format_name(a));
    transform_point_cloud(path("src.ply"), pa, kIdentity, o);
    for (const PointCloudFormat b : formats) {
      o.output_format = b;
      const std::string pb = path(std::string("b_") + point_cloud_format_name(b));
      const PointCloudResult r = transform_point_cloud(pa, pb, kIdentity, o);
      EXPECT_EQ(r.points, 3);
      EXPECT_EQ(r.normals, "nx ny nz")
          << point_cloud_format_name(a) << " -> " << point_cloud_format_name(b);
      EXPECT_EQ(read_point_cloud_xyz(pb), xyz);
      // Back to ascii PLY: the same text as the source's records (attributes included).
      o.output_format = PointCloudFormat::kText;
      transform_point_cloud(pb, path("back.xyz"), kIdentity, o);
      std::string back = slurp(path("back.xyz"));
      std::replace(back.begin(), back.end(), ',', ' ');  // text keeps a csv input's commas
      EXPECT_EQ(back,
                "x y z nx ny nz red quality\n0.1 2 3 0.6 0.8 0 255 0.25\n"
                "-4 5.5 1e+10 0 0 1 0 -1.5\n7 8 9 1 0 0 17 3\n")
          << point_cloud_format_name(a) << " -> " << point_cloud_format_name(b);
      fs::remove(path("back.xyz"));
      fs::remove(pb);
    }
  }
}

TEST(PointCloudReference, ReadsPclPcdFiles) {
  const std::string bun0 = std::string(GEORIENT_REFERENCE_DATA_DIR) + "/pcl/bun0.pcd";
  const std::string bun4 = std::string(GEORIENT_REFERENCE_DATA_DIR) + "/pcl/bun4.pcd";
  if (!fs::exists(bun0) || !fs::exists(bun4)) GTEST_SKIP() << "reference data absent";
  const Eigen::Matrix3Xd a = read_point_cloud_xyz(bun0);
  ASSERT_EQ(a.cols(), 397);  // POINTS 397 (v0.7, 7 fields)
  EXPECT_EQ(a.col(0), Eigen::Vector3d(0.0054215998, 0.11349, 0.040748999));  // first data line
  const Eigen::Matrix3Xd b = read_point_cloud_xyz(bun4);
  ASSERT_EQ(b.cols(), 361);                                           // POINTS 361 (v.5)
  EXPECT_EQ(b.col(1), Eigen::Vector3d(0.051684, 0.12201, 0.066413));  // second data line
}

TEST(PointCloudReference, ReadsStanfordXyzWithNormals) {
  const std::string bunny = std::string(GEORIENT_REFERENCE_DATA_DIR) + "/stanford/bunny.xyz";
  if (!fs::exists(bunny)) GTEST_SKIP() << "reference data absent";
  const Eigen::Matrix3Xd a = read_point_cloud_xyz(bunny);
  ASSERT_EQ(a.cols(), 34835);  // as listed in shared/data/README.md
  EXPECT_EQ(a.col(0), Eigen::Vector3d(0.006242, 0.039472, 0.033507));     // first line
  EXPECT_EQ(a.col(34834), Eigen::Vector3d(-0.05504, 0.05731, 0.016991));  // last line
}

// An integer field of an ascii PLY becomes binary through text.hpp's parse_number: integral
// floats ("3.0", "1e2") are values, a token with two signs is not (it was once read as 3).
TEST_F(PointCloudTest, AsciiIntegerFieldsToBinaryTakeOneSign) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar red\nend_header\n";
  PointCloudOptions o;
  o.output_format = PointCloudFormat::kPlyBinaryLittleEndian;
  put(path("ok.ply"), head + "1 2 3 +7\n4 5 6 1e2\n");
  transform_point_cloud(path("ok.ply"), path("ok_bin.ply"), kIdentity, o);
  const std::string out = slurp(path("ok_bin.ply"));
  const std::size_t data = out.find("end_header\n") + 11;
  ASSERT_EQ(out.size(), data + 2 * 25);  // x y z as doubles, red as one byte
  EXPECT_EQ(static_cast<unsigned char>(out[data + 24]), 7);
  EXPECT_EQ(static_cast<unsigned char>(out[data + 49]), 100);
  put(path("signs.ply"), head + "1 2 3 7\n4 5 6 ++3\n");
  EXPECT_THAT(
      [&] { transform_point_cloud(path("signs.ply"), path("signs_bin.ply"), kIdentity, o); },
      ::testing::ThrowsMessage<Error>(
          HasSubstr(":10: vertex 1: property \"red\" (\"++3\"): not a value of its type")));
  EXPECT_FALSE(fs::exists(path("signs_bin.ply")));
}

TEST_F(PointCloudTest, LasStreamsInChunksAndAnIdentityGivesBackTheSameFile) {
  // Text -> LAS (format 0 of LAS 1.4, the label as a double extra byte field), in chunks of 2.
  put(path("in.xyz"),
      "x y z label\n5000.12345 5200.5 400.25 7\n1 2 3 8\n-4 5.5 6 9\n"
      "7 8 9 10\n10 11 12.0001 11\n");
  PointCloudOptions o;
  o.chunk_size = 2;
  o.output_format = PointCloudFormat::kLas;
  const PointCloudResult r = transform_point_cloud(path("in.xyz"), path("a.las"), kShift, o);
  EXPECT_EQ(r.points, 5);
  EXPECT_EQ(detect_point_cloud_format(path("a.las")), PointCloudFormat::kLas);
  const Eigen::Matrix3Xd a = read_point_cloud_xyz(path("a.las"));
  const Eigen::Matrix3Xd t = read_point_cloud_xyz(path("in.xyz"));
  ASSERT_EQ(a.cols(), 5);
  for (Eigen::Index i = 0; i < 5; ++i) {
    EXPECT_LE((a.col(i) - t.col(i) - Eigen::Vector3d(1, 2, 3)).cwiseAbs().maxCoeff(), 0.5e-4) << i;
  }
  // LAS -> LAS, the identity, chunks of 3: byte for byte the same file (header, VLRs, records).
  o.chunk_size = 3;
  o.output_format = PointCloudFormat::kAuto;
  transform_point_cloud(path("a.las"), path("b.las"), kIdentity, o);
  EXPECT_EQ(slurp(path("a.las")), slurp(path("b.las")));
  // LAS -> text: the label carried as the extra byte field.
  PointCloudOptions to_text;
  to_text.output_format = PointCloudFormat::kText;
  transform_point_cloud(path("a.las"), path("c.xyz"), kIdentity, to_text);
  EXPECT_THAT(slurp(path("c.xyz")), HasSubstr("x y z intensity return_bits classification "
                                              "scan_angle_rank user_data point_source_id label\n"));
  EXPECT_THAT(slurp(path("c.xyz")), HasSubstr(" 5202.5 403.25 0 0 0 0 0 0 7\n"));
  // A map that moves the points out of the int32 range of the chosen offset: named, no output.
  const auto far = [](PointCloudChunk& c) {
    if (c.xyz.cols() > 0 && c.xyz(0, 0) != 5000.12345) c.xyz(0, c.xyz.cols() - 1) = 1e9;
  };
  o.chunk_size = 2;
  o.output_format = PointCloudFormat::kLas;
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("in.xyz"), path("d.las"), far, o); }),
              HasSubstr(path("in.xyz") + ":5: the mapped x 1e+09 is outside what LAS holds at "
                                         "scale 0.0001 and offset 2501"));
  EXPECT_FALSE(fs::exists(path("d.las")));
}

TEST_F(PointCloudTest, LasCarriesNormalsAsExtraBytesAndMapsThem) {
  Eigen::Matrix3d rz;  // 90 degrees about z, exactly
  rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const auto rotate = [&](PointCloudChunk& c) { apply_affine(rz, Eigen::Vector3d::Zero(), c); };
  put(path("n.xyz"), "x y z nx ny nz\n1 2 3 0.6 0.8 0\n");
  PointCloudOptions las;
  las.output_format = PointCloudFormat::kLas;
  EXPECT_EQ(transform_point_cloud(path("n.xyz"), path("n.las"), rotate, las).normals, "nx ny nz");
  // LAS -> LAS: the extra bytes nx ny nz are normals again, and mapped.
  EXPECT_EQ(transform_point_cloud(path("n.las"), path("n2.las"), rotate).normals, "nx ny nz");
  PointCloudOptions text;
  text.output_format = PointCloudFormat::kText;
  transform_point_cloud(path("n2.las"), path("n2.xyz"), kIdentity, text);
  const std::string out = slurp(path("n2.xyz"));
  ASSERT_NE(out.find('\n'), std::string::npos);
  EXPECT_EQ(out.substr(0, out.find('\n')),
            "x y z intensity return_bits classification scan_angle_rank user_data "
            "point_source_id nx ny nz");
  std::istringstream row(out.substr(out.find('\n') + 1));
  std::vector<double> v((std::istream_iterator<double>(row)), std::istream_iterator<double>());
  ASSERT_EQ(v.size(), 12u);
  EXPECT_NEAR(v[0], -1.0, 0.5e-4);  // (1, 2, 3) turned twice by 90 degrees
  EXPECT_NEAR(v[1], -2.0, 0.5e-4);
  EXPECT_NEAR(v[9], -0.6, 1e-15);
  EXPECT_NEAR(v[10], -0.8, 1e-15);
  EXPECT_EQ(v[11], 0.0);
}

// A LAS extra-bytes descriptor with a scale and an offset (options bits 3 and 4): other formats
// get raw * scale + offset, LAS keeps the raw bytes and the descriptor; a scaled normal is refused.
TEST_F(PointCloudTest, LasExtraBytesScaleAndOffsetGiveTheValue) {
  // Sets the scale and offset of the descriptor named `name` in a LAS file made by the writer.
  const auto scale_descriptor = [&](const std::string& file, const std::string& name) {
    std::string bytes = slurp(file);
    const std::size_t at = bytes.find(std::string(name) + '\0');
    ASSERT_NE(at, std::string::npos);
    const std::size_t d = at - 4;  // the name is at byte 4 of the 192-byte descriptor
    bytes[d + 3] = static_cast<char>(bytes[d + 3] | 24);
    const double scale = 0.5, offset = 10.0;
    std::memcpy(&bytes[d + 112], &scale, 8);  // LAS is little-endian, like this host
    std::memcpy(&bytes[d + 136], &offset, 8);
    put(file, bytes);
  };
  put(path("l.xyz"), "x y z label\n1 2 3 7\n4 5 6 -3\n");
  PointCloudOptions las;
  las.output_format = PointCloudFormat::kLas;
  transform_point_cloud(path("l.xyz"), path("l.las"), kIdentity, las);
  scale_descriptor(path("l.las"), "label");
  PointCloudOptions text;
  text.output_format = PointCloudFormat::kText;
  transform_point_cloud(path("l.las"), path("l.txt"), kIdentity, text);
  const std::string out = slurp(path("l.txt"));
  EXPECT_THAT(out, HasSubstr(" 0 0 0 0 0 0 13.5\n"));  // 7 * 0.5 + 10
  EXPECT_THAT(out, HasSubstr(" 0 0 0 0 0 0 8.5\n"));   // -3 * 0.5 + 10
  PointCloudOptions ply;
  ply.output_format = PointCloudFormat::kPlyBinaryLittleEndian;
  transform_point_cloud(path("l.las"), path("l.ply"), kIdentity, ply);
  EXPECT_THAT(slurp(path("l.ply")), HasSubstr("property double label\n"));
  transform_point_cloud(path("l.ply"), path("l2.txt"), kIdentity, text);
  EXPECT_THAT(slurp(path("l2.txt")), HasSubstr(" 13.5\n"));
  transform_point_cloud(path("l.las"), path("l2.las"), kIdentity);  // raw bytes + descriptor
  EXPECT_EQ(slurp(path("l.las")), slurp(path("l2.las")));
  put(path("n.xyz"), "x y z nx ny nz\n1 2 3 0.6 0.8 0\n");
  transform_point_cloud(path("n.xyz"), path("n.las"), kIdentity, las);
  scale_descriptor(path("n.las"), "ny");
  EXPECT_THAT(error_of([&] { transform_point_cloud(path("n.las"), path("n.txt"), kIdentity); }),
              HasSubstr(path("n.las") + ": normal field \"ny\" has a scale or offset in its LAS "
                                        "extra-bytes descriptor"));
  EXPECT_FALSE(fs::exists(path("n.txt")));
}

}  // namespace
}  // namespace georient
