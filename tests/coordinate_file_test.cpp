// Tests of georient/coordinate_file.hpp: every accepted format variant, and malformed inputs
// each checked for the exact "name:line: cause" of the message.
//
// DMS reference values are exact arithmetic: 47°22'14.5" = 47 + 22/60 + 14.5/3600 degrees.
#include "georient/coordinate_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "georient/error.hpp"

namespace georient {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

CoordinateFile read(const std::string& text, const Frame& frame = Frame::local(),
                    const std::string& name = "pts.csv") {
  std::istringstream in(text);
  return read_coordinates(in, name, frame);
}

// The message of the georient::Error that reading `text` throws ("" if none is thrown).
std::string read_error(const std::string& text, const Frame& frame = Frame::local()) {
  try {
    read(text, frame);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expect_coords(const CoordinateRecord& r, const std::string& id, double a, double b, double c,
                   int line) {
  EXPECT_EQ(r.id, id);
  EXPECT_EQ(r.coords, Eigen::Vector3d(a, b, c)) << r.coords.transpose();
  EXPECT_EQ(r.line, line);
}

TEST(CoordinateFileTest, WhitespaceCommaSemicolonTabAreDetected) {
  const std::string bodies[4][2] = {{"P1 1.5 2.5 3.5\nP2\t4  5 6\n", " "},
                                    {"P1,1.5,2.5,3.5\nP2, 4 ,5,6\n", ","},
                                    {"P1;1.5;2.5;3.5\nP2;4;5;6\n", ";"},
                                    {"P1\t1.5\t2.5\t3.5\nP2\t4\t5 \t6\n", "\t"}};
  for (const auto& b : bodies) {
    const CoordinateFile f = read(b[0]);
    EXPECT_EQ(f.delimiter, b[1][0]);
    ASSERT_EQ(f.records.size(), 2u);
    expect_coords(f.records[0], "P1", 1.5, 2.5, 3.5, 1);
    expect_coords(f.records[1], "P2", 4, 5, 6, 2);
    EXPECT_FALSE(f.has_header);
    EXPECT_EQ(f.sigma_layout, SigmaLayout::kNone);
    EXPECT_FALSE(f.records[0].covariance.has_value());
  }
}

TEST(CoordinateFileTest, CommentsBlankLinesCrlfAndBom) {
  const CoordinateFile f = read(
      "\xEF\xBB\xBF# control points, survey 2024\r\n"
      "\r\n"
      "   \t\n"
      "A,100.25,200.5,300.75 # trailing comment\r\n"
      "# another\n"
      "B,1,2,3\r\n");
  ASSERT_EQ(f.records.size(), 2u);
  expect_coords(f.records[0], "A", 100.25, 200.5, 300.75, 4);
  expect_coords(f.records[1], "B", 1, 2, 3, 6);
}

TEST(CoordinateFileTest, BomDirectlyBeforeData) {
  const CoordinateFile f = read("\xEF\xBB\xBFP1 1 2 3\n");
  ASSERT_EQ(f.records.size(), 1u);
  EXPECT_EQ(f.records[0].id, "P1");
}

TEST(CoordinateFileTest, QuotedFieldsWithDelimitersAndEscapes) {
  const CoordinateFile f = read(
      "\"pt, north #1\",1,2,3\n"
      "\"say \"\"hi\"\"\" , 4,5,6\n");
  ASSERT_EQ(f.records.size(), 2u);
  EXPECT_EQ(f.records[0].id, "pt, north #1");
  EXPECT_EQ(f.records[1].id, "say \"hi\"");
  const CoordinateFile w = read("\"Gipfel Süd\" 7 8 9\n");
  EXPECT_EQ(w.records[0].id, "Gipfel Süd");
  EXPECT_EQ(w.records[0].coords, Eigen::Vector3d(7, 8, 9));
}

CoordinateFile read_with(const std::string& text, const ReadOptions& o,
                         const Frame& frame = Frame::local()) {
  std::istringstream in(text);
  return read_coordinates(in, "pts.csv", frame, o);
}

std::string read_error_with(const std::string& text, const ReadOptions& o,
                            const Frame& frame = Frame::local()) {
  try {
    read_with(text, o, frame);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

ReadOptions columns(const std::string& spec) {
  ReadOptions o;
  o.columns = spec;
  return o;
}

// Sigmas come only from named columns: a header, or --columns with sigma names.
TEST(CoordinateFileTest, SigmaColumnsNamedByColumnsOption) {
  ReadOptions o;
  o.columns = "id,x,y,z,sigma";
  const CoordinateFile iso = read_with("P1 10 20 30 0.02\n", o);
  EXPECT_EQ(iso.sigma_layout, SigmaLayout::kIsotropic);
  ASSERT_TRUE(iso.records[0].covariance.has_value());
  EXPECT_EQ(*iso.records[0].covariance, Eigen::Matrix3d::Identity() * (0.02 * 0.02));

  o.columns = "id,x,y,z,sx,sy,sz";
  const CoordinateFile axis = read_with("P1 10 20 30 0.01 0.02 0.05\n", o);
  EXPECT_EQ(axis.sigma_layout, SigmaLayout::kPerAxis);
  EXPECT_EQ(*axis.records[0].covariance,
            Eigen::Vector3d(0.01 * 0.01, 0.02 * 0.02, 0.05 * 0.05).asDiagonal().toDenseMatrix());

  o.columns = "id,x,y,z,sx,sy,sz,rxy,rxz,ryz";
  const CoordinateFile full = read_with("P1 10 20 30 0.01 0.02 0.05 0.5 -0.25 0.1\n", o);
  EXPECT_EQ(full.sigma_layout, SigmaLayout::kFull);
  Eigen::Matrix3d want;
  want << 1e-4, 0.5 * 0.01 * 0.02, -0.25 * 0.01 * 0.05,  //
      0.5 * 0.01 * 0.02, 4e-4, 0.1 * 0.02 * 0.05,        //
      -0.25 * 0.01 * 0.05, 0.1 * 0.02 * 0.05, 25e-4;
  EXPECT_LT((*full.records[0].covariance - want).cwiseAbs().maxCoeff(), 1e-18);
}

TEST(CoordinateFileTest, HeaderInAnyOrderCaseInsensitive) {
  const CoordinateFile f = read(
      "Z;Name;X;Y\n"
      "3;P1;1;2\n",
      Frame::ecef());
  EXPECT_TRUE(f.has_header);
  expect_coords(f.records[0], "P1", 1, 2, 3, 2);

  const CoordinateFile utm = read(
      "northing,easting,pt,ellh,SN,se,su,ren,reu,rnu\n"
      "5246464.3,464976.4,A,420,0.02,0.01,0.05,0.5,0,0\n",
      Frame::utm(32, true));
  EXPECT_EQ(utm.sigma_layout, SigmaLayout::kFull);
  expect_coords(utm.records[0], "A", 464976.4, 5246464.3, 420, 2);
  const Eigen::Matrix3d& c = *utm.records[0].covariance;
  EXPECT_DOUBLE_EQ(c(0, 0), 0.01 * 0.01);  // se -> E
  EXPECT_DOUBLE_EQ(c(1, 1), 0.02 * 0.02);  // sn -> N
  EXPECT_DOUBLE_EQ(c(0, 1), 0.5 * 0.01 * 0.02);

  const CoordinateFile enu = read("id up east north sigma\nQ 3 1 2 0.1\n", Frame::enu(47, 8, 0));
  expect_coords(enu.records[0], "Q", 1, 2, 3, 2);
  EXPECT_EQ(enu.sigma_layout, SigmaLayout::kIsotropic);

  const CoordinateFile local =
      read("point\tsigma_z\tz\tsigma_x\tx\tsigma_y\ty\nM1\t3\t30\t1\t10\t2\t20\n");
  expect_coords(local.records[0], "M1", 10, 20, 30, 2);
  EXPECT_EQ(local.records[0].covariance->diagonal(), Eigen::Vector3d(1, 4, 9));
}

TEST(CoordinateFileTest, GeodeticDecimalAndDmsInCanonicalOrder) {
  const Frame g = Frame::geodetic();
  const CoordinateFile f = read(
      "id,lon,lat,h,slat,slon,sh\n"
      "A,8d32m10.2sE,47°22'14.5\"N,420.5,0.01,0.02,0.03\n"
      "B,-8:32:10.2,-47:22:14.5,0,0.01,0.02,0.03\n"
      "C,8.5W,47d22'14.5\"S,1,0.01,0.02,0.03\n"
      "D,8.25,47.5,2,0.01,0.02,0.03\n",
      g);
  const double lat = 47 + 22 / 60.0 + 14.5 / 3600.0;
  const double lon = 8 + 32 / 60.0 + 10.2 / 3600.0;
  ASSERT_EQ(f.records.size(), 4u);
  EXPECT_NEAR(f.records[0].coords.x(), lat, 1e-12);
  EXPECT_NEAR(f.records[0].coords.y(), lon, 1e-12);
  EXPECT_EQ(f.records[0].coords.z(), 420.5);
  EXPECT_NEAR(f.records[1].coords.x(), -lat, 1e-12);
  EXPECT_NEAR(f.records[1].coords.y(), -lon, 1e-12);
  EXPECT_NEAR(f.records[2].coords.x(), -lat, 1e-12);
  EXPECT_EQ(f.records[2].coords.y(), -8.5);
  EXPECT_EQ(f.records[3].coords, Eigen::Vector3d(47.5, 8.25, 2));
  // Geodetic sigmas: metres along (north, east, up) = the (lat, lon, h) order.
  EXPECT_EQ(f.records[0].covariance->diagonal(), Eigen::Vector3d(1e-4, 4e-4, 9e-4));

  const CoordinateFile pos = read("P 47:30 8:15 100\n", g);
  EXPECT_EQ(pos.records[0].coords, Eigen::Vector3d(47.5, 8.25, 100));
  EXPECT_FALSE(pos.has_header);
}

TEST(CoordinateFileTest, ReadsFromDiskAndReportsOpenFailure) {
  const std::string path = ::testing::TempDir() + "georient_coordinate_file_test.txt";
  {
    std::ofstream out(path, std::ios::binary);
    out << "id x y z\nP1 1 2 3\nP2 4 5 6\n";
  }
  const CoordinateFile f = read_coordinate_file(path, Frame::local());
  EXPECT_EQ(f.path, path);
  EXPECT_EQ(f.records.size(), 2u);
  EXPECT_EQ(f.coordinates().col(1), Eigen::Vector3d(4, 5, 6));
  ASSERT_NE(f.find("P2"), nullptr);
  EXPECT_EQ(f.find("P2")->line, 3);
  EXPECT_EQ(f.find("P3"), nullptr);
  std::remove(path.c_str());
  try {
    read_coordinate_file(path, Frame::local());
    ADD_FAILURE() << "no error for a missing file";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open: No such file or directory");
  }
}

// Each malformed input with the exact message it must produce.
struct BadCase {
  const char* what;
  std::string text;
  std::string message;
  Frame frame = Frame::local();
};

TEST(CoordinateFileTest, MalformedInputsNameLineAndCause) {
  const Frame g = Frame::geodetic();
  const std::vector<BadCase> cases = {
      {"empty file", "", "pts.csv: empty file, no data records"},
      {"comments only", "# nothing\n\n", "pts.csv: no data records (only blank or comment lines)"},
      {"header only", "# c\nid,x,y,z\n", "pts.csv:2: header only, no data records"},
      {"not a number", "P1,1,2,3\nP2,1,12.5x,3\n", "pts.csv:2: column 3 (\"12.5x\"): not a number"},
      {"nan", "P1 nan 2 3\n", "pts.csv:1: column 2 (\"nan\"): not a finite number"},
      {"inf", "P1 1 -inf 3\n", "pts.csv:1: column 3 (\"-inf\"): not a finite number"},
      {"overflow", "P1 1 2 1e400\n",
       "pts.csv:1: column 4 (\"1e400\"): out of the range of a double"},
      {"decimal comma in a , file", "P1,\"1,5\",2,3\n",
       "pts.csv:1: column 2 (\"1,5\"): not a number (decimal comma? In a ','-delimited file "
       "461594,3437 is two fields: write ';' between the fields, then decimal commas are read)"},
      {"split decimal commas", "P1,461594,3437,5216105,0307,426,6208\n",
       "pts.csv:1: 7 columns and no header: name the columns with a header line (e.g. "
       "id,x,y,z,sigma) or --columns (e.g. PNEZD, id,x,y,z,skip); a file without either has "
       "exactly id c1 c2 c3 (decimal comma? In a ','-delimited file 461594,3437 is two fields: "
       "write ';' between the fields, then decimal commas are read)"},
      {"split decimal commas after a header", "id,e,n,h\nP1,461594,3437,5216105,0307,426,6208\n",
       "pts.csv:2: 7 columns, expected 4 as in the header (line 1) (decimal comma? In a "
       "','-delimited file 461594,3437 is two fields: write ';' between the fields, then decimal "
       "commas are read)"},
      {"decimal comma after a decimal point", "P1;1.5;2;3\nP2;1,5;2;3\n",
       "pts.csv:2: column 2 (\"1,5\"): decimal comma, but line 1 has a decimal point (a file uses "
       "one decimal separator)"},
      {"decimal point after a decimal comma", "P1;1;2,5;3\nP2;1;2;3.25\n",
       "pts.csv:2: column 4 (\"3.25\"): decimal point, but line 1 has a decimal comma (a file "
       "uses one decimal separator)"},
      {"thousands separator", "P1;1.234,5;2;3\n",
       "pts.csv:1: column 2 (\"1.234,5\"): not a number"},
      {"decimal comma in a blank-separated file", "P1 1 2 3\nP2 1,5 2 3\n",
       "pts.csv:2: mixed delimiters: ',' in column 2 (\"1,5\") (the file is whitespace-delimited, "
       "detected on line 1) (decimal comma? --decimal-comma reads them)"},
      {"five columns without a header", "P1 1 2 3 0.02\n",
       "pts.csv:1: 5 columns and no header: name the columns with a header line (e.g. "
       "id,x,y,z,sigma) or --columns (e.g. PNEZD, id,x,y,z,skip); a file without either has "
       "exactly id c1 c2 c3"},
      {"omega phi kappa after the coordinates", "IMG1 10 20 30 1.5 -0.3 91.2\n",
       "pts.csv:1: 7 columns and no header: name the columns with a header line (e.g. "
       "id,x,y,z,sigma) or --columns (e.g. PNEZD, id,x,y,z,skip); a file without either has "
       "exactly id c1 c2 c3"},
      {"empty field", "P1,1,,3\n",
       "pts.csv:1: column 3 (\"\"): empty coordinate (a point known only horizontally or only in "
       "height needs the type horizontal or height in a type column)"},
      {"sign after a plus", "P1 1 +-2 3\n", "pts.csv:1: column 3 (\"+-2\"): not a number"},
      {"wrong count", "P1 1 2\n", "pts.csv:1: 3 columns, expected 4 (id c1 c2 c3)"},
      {"count changes", "P1 1 2 3\nP2 1 2 3 0.1\n",
       "pts.csv:2: 5 columns, expected 4 as on the first data line (line 1)"},
      {"count vs header", "id x y z\nP1 1 2 3\nP2 1 2 3 4\n",
       "pts.csv:3: 5 columns, expected 4 as in the header (line 1)"},
      {"trailing delimiter", "id,x,y,z\nP1,1,2,3,\n",
       "pts.csv:2: 5 columns, expected 4 as in the header (line 1)"},
      {"empty id", ",1,2,3\n", "pts.csv:1: column 1 (\"\"): empty point id"},
      {"empty quoted id", "\"\" 1 2 3\n", "pts.csv:1: column 1 (\"\"): empty point id"},
      {"duplicate id", "A 1 2 3\nB 1 2 3\n# x\nA 4 5 6\n",
       "pts.csv:4: duplicate point id \"A\" (first on line 1)"},
      {"zero sigma", "id x y z s\nP1 1 2 3 0\n",
       "pts.csv:2: column 5 (\"0\"): standard deviation must be positive"},
      {"negative sigma", "id x y z sx sy sz\nP1 1 2 3 0.1 -0.2 0.1\n",
       "pts.csv:2: column 6 (\"-0.2\"): standard deviation must be positive"},
      {"correlation 1", "id x y z sx sy sz rxy rxz ryz\nP1 1 2 3 0.1 0.1 0.1 1 0 0\n",
       "pts.csv:2: column 8 (\"1\"): correlation outside (-1, 1)"},
      {"correlation -1.5", "id x y z sx sy sz rxy rxz ryz\nP1 1 2 3 0.1 0.1 0.1 0 0 -1.5\n",
       "pts.csv:2: column 10 (\"-1.5\"): correlation outside (-1, 1)"},
      {"not positive definite",
       "id x y z sx sy sz rxy rxz ryz\nP1 1 2 3 0.1 0.1 0.1 0.9 0.9 -0.9\n",
       "pts.csv:2: correlations (r12 r13 r23) = (0.9, 0.9, -0.9) do not form a positive-definite "
       "covariance"},
      {"NUL byte", std::string("P1 1 2 3\nP2 1 \0 3\n", 18),
       "pts.csv:2: NUL byte at byte 6 (binary file?)"},
      {"invalid UTF-8 id", "P\xC3\x28 1 2 3\n",
       "pts.csv:1: column 1: point id is not valid UTF-8 (byte 0xC3 at offset 1)"},
      {"overlong UTF-8 id", "\xC0\xAF 1 2 3\n",
       "pts.csv:1: column 1: point id is not valid UTF-8 (byte 0xC0 at offset 0)"},
      {"mixed ; in , file", "P1,1,2,3\nP2;1;2;3\n",
       "pts.csv:2: mixed delimiters: ';' in column 1 (\"P2;1;2;3\") (the file is ','-delimited, "
       "detected on line 1)"},
      {"blanks in , file", "P1,1,2,3\nP2 1 2 3\n",
       "pts.csv:2: mixed delimiters: no ',' on this line (the file is ','-delimited, detected on "
       "line 1)"},
      {"comma in whitespace file", "P1 1 2 3\nP2,1,2,3\n",
       "pts.csv:2: mixed delimiters: ',' in column 1 (\"P2,1,2,3\") (the file is "
       "whitespace-delimited, detected on line 1)"},
      {"tab in , file", "P1,1,2,3\nP2,1\t2,3\n",
       "pts.csv:2: mixed delimiters: tab in column 2 (\"1\t2\") (the file is ','-delimited, "
       "detected on line 1)"},
      {"unterminated quote", "\"P1,1,2,3\n", "pts.csv:1: column 1: unterminated quoted field"},
      {"text after quote", "\"P1\"x,1,2,3\n",
       "pts.csv:1: column 1 (\"P1\"): text after the closing quote"},
      {"unknown header", "id,x,y,z,color\nP1,1,2,3,red\n",
       "pts.csv:1: column 5 (\"color\"): unknown column name for a local frame (expected id, x, "
       "y, z, sigma, sx, sy, sz, rxy, code, ...); the line was read as a header since its fields "
       "2-4 are not numbers (--ignore-columns NAME ignores a column)"},
      {"words only", "P1 a b c\n",
       "pts.csv:1: column 1 (\"P1\"): unknown column name for a local frame (expected id, x, y, "
       "z, sigma, sx, sy, sz, rxy, code, ...); the line was read as a header since its fields "
       "2-4 are not numbers (--ignore-columns NAME ignores a column)"},
      {"S in longitude column", "P 47d22'N 8d32'S 0\n",
       "pts.csv:1: column 3 (\"8d32'S\"): hemisphere N/S in the longitude column", g},
      {"x in geodetic header", "id,x,y,h\nP1,1,2,3\n",
       "pts.csv:1: column 2 (\"x\"): unknown column name for a geodetic frame", g},
      {"duplicate header role", "id,x,y,z,easting\nP1,1,2,3,4\n",
       "pts.csv:1: column 5 (\"easting\"): same meaning as column 2 (\"x\")"},
      {"header without id", "x,y,z,sigma\n1,2,3,4\n",
       "pts.csv:1: header has no id column (id, name, label, point or pt)"},
      {"header missing coordinate", "id,e,n,sigma\nP,1,2,3\n",
       "pts.csv:1: header has no column for coordinate 3 "
       "(h|height|u|up|z|alt|altitude|ellh|elevation|elev)",
       Frame::utm(32, true)},
      {"partial sigmas", "id,x,y,z,sx,sy\nP,1,2,3,4,5\n",
       "pts.csv:1: header has 2 of the 3 per-axis sigmas; give all three"},
      {"iso and axis sigma", "id,x,y,z,sigma,sx,sy,sz\nP,1,2,3,4,5,6,7\n",
       "pts.csv:1: header has both an isotropic sigma and per-axis sigmas or correlations"},
      {"latitude 91", "P 91 8 0\n", "pts.csv:1: column 2 (\"91\"): latitude outside [-90, 90]", g},
      {"DMS latitude 91", "P 91d0'0\"N 8 0\n",
       "pts.csv:1: column 2 (\"91d0'0\"N\"): latitude outside [-90, 90]", g},
      {"longitude 400", "P 47 400 0\n",
       "pts.csv:1: column 3 (\"400\"): longitude outside [-360, 360]", g},
      {"E in latitude column", "P 8d32'E 47d22'N 0\n",
       "pts.csv:1: column 2 (\"8d32'E\"): hemisphere E/W in the latitude column", g},
      {"bad DMS", "P 47d22x 8 0\n", "pts.csv:1: column 2 (\"47d22x\"): not a number or DMS angle (",
       g},
  };
  for (const BadCase& c : cases) {
    const std::string msg = read_error(c.text, c.frame);
    if (c.message.back() == '(' || c.what == std::string("x in geodetic header")) {
      EXPECT_THAT(msg, StartsWith(c.message)) << c.what;
    } else {
      EXPECT_EQ(msg, c.message) << c.what;
    }
  }
}

TEST(CoordinateFileTest, OverlongLineIsRejected) {
  std::string text = "P1 1 2 3\nP2 1 2 ";
  text += std::string(kMaxCoordinateLineBytes, '3');
  text += "\n";
  EXPECT_EQ(read_error(text), "pts.csv:2: line longer than 1048576 bytes");
  // Exactly at the limit is accepted (a valid line padded with a comment).
  std::string ok = "P1 1 2 3 #";
  ok += std::string(kMaxCoordinateLineBytes - ok.size(), 'x');
  EXPECT_EQ(read(ok + "\n").records.size(), 1u);
}

TEST(CoordinateFileTest, MatchByIdFollowsSourceOrderAndListsUnpaired) {
  const CoordinateFile model =
      read("id x y z sigma\nm1 1 0 0 0.5\nm2 2 0 0 0.5\nB 3 0 0 0.5\nA 4 0 0 0.25\n");
  const CoordinateFile control =
      read("A,40,0,0\nC,50,0,0\nB,30,0,0\nb,31,0,0\n", Frame::ecef(), "control.csv");
  const Matched m = match_by_id(model, control);
  EXPECT_EQ(m.ids, (std::vector<std::string>{"B", "A"}));
  ASSERT_EQ(m.source.cols(), 2);
  EXPECT_EQ(m.source.col(0), Eigen::Vector3d(3, 0, 0));
  EXPECT_EQ(m.target.col(0), Eigen::Vector3d(30, 0, 0));
  EXPECT_EQ(m.source.col(1), Eigen::Vector3d(4, 0, 0));
  EXPECT_EQ(m.target.col(1), Eigen::Vector3d(40, 0, 0));
  ASSERT_TRUE(m.source_covariance[1].has_value());
  EXPECT_EQ((*m.source_covariance[1])(0, 0), 0.0625);  // A's sigma, not B's
  EXPECT_FALSE(m.target_covariance[0].has_value());
  EXPECT_EQ(m.source_line, (std::vector<int>{4, 5}));
  EXPECT_EQ(m.target_line, (std::vector<int>{3, 1}));
  EXPECT_EQ(m.only_in_source, (std::vector<std::string>{"m1", "m2"}));
  EXPECT_EQ(m.only_in_target, (std::vector<std::string>{"C", "b"}));  // ids are case-sensitive
}

// ---------------------------------------------------------------------------------------------
// Files from other tools: column mapping, header aliases and units, decimal commas.

TEST(CoordinateFileTest, TotalStationLettersPnezdPenzPnez) {
  ReadOptions o;
  o.columns = "PNEZD";
  o.keep_descriptions = true;
  // N and E are the frame's northing and easting: local y and x.
  const CoordinateFile f = read_with(
      "1 5216105.03 461594.34 426.6 CP\n"
      "2 5216111.5 461887.1 433 TREE OAK\n"  // a description with blanks takes the rest
      "3 5216120 461900 430\n",              // a missing trailing description
      o);
  ASSERT_EQ(f.records.size(), 3u);
  expect_coords(f.records[0], "1", 461594.34, 5216105.03, 426.6, 1);
  EXPECT_EQ(f.records[0].descriptions, std::vector<std::string>{"CP"});
  EXPECT_EQ(f.records[1].descriptions, std::vector<std::string>{"TREE OAK"});
  EXPECT_EQ(f.records[2].descriptions, std::vector<std::string>{""});
  EXPECT_EQ(f.sigma_layout, SigmaLayout::kNone);
  EXPECT_EQ(f.format.description_names, std::vector<std::string>{"description"});

  o.columns = "PENZ";
  const CoordinateFile penz = read_with("A,461594.34,5216105.03,426.6\n", o, Frame::utm(32, true));
  expect_coords(penz.records[0], "A", 461594.34, 5216105.03, 426.6, 1);
  o.columns = "pnez";  // letters are case-insensitive
  const CoordinateFile geo = read_with("A;47,1;8,5;400\n", o, Frame::geodetic());
  expect_coords(geo.records[0], "A", 47.1, 8.5, 400, 1);  // N = latitude, E = longitude
}

TEST(CoordinateFileTest, ColumnNamesListWithSkipAndUnits) {
  ReadOptions o;
  o.columns = "id,n,e,h,skip";
  const CoordinateFile f = read_with("A 200 100 5 99\nB 201 101 6 98\n", o, Frame::utm(32, true));
  expect_coords(f.records[1], "B", 101, 201, 6, 2);
  EXPECT_TRUE(f.records[1].descriptions.empty());
  o.columns = "id, x, y, z, sigma [mm]";  // blanks around names, a unit on the sigma
  o.coordinate_unit = LengthUnit::kMetre;
  const CoordinateFile s = read_with("A 1 2 3 5\n", o);
  EXPECT_NEAR((*s.records[0].covariance)(0, 0), 0.005 * 0.005, 1e-18);
  // The last column is not free here, so a missing one is an error.
  o.columns = "id,x,y,z,sigma";
  EXPECT_EQ(read_error_with("A 1 2 3 0.1\nB 1 2 3\n", o),
            "pts.csv:2: 4 columns, expected 5 as --columns says");
}

TEST(CoordinateFileTest, ColumnSpecErrors) {
  EXPECT_THAT(read_error_with("A 1 2 3\n", columns("PXYZ")),
              StartsWith("pts.csv: --columns \"PXYZ\": letter X is not one of P (point id)"));
  EXPECT_EQ(read_error_with("A 1 2 3\n", columns("PNEZ"), Frame::ecef()),
            "pts.csv: --columns \"PNEZ\": N and E (north, east) do not name ecef coordinates; "
            "name the columns, e.g. --columns id,x,y,z");
  EXPECT_EQ(read_error_with("A 1 2 3\n", columns("id,x,y")),
            "pts.csv: --columns \"id,x,y\" has no column for coordinate 3 "
            "(z|h|height|u|up|alt|altitude|ellh|elevation|elev)");
  EXPECT_EQ(read_error_with("A 1 2 3\n", columns("id,x,,z")),
            "pts.csv: --columns \"id,x,,z\": item 3 is empty");
  EXPECT_THAT(read_error_with("A 1 2 3\n", columns("id,x,y,z,colour")),
              StartsWith("pts.csv: --columns \"id,x,y,z,colour\": item 5 (\"colour\"): unknown "
                         "column name for a local frame"));
  // check_column_spec says the same without a file.
  EXPECT_THROW(check_column_spec("PNEZQ", Frame::local()), Error);
  EXPECT_NO_THROW(check_column_spec("PNEZD", Frame::local()));
  // --columns on a file that has a header.
  EXPECT_EQ(read_error_with("Point,Northing,Easting,Elevation\nA,1,2,3\n", columns("PNEZ")),
            "pts.csv:1: this looks like a header line (column 3 is \"Easting\"), but --columns "
            "describes files without one: drop --columns (the header names the columns) or the "
            "header line");
}

TEST(CoordinateFileTest, HeaderAliasesUnitsAndDescriptiveColumns) {
  const Frame utm = Frame::utm(32, true);
  const CoordinateFile f = read(
      "Point,Northing,Easting,Elevation,Code\n"
      "GCP1,5216105.03,461594.34,426.6,42\n",  // a numeric code is text, never a sigma
      utm);
  expect_coords(f.records[0], "GCP1", 461594.34, 5216105.03, 426.6, 2);
  EXPECT_EQ(f.sigma_layout, SigmaLayout::kNone);
  EXPECT_FALSE(f.records[0].covariance.has_value());
  EXPECT_TRUE(f.records[0].descriptions.empty());  // kept only on request
  EXPECT_EQ(f.format.description_names, std::vector<std::string>{"Code"});

  ReadOptions keep;
  keep.keep_descriptions = true;
  const CoordinateFile g = read_with(
      "Label Easting [m] Northing [m] Height (m) Remarks Desc\n"  // blank-split bracketed units
      "A 1 2 3 \"set, new\" x\n",
      keep, utm);
  expect_coords(g.records[0], "A", 1, 2, 3, 2);
  EXPECT_EQ(g.records[0].descriptions, (std::vector<std::string>{"set, new", "x"}));
  EXPECT_EQ(g.format.coordinate_unit, LengthUnit::kMetre);

  const CoordinateFile h = read("Name;E;N;Height;Feature Code;Description\nA;1;2;3;TRE;oak\n", utm);
  EXPECT_EQ(h.format.description_names, (std::vector<std::string>{"Feature Code", "Description"}));
  const CoordinateFile lat =
      read("id,lat [deg],lon [°],h [m]\nA,47.1,8.5,400\n", Frame::geodetic());
  expect_coords(lat.records[0], "A", 47.1, 8.5, 400, 2);
}

TEST(CoordinateFileTest, LatLonHeaderInALocalFrameSaysGeodetic) {
  EXPECT_EQ(
      read_error("id,lat,lon,h\nA,47.1,8.5,400\n"),
      "pts.csv:1: column 2 (\"lat\"): a latitude or longitude column, but the file is read in "
      "a local frame: it looks like geodetic: use --control-frame geodetic (or --model-frame "
      "geodetic)");
  EXPECT_THAT(read_error("id,x,Longitude [deg],h\nA,47.1,8.5,400\n"),
              HasSubstr("column 3 (\"Longitude [deg]\"): a latitude or longitude column"));
}

TEST(CoordinateFileTest, UnknownColumnsAreErrorsUnlessIgnored) {
  const std::string text = "id,x,y,z,omega,phi,kappa\nIMG1,10,20,30,1.5,-0.3,91.2\n";
  EXPECT_THAT(read_error(text),
              StartsWith("pts.csv:1: column 5 (\"omega\"): unknown column name for a local frame"));
  ReadOptions o;
  o.ignore_columns = {"Omega", "phi", "KAPPA"};
  o.keep_descriptions = true;
  const CoordinateFile f = read_with(text, o);
  expect_coords(f.records[0], "IMG1", 10, 20, 30, 2);
  EXPECT_EQ(f.sigma_layout, SigmaLayout::kNone);
  EXPECT_TRUE(f.records[0].descriptions.empty());  // ignored columns are not carried
}

TEST(CoordinateFileTest, UnitsAgreeWithTheFrameAndSigmasAreConverted) {
  const Frame utm = Frame::utm(32, true);
  EXPECT_EQ(read_error("id,Easting [ft],n,h\nA,1,2,3\n", utm),
            "pts.csv:1: column 2 (\"Easting [ft]\"): unit ft, but utm coordinates are metres "
            "(georient does not convert coordinates: convert the file, or read it in a local "
            "frame)");
  EXPECT_EQ(read_error("id,lat [m],lon,h\nA,1,2,3\n", Frame::geodetic()),
            "pts.csv:1: column 2 (\"lat [m]\"): unit m, but latitude and longitude are angles "
            "(deg)");
  EXPECT_EQ(read_error("id,x [m],y [ft],z\nA,1,2,3\n"),
            "pts.csv:1: column 3 (\"y [ft]\"): unit ft disagrees with column 2's m");
  EXPECT_EQ(read_error("id,x,y,z,sigma [mm]\nA,1,2,3,4\n"),
            "pts.csv:1: column 5 (\"sigma [mm]\"): sigmas in mm, but the unit of the local "
            "coordinates is not stated (name it in a coordinate column, e.g. \"x [m]\")");
  EXPECT_EQ(read_error("id,x,y,z,sigma [furlong]\nA,1,2,3,4\n"),
            "pts.csv:1: column 5 (\"sigma [furlong]\"): unknown unit \"furlong\" (mm, cm, m, ft, "
            "usft; deg for angles)");
  // Feet coordinates, millimetre sigmas: the covariance is in feet.
  const CoordinateFile ft = read("id,x [ft],y [ft],z [ft],sigma [mm]\nA,1,2,3,3\n");
  EXPECT_EQ(ft.format.coordinate_unit, LengthUnit::kFoot);
  EXPECT_NEAR(std::sqrt((*ft.records[0].covariance)(2, 2)), 0.003 / 0.3048, 1e-15);
  // sigma_mm-style names in a metric frame, per axis.
  const CoordinateFile mm = read("id,e,n,h,sx_mm,sy_mm,sz_cm\nA,1,2,3,8,8,1.5\n", utm);
  EXPECT_NEAR(std::sqrt((*mm.records[0].covariance)(0, 0)), 0.008, 1e-15);
  EXPECT_NEAR(std::sqrt((*mm.records[0].covariance)(2, 2)), 0.015, 1e-15);
  // --sigma-unit for sigma columns without a unit; US survey feet into metres.
  ReadOptions o;
  o.sigma_unit = LengthUnit::kUsSurveyFoot;
  const CoordinateFile us = read_with("id,e,n,h,sigma\nA,1,2,3,1\n", o, utm);
  EXPECT_NEAR(std::sqrt((*us.records[0].covariance)(1, 1)), 1200.0 / 3937.0, 1e-15);
  // Geodetic sigmas are metres (north, east, up).
  const CoordinateFile g =
      read("id,lat,lon,h,slat_mm,slon_mm,sh_mm\nA,47,8,400,8,8,15\n", Frame::geodetic());
  EXPECT_NEAR(std::sqrt((*g.records[0].covariance)(2, 2)), 0.015, 1e-15);
  EXPECT_EQ(length_unit_from_name("US Survey Foot"), LengthUnit::kUsSurveyFoot);
  EXPECT_EQ(length_unit_from_name("furlong"), std::nullopt);
  EXPECT_DOUBLE_EQ(metres_per(LengthUnit::kFoot), 0.3048);
}

TEST(CoordinateFileTest, DecimalCommaDetectedInSemicolonFilesOrForced) {
  const CoordinateFile f = read(
      "Name;Easting;Northing;Height\n"
      "GCP01;461594,3437;5216105,0307;426,6208\n"
      "GCP02;461887;5216111,5;433\n",
      Frame::utm(32, true));
  EXPECT_TRUE(f.format.decimal_comma);
  expect_coords(f.records[0], "GCP01", 461594.3437, 5216105.0307, 426.6208, 2);
  expect_coords(f.records[1], "GCP02", 461887, 5216111.5, 433, 3);
  // Without a header: the header test reads "461594,3437" as a number.
  const CoordinateFile h = read("A;1,5;2,5;3,5\n");
  EXPECT_FALSE(h.has_header);
  expect_coords(h.records[0], "A", 1.5, 2.5, 3.5, 1);
  // A ';' file with decimal points stays as it was.
  const CoordinateFile p = read("A;1.5;2;3\n");
  EXPECT_FALSE(p.format.decimal_comma);
  // Forced, in tab and blank files (a ',' is then never the delimiter); DMS seconds too.
  ReadOptions o;
  o.decimal_comma = true;
  const CoordinateFile t = read_with("A\t1,5\t2,25\t-3\n", o);
  EXPECT_EQ(t.delimiter, '\t');
  expect_coords(t.records[0], "A", 1.5, 2.25, -3, 1);
  const CoordinateFile g = read_with("A 47:22:14,5 8:30:0 400,5\n", o, Frame::geodetic());
  EXPECT_NEAR(g.records[0].coords(0), 47 + 22 / 60.0 + 14.5 / 3600, 1e-12);
  EXPECT_EQ(g.records[0].coords(2), 400.5);
  EXPECT_EQ(read_error_with("A 1.5 2 3\n", o),
            "pts.csv:1: column 2 (\"1.5\"): decimal point in a file read with --decimal-comma");
  // A ','-delimited file cannot have decimal commas: with the option it is read as it is (solve's
  // other file), and a decimal comma there fails the column count.
  const CoordinateFile c = read_with("A,1.5,2,3\nB, 4, 5, 6\n", o);
  EXPECT_EQ(c.delimiter, ',');
  expect_coords(c.records[1], "B", 4, 5, 6, 2);
  EXPECT_FALSE(c.format.decimal_comma);
}

TEST(CoordinateFileTest, StreamingReaderHashesIdsAndConfirmsDuplicatesExactly) {
  const std::string path = testing::TempDir() + "/georient_stream_ids.csv";
  {
    std::ofstream out(path);
    out << "id,x,y,z\n";
    for (int i = 0; i < 50000; ++i) out << "P" << i << "," << i << ",0,0\n";
  }
  {
    CoordinateReader r(path, Frame::local());
    CoordinateRecord rec;
    int n = 0;
    while (r.next(rec)) {
      ++n;
      ASSERT_EQ(rec.coords(0), n - 1);
    }
    EXPECT_EQ(n, 50000);
    EXPECT_FALSE(r.next(rec));  // stays at the end
  }
  {
    std::ofstream out(path, std::ios::app);
    out << "P1234,1,2,3\n";  // a real duplicate, far from its first line
  }
  CoordinateReader r(path, Frame::local());
  CoordinateRecord rec;
  try {
    while (r.next(rec)) {
    }
    ADD_FAILURE() << "no duplicate reported";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ":50002: duplicate point id \"P1234\" (first on line 1236)");
  }
  std::remove(path.c_str());
}

TEST(CoordinateFileTest, CaseInsensitivePairs) {
  const auto p = case_insensitive_pairs({"gcp01", "gcp02", "X", "cp1"}, {"GCP02", "GCP01", "Cp1"});
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], (std::pair<std::string, std::string>{"gcp01", "GCP01"}));
  EXPECT_EQ(p[2], (std::pair<std::string, std::string>{"cp1", "Cp1"}));
  EXPECT_TRUE(case_insensitive_pairs({"A"}, {"B"}).empty());
}

// The point-type column: control, check, ignore (aliases gcp, chk, any case), strict: an empty or
// unknown value is an error naming the file, line, column and the value.
TEST(CoordinateFileTest, PointTypeColumn) {
  const CoordinateFile f = read(
      "id,x,y,z,type\nA,1,2,3,control\nB,4,5,6,Check\nC,7,8,9,ignore\nD,1,1,1,GCP\nE,2,2,2,chk\n");
  ASSERT_EQ(f.records.size(), 5u);
  EXPECT_EQ(f.records[0].use, PointUse::kControl);
  EXPECT_EQ(f.records[1].use, PointUse::kCheck);
  EXPECT_EQ(f.records[2].use, PointUse::kIgnore);
  EXPECT_EQ(f.records[3].use, PointUse::kControl);
  EXPECT_EQ(f.records[4].use, PointUse::kCheck);
  EXPECT_EQ(read("id,x,y,z\nA,1,2,3\n").records[0].use, PointUse::kUnspecified);
  // In any column position, also with --columns.
  std::istringstream in("A;check;1;2;3\n");
  ReadOptions o;
  o.columns = "id,type,x,y,z";
  EXPECT_EQ(read_coordinates(in, "t.csv", Frame::local(), o).records[0].use, PointUse::kCheck);
  EXPECT_EQ(read_error("id,x,y,z,type\nA,1,2,3,control\nB,4,5,6,chek\n"),
            "pts.csv:3: column 5 (\"chek\"): unknown point type (control, check, ignore, "
            "horizontal or height)");
  EXPECT_EQ(read_error("id,x,y,z,type\nA,1,2,3,\n"),
            "pts.csv:2: column 5 (\"\"): empty point type (control, check, ignore, horizontal or "
            "height)");
  // A missing type is not the optional last column of a description: the count is an error.
  EXPECT_THAT(read_error("id,x,y,z,type\nA,1,2,3\n"),
              HasSubstr("pts.csv:2: 4 columns, expected 5"));
  EXPECT_THAT(read_error("id,x,y,z,type,use\nA,1,2,3,check,check\n"), HasSubstr("same meaning"));
}

// Partial control points: type horizontal / height (and aliases); the coordinates they do not
// know may be empty or hold a number, and come back as NaN (never 0); their sigmas may be empty
// (a placeholder variance, the largest known one, no correlation with the known axes). An empty
// coordinate of a 3-D point is an error naming the line; ECEF has no partial points.
TEST(CoordinateFileTest, PartialPointsHorizontalAndHeight) {
  const CoordinateFile f = read(
      "id,type,e,n,h,se,sn,su\nA,control,1,2,3,0.01,0.02,0.03\nB,horizontal,4,5,,0.01,0.02,\n"
      "C,Height,,,9,,,0.05\nD,2d,1,1,99,0.01,0.01,0.2\nE,1D,7,8,9,0.3,0.3,0.04\n");
  ASSERT_EQ(f.records.size(), 5u);
  EXPECT_EQ(f.records[0].known, KnownComponents::kAll);
  EXPECT_EQ(f.records[1].known, KnownComponents::kHorizontal);
  EXPECT_EQ(f.records[1].use, PointUse::kControl);
  EXPECT_EQ(f.records[1].coords.head<2>(), Eigen::Vector2d(4, 5));
  EXPECT_TRUE(std::isnan(f.records[1].coords[2]));
  EXPECT_NEAR((*f.records[1].covariance)(1, 1), 0.02 * 0.02, 1e-15);
  EXPECT_NEAR((*f.records[1].covariance)(2, 2), 0.02 * 0.02, 1e-15);  // placeholder: largest
  EXPECT_EQ(f.records[2].known, KnownComponents::kHeight);
  EXPECT_TRUE(std::isnan(f.records[2].coords[0]) && std::isnan(f.records[2].coords[1]));
  EXPECT_EQ(f.records[2].coords[2], 9.0);
  EXPECT_NEAR((*f.records[2].covariance)(0, 0), 0.05 * 0.05, 1e-15);
  EXPECT_TRUE(std::isnan(f.records[3].coords[2]));  // the height 99 is read, not kept
  EXPECT_EQ(f.records[3].known, KnownComponents::kHorizontal);
  EXPECT_TRUE(std::isnan(f.records[4].coords[0]));
  EXPECT_EQ(known_mask(KnownComponents::kHorizontal), 3u);
  EXPECT_STREQ(known_components_name(KnownComponents::kHeight), "height");
  // A correlation with an unknown axis is not kept (may be empty).
  const CoordinateFile r =
      read("id,type,x,y,z,sx,sy,sz,rxy,rxz,ryz\nA,horizontal,1,2,,0.1,0.1,,0.5,,\n");
  EXPECT_NEAR((*r.records[0].covariance)(0, 1), 0.5 * 0.01, 1e-15);
  EXPECT_EQ((*r.records[0].covariance)(0, 2), 0.0);
  // Errors: an empty coordinate of a point not typed partial, or one it says it knows; a bad
  // number in an unknown coordinate; a partial point in ECEF.
  EXPECT_EQ(read_error("id,type,x,y,z\nA,control,1,2,3\nB,control,1,2,\n"),
            "pts.csv:3: column 5 (\"\"): empty coordinate (a point known only horizontally or "
            "only in height needs the type horizontal or height in a type column)");
  EXPECT_EQ(read_error("id,x,y,z\nA,1,,3\n"),
            "pts.csv:2: column 3 (\"\"): empty coordinate (a point known only horizontally or "
            "only in height needs the type horizontal or height in a type column)");
  EXPECT_EQ(read_error("id,type,x,y,z\nB,horizontal,1,,\n"),
            "pts.csv:2: column 4 (\"\"): empty coordinate, but the point type says it is known");
  EXPECT_THAT(read_error("id,type,x,y,z\nB,height,1x,2,3\n"),
              HasSubstr("pts.csv:2: column 3 (\"1x\")"));
  EXPECT_THAT(read_error("id,type,x,y,z\nB,horizontal,1,2,\n", Frame::ecef()),
              HasSubstr("pts.csv:2: column 2 (\"horizontal\"): a point known only horizontally or "
                        "only in height needs a frame with a height axis"));
}

}  // namespace
}  // namespace georient
