// CRS frames through PROJ (geodesy.hpp, lib/src/geodesy/crs.cpp): known answers computed by
// PROJ's own cs2cs (proj-bin) in the test, to 1 mm; refusals of ballpark-only routes and of
// operations whose grid is missing.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "georient/error.hpp"
#include "georient/geodesy.hpp"

namespace georient {
namespace {

// cs2cs ARGS on the points (one per column); its output as columns.
Eigen::Matrix3Xd cs2cs(const std::string& args, const Eigen::Matrix3Xd& in) {
  // One file per test and process: CTest runs the tests of this program in parallel.
  const std::string input = ::testing::TempDir() + "/crs_test_in_" +
                            ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
                            std::to_string(getpid()) + ".txt";
  {
    std::ofstream f(input);
    f.precision(17);
    for (Eigen::Index i = 0; i < in.cols(); ++i) {
      f << in(0, i) << ' ' << in(1, i) << ' ' << in(2, i) << '\n';
    }
  }
  const std::string cmd = "cs2cs -f %.9f " + args + " < " + input;
  FILE* p = popen(cmd.c_str(), "r");
  EXPECT_NE(p, nullptr) << cmd;
  std::string out;
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) out += buf;
  if (p) {
    EXPECT_EQ(pclose(p), 0) << cmd;
  }
  std::istringstream s(out);
  Eigen::Matrix3Xd r(3, in.cols());
  for (Eigen::Index i = 0; i < in.cols(); ++i) {
    EXPECT_TRUE(static_cast<bool>(s >> r(0, i) >> r(1, i) >> r(2, i))) << cmd << ": " << out;
  }
  return r;
}

// A block of points about 2 km across around (lat, lon), heights h0 .. h0 + 60 m.
Eigen::Matrix3Xd block(double lat, double lon, double h0) {
  Eigen::Matrix3Xd p(3, 6);
  p << lat, lat + 0.01, lat - 0.008, lat + 0.005, lat - 0.012, lat + 0.015,  //
      lon, lon + 0.012, lon - 0.01, lon - 0.014, lon + 0.007, lon + 0.003,   //
      h0, h0 + 12.5, h0 + 60.0, h0 + 3.25, h0 + 41.0, h0 + 20.0;
  return p;
}

// |a - b| per point and axis, in the CRS's units.
double max_abs_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

TEST(CrsFrame, ParsesCodesCompoundsProjStringsAndRoundTrips) {
  for (const char* spec :
       {"EPSG:2056", "EPSG:32632+5773", "epsg:2193", "+proj=utm +zone=32 +ellps=GRS80 +type=crs"}) {
    const Frame f = parse_frame(spec);
    EXPECT_EQ(f.kind, FrameKind::kCrs) << spec;
    EXPECT_EQ(parse_frame(to_string(f)), f) << spec;
    EXPECT_TRUE(is_geographic(f));
  }
  // A PROJ string without +type=crs names a CRS all the same.
  EXPECT_EQ(parse_frame("+proj=utm +zone=32 +ellps=GRS80").crs,
            "+proj=utm +zone=32 +ellps=GRS80 +type=crs");
  // ENU and ECEF on a CRS's datum.
  const Frame enu = parse_frame("enu:46.9,7.4,500@EPSG:2056");
  EXPECT_EQ(enu.kind, FrameKind::kEnu);
  EXPECT_EQ(enu.crs, "EPSG:2056");
  EXPECT_EQ(parse_frame(to_string(enu)), enu);
  EXPECT_EQ(parse_frame("ecef@EPSG:2056").kind, FrameKind::kEcef);
}

TEST(CrsFrame, RejectsWhatIsNotAGeodeticCrs) {
  EXPECT_THROW(parse_frame("EPSG:99999"), Error);  // unknown code
  try {
    parse_frame("EPSG:5773");  // a vertical CRS alone: no horizontal position
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no geodetic datum"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_frame("@/nonexistent/crs.wkt"), Error);
  EXPECT_THROW(parse_frame("+proj=nonsense"), Error);
}

TEST(CrsFrame, WktFileAndProjjsonGiveTheSameConversion) {
  const std::string path =
      ::testing::TempDir() + "/crs_test_2056_" + std::to_string(getpid()) + ".wkt";
  {
    FILE* p = popen("projinfo -o WKT2:2019 -q EPSG:2056", "r");
    ASSERT_NE(p, nullptr);
    std::ofstream f(path);
    char buf[4096];
    while (fgets(buf, sizeof buf, p)) f << buf;
    ASSERT_EQ(pclose(p), 0);
  }
  const Frame from_file = parse_frame("@" + path);
  EXPECT_EQ(from_file.kind, FrameKind::kCrs);
  EXPECT_EQ(from_file.crs.front(), '{');  // canonical: one-line PROJJSON
  EXPECT_EQ(from_file.crs.find('\n'), std::string::npos);
  const Frame code = parse_frame("EPSG:2056");
  const Frame self_contained = parse_frame(to_self_contained_string(code));
  const Eigen::Vector3d x(2600123.456, 1200456.789, 512.0);
  EXPECT_LT((to_ecef(from_file, x) - to_ecef(code, x)).norm(), 1e-6);
  EXPECT_LT((to_ecef(self_contained, x) - to_ecef(code, x)).norm(), 1e-6);
}

TEST(CrsFrame, UtmWithEgm96HeightsMatchesCs2cs) {
  // WGS 84 geographic 3-D -> UTM 32N + EGM96 height: the geoid grid of proj-data.
  const Eigen::Matrix3Xd llh = block(47.2, 8.6, 450.0);
  const Eigen::Matrix3Xd want = cs2cs("EPSG:4979 EPSG:32632+5773", llh);
  const Frame geo = parse_frame("EPSG:4979"), utm = parse_frame("EPSG:32632+5773");
  EXPECT_FALSE(needs_datum_change(geo, utm));
  const Eigen::Matrix3Xd got = convert_columns(geo, utm, llh);
  EXPECT_LT(max_abs_diff(got, want), 1e-3);
  // The geoid is really applied: EGM96 is ~48 m above the ellipsoid here.
  EXPECT_GT((llh.row(2) - got.row(2)).minCoeff(), 40.0);
  const FrameDescription d = describe_frame(utm);
  EXPECT_NE(d.height_system.find("EGM96"), std::string::npos) << d.height_system;
  EXPECT_FALSE(d.ellipsoidal_height_assumed);
  const CoordinateOperation op = crs_operation(utm);
  EXPECT_NE(op.pipeline.find("vgridshift"), std::string::npos) << op.pipeline;
  // And back: the inverse reproduces the geographic coordinates.
  EXPECT_LT(max_abs_diff(convert_columns(utm, geo, got).topRows(2), llh.topRows(2)), 1e-9);
  EXPECT_LT(max_abs_diff(convert_columns(utm, geo, got).bottomRows(1), llh.bottomRows(1)), 1e-4);
}

TEST(CrsFrame, StatePlaneInUsSurveyFeetMatchesCs2cs) {
  // NAD83 / New York Long Island (ftUS): easting, northing in US survey feet; the height is
  // ellipsoidal in metres (PROJ's promotion to 3-D).
  const Eigen::Matrix3Xd llh = block(40.8, -73.1, 30.0);
  const Eigen::Matrix3Xd want = cs2cs("EPSG:4269 EPSG:2263", llh);
  const Frame sp = parse_frame("EPSG:2263");
  const Eigen::Matrix3Xd got = convert_columns(geodetic_frame_of(sp), sp, llh);
  const double us_foot = 1200.0 / 3937.0;
  EXPECT_LT(max_abs_diff(got.topRows(2), want.topRows(2)) * us_foot, 1e-3);
  EXPECT_LT(max_abs_diff(got.bottomRows(1), want.bottomRows(1)), 1e-3);
  const FrameDescription d = describe_frame(sp);
  EXPECT_EQ(d.axes[0].unit, "US survey foot");
  EXPECT_EQ(d.axes[2].unit, "metre");
  EXPECT_TRUE(d.ellipsoidal_height_assumed);
}

TEST(CrsFrame, NorthingFirstCrsMatchesCs2cs) {
  // NZGD2000 / NZTM 2000: northing first (EPSG axis order), as cs2cs prints it.
  const Eigen::Matrix3Xd llh = block(-41.29, 174.78, 20.0);
  const Eigen::Matrix3Xd want = cs2cs("EPSG:4167 EPSG:2193", llh);
  const Frame nz = parse_frame("EPSG:2193");
  const Eigen::Matrix3Xd got = convert_columns(geodetic_frame_of(nz), nz, llh);
  EXPECT_LT(max_abs_diff(got, want), 1e-3);
  EXPECT_GT(got(0, 0), 5e6);  // northing ~5.43e6 m first, easting ~1.75e6 m second
  EXPECT_LT(got(1, 0), 2e6);
  EXPECT_EQ(describe_frame(nz).axes[0].abbreviation, "N");
  // The Jacobian's first column is the north direction (metres along the axes).
  const Eigen::Matrix3d j = ecef_jacobian(nz, got.col(0));
  const Eigen::Matrix3d r = enu_from_ecef_rotation(llh(0, 0), llh(1, 0));
  EXPECT_NEAR((r * j.col(0))(1), 1.0, 1e-3);
  EXPECT_NEAR((r * j.col(1))(0), 1.0, 1e-3);
}

TEST(CrsFrame, DatumChangeWithHelmertMatchesCs2cs) {
  // WGS 84 -> OSGB36 / British National Grid: the 7-parameter Helmert "OSGB36 to WGS 84 (6)"
  // (2 m stated accuracy), in 3-D (cs2cs --3d: the ellipsoidal height is transformed too).
  const Eigen::Matrix3Xd llh = block(52.0, -1.5, 100.0);
  const Eigen::Matrix3Xd want = cs2cs("--3d --no-ballpark EPSG:4979 EPSG:27700", llh);
  const Frame geo = parse_frame("EPSG:4979"), bng = parse_frame("EPSG:27700");
  ASSERT_TRUE(needs_datum_change(geo, bng));
  EXPECT_LT(max_abs_diff(convert_columns(geo, bng, llh), want), 1e-3);
  const CoordinateOperation op = datum_operation(geo, bng, to_ecef(geo, llh.col(0)));
  EXPECT_TRUE(op.datum_change);
  EXPECT_NE(op.pipeline.find("helmert"), std::string::npos) << op.pipeline;
  ASSERT_TRUE(op.accuracy_m.has_value());
  EXPECT_GE(*op.accuracy_m, 1.0);
}

TEST(CrsFrame, MissingGridIsRefusedNamingTheGrid) {
  // PROJ 9.1's cs2cs maps EPSG:4979 -> EPSG:2056+5729 through a ballpark (~170 m off, no geoid)
  // when the Swiss geoid grid is missing; georient refuses and names the grid.
  const Frame geo = parse_frame("EPSG:4979"), swiss = parse_frame("EPSG:2056+5729");
  const Eigen::Matrix3Xd p = block(46.95, 7.44, 600.0);
  try {
    convert_columns(geo, swiss, p);
    FAIL() << "converted without the geoid grid";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("ch_swisstopo_chgeo2004_ETRS89_LHN95.tif"), std::string::npos) << m;
    EXPECT_NE(m.find("--grid-dir"), std::string::npos) << m;
    EXPECT_NE(m.find("PROJ_DATA"), std::string::npos) << m;
  }
  // Without the vertical CRS the horizontal route (a Helmert) is there and agrees with cs2cs.
  const Eigen::Matrix3Xd want = cs2cs("--3d --no-ballpark EPSG:4979 EPSG:2056", p);
  EXPECT_LT(max_abs_diff(convert_columns(geo, parse_frame("EPSG:2056"), p), want), 1e-3);
}

TEST(CrsFrame, BallparkOnlyRouteIsRefused) {
  // A PROJ string with an ellipsoid but no datum: PROJ has only a ballpark from WGS 84.
  const Frame geo = parse_frame("EPSG:4979");
  const Frame nodatum = parse_frame("+proj=utm +zone=32 +ellps=GRS80");
  try {
    convert_columns(geo, nodatum, block(47.0, 9.0, 500.0));
    FAIL() << "converted through a ballpark";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ballpark"), std::string::npos) << e.what();
  }
  // The built-in grs80 frames name an ellipsoid, not a datum: no datum change with them.
  EXPECT_THROW(convert_columns(Frame::geodetic(Ellipsoid::kGrs80), parse_frame("EPSG:2056"),
                               block(47.0, 8.0, 500.0)),
               Error);
}

TEST(CrsFrame, TangentFrameOnTheCrsDatum) {
  // ENU on CH1903+ (Bessel): the origin's ECEF uses the datum's ellipsoid, not WGS84's.
  const Frame lv95 = parse_frame("EPSG:2056");
  const Eigen::Vector3d x(2600000.0, 1200000.0, 500.0);
  const Eigen::Vector3d ecef = to_ecef(lv95, x);
  const Eigen::Vector3d llh = from_ecef(geodetic_frame_of(lv95), ecef);
  const LocalTangentFrame t(enu_frame_of(lv95, llh(0), llh(1), llh(2)));
  EXPECT_LT((t.origin_ecef() - ecef).norm(), 1e-6);
  EXPECT_EQ(t.frame().crs, "EPSG:2056");
  const Eigen::Matrix3Xd one = x;
  EXPECT_LT(max_abs_diff(convert_columns(t.frame(), lv95, Eigen::Matrix3Xd::Zero(3, 1)), one),
            1e-6);
}

}  // namespace
}  // namespace georient
