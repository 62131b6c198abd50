// Tests of georient/point_cloud.hpp: round trips per format, preserved properties, byte order,
// truncation, and chunked streaming. Test files are generated in a temporary directory; the
// reference clouds in ../shared/data (beside the checkout) are read by path (tests skip when they
// are absent).
#include "georient/point_cloud.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "georient/error.hpp"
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

TEST_F(PointCloudTest, MapChangingThePointCountIsRejected) {
  put(path("a.xyz"), "1 2 3\n");
  const auto bad = [](PointCloudChunk& c) { c.xyz.resize(3, 0); };
  EXPECT_THROW(transform_point_cloud(path("a.xyz"), path("b.xyz"), bad), Error);
  EXPECT_EQ(num_entries(), 1u);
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

}  // namespace
}  // namespace georient
