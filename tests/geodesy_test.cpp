// Tests of georient/geodesy.hpp.
//
// Known-answer values: computed with PROJ 9.1.1 (an implementation independent of GeographicLib),
// installed on the development machine, e.g.
//   echo "44.4 33.3 6000" | cs2cs -f %.9f +proj=longlat +ellps=WGS84 +to +proj=geocent +ellps=WGS84
//   echo "44.4 33.3" | proj -f %.9f +proj=utm +zone=38 +ellps=WGS84
//   echo "8.54 47.372 455" | cct -d 9 +proj=pipeline +step +proj=cart +ellps=WGS84
//        +step +proj=topocentric +ellps=WGS84 +lon_0=8.5361 +lat_0=47.3707 +h_0=420
//   echo "44.4 33.3" | proj -V +proj=utm +zone=38 +ellps=WGS84     (convergence, scale)
// The UTM value of (33.3, 44.4) also agrees with GeographicLib's GeoConvert(1) manual example
// "38n 444140.54 3684706.36". PROJ's inputs are (lon, lat); ours are (lat, lon).
#include "georient/geodesy.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <Eigen/LU>

#include <cmath>
#include <string>
#include <vector>

#include "georient/error.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using ::testing::HasSubstr;

constexpr double kMetreTol = 1e-6;  // ECEF/UTM known answers
constexpr double kDegTol = 1e-9;    // angles

void expect_near(const Eigen::Vector3d& got, const Eigen::Vector3d& want, double tol) {
  EXPECT_LE((got - want).cwiseAbs().maxCoeff(), tol)
      << "got  " << got.transpose().format(Eigen::IOFormat(12)) << "\nwant "
      << want.transpose().format(Eigen::IOFormat(12));
}

struct GeoCase {
  Eigen::Vector3d geodetic;  // lat, lon, h
  Eigen::Vector3d ecef;
};

TEST(GeodesyTest, GeodeticToEcefMatchesProjWgs84) {
  const std::vector<GeoCase> cases = {
      {{33.3, 44.4, 6000.0}, {3816209.604493091, 3737108.550254264, 3485109.572568041}},
      {{47.3707, 8.5361, 420.0}, {4279800.236818177, 642377.467411582, 4670082.872094492}},
      {{-33.8688, 151.2093, 58.0}, {-4646093.477288303, 2553229.535817071, -3534404.710910369}},
      {{-89.5, -70.0, -30.0}, {19100.458573839, -52478.078632852, -6356478.638565467}},
  };
  const Frame geodetic = Frame::geodetic();
  for (const GeoCase& c : cases) {
    expect_near(to_ecef(geodetic, c.geodetic), c.ecef, kMetreTol);
    const Eigen::Vector3d back = from_ecef(geodetic, c.ecef);
    EXPECT_NEAR(back.x(), c.geodetic.x(), kDegTol);
    EXPECT_NEAR(back.y(), c.geodetic.y(), kDegTol);
    EXPECT_NEAR(back.z(), c.geodetic.z(), kMetreTol);
  }
}

TEST(GeodesyTest, EllipsoidDefiningPointsAreExact) {
  // On the equator at lon 0, X = a; at the pole, Z = b = a (1 - f) (the ellipsoid definition).
  for (Ellipsoid e : {Ellipsoid::kWgs84, Ellipsoid::kGrs80}) {
    const EllipsoidParameters p = ellipsoid_parameters(e);
    expect_near(to_ecef(Frame::geodetic(e), {0, 0, 0}), {p.a, 0, 0}, 1e-9);
    expect_near(to_ecef(Frame::geodetic(e), {0, 90, 10}), {0, p.a + 10, 0}, 1e-9);
    expect_near(to_ecef(Frame::geodetic(e), {90, 0, 0}), {0, 0, p.a * (1 - p.f)}, 1e-9);
  }
  EXPECT_EQ(ellipsoid_parameters(Ellipsoid::kWgs84).f, 1 / 298.257223563);
  EXPECT_EQ(ellipsoid_parameters(Ellipsoid::kGrs80).f, 1 / 298.257222101);
}

TEST(GeodesyTest, Grs80MatchesProjAndDiffersFromWgs84BySubMillimetre) {
  const Eigen::Vector3d p(47.3707, 8.5361, 420.0);
  const Eigen::Vector3d grs80 = to_ecef(Frame::geodetic(Ellipsoid::kGrs80), p);
  expect_near(grs80, {4279800.236856259, 642377.467417298, 4670082.871982038}, kMetreTol);
  // The two ellipsoids differ by 0.1 mm in b: a real but tiny difference.
  const double diff = (grs80 - to_ecef(Frame::geodetic(), p)).norm();
  EXPECT_GT(diff, 5e-5);
  EXPECT_LT(diff, 2e-4);
}

TEST(GeodesyTest, EcefToGeodeticFarFromTheSurface) {
  // Reference: cs2cs -f %.12f +proj=geocent +ellps=WGS84 +to +proj=longlat +ellps=WGS84.
  // PROJ 9.1.1's geocentric inverse is approximate far from the surface: feeding its answer for
  // (1e6, -5e6, 3e6) (h = -456 km) back through the exact forward formula misses the input by
  // 1.7 mm (its latitude differs from ours by 1.4e-8 deg = 1.6 mm), and for (-2e6, 1e6, -6e6)
  // (h = 44 km) its height differs from ours by 13 um. So PROJ is a reference only to 2 mm
  // there; the exact check is that the forward formula reproduces the ECEF input.
  const Frame g = Frame::geodetic();
  const Eigen::Vector3d xa(1000000, -5000000, 3000000), xb(-2000000, 1000000, -6000000);
  const Eigen::Vector3d a = from_ecef(g, xa);
  EXPECT_NEAR(a.x(), 30.651881489091, 2e-8);
  EXPECT_NEAR(a.y(), -78.690067525980, kDegTol);
  EXPECT_NEAR(a.z(), -456535.563957835548, 2e-3);
  expect_near(to_ecef(g, a), xa, 1e-8);
  const Eigen::Vector3d b = from_ecef(g, xb);
  EXPECT_NEAR(b.x(), -69.685442373107, kDegTol);
  EXPECT_NEAR(b.y(), 153.434948822922, kDegTol);
  EXPECT_NEAR(b.z(), 43775.441334781237, 2e-3);
  expect_near(to_ecef(g, b), xb, 1e-8);
}

struct UtmCase {
  Frame frame;
  Eigen::Vector3d geodetic;  // lat, lon, h
  Eigen::Vector3d grid;      // E, N, h
};

TEST(GeodesyTest, UtmUpsMatchProj) {
  const std::vector<UtmCase> cases = {
      {Frame::utm(38, true), {33.3, 44.4, 6000.0}, {444140.544918426, 3684706.355549777, 6000.0}},
      {Frame::utm(38, true), {33.3, 47.9, 0.0}, {770031.532128191, 3688299.605108365, 0.0}},
      {Frame::utm(56, false),
       {-33.8688, 151.2093, 58.0},
       {334368.633648097, 6250948.345385009, 58}},
      {Frame::utm(32, true, Ellipsoid::kGrs80),
       {47.3707, 8.5361, 420.0},
       {464976.440634528, 5246464.315846246, 420.0}},
      {Frame::utm(32, true, Ellipsoid::kGrs80),
       {47.9, 11.2, -12.5},
       {664422.969367992, 5307528.477221089, -12.5}},
      {Frame::ups(true), {85.0, 30.0, 100.0}, {2277728.695691339, 1518959.788342766, 100.0}},
      {Frame::ups(false), {-85.0, -60.0, 0.0}, {1518959.788342766, 2277728.695691339, 0.0}},
  };
  for (const UtmCase& c : cases) {
    SCOPED_TRACE(to_string(c.frame));
    const Frame geodetic = Frame::geodetic(c.frame.ellipsoid);
    expect_near(convert(geodetic, c.frame, c.geodetic), c.grid, kMetreTol);
    const Eigen::Vector3d back = convert(c.frame, geodetic, c.grid);
    EXPECT_NEAR(back.x(), c.geodetic.x(), kDegTol);
    EXPECT_NEAR(back.y(), c.geodetic.y(), kDegTol);
    EXPECT_NEAR(back.z(), c.geodetic.z(), kMetreTol);
  }
}

TEST(GeodesyTest, UtmInverseOnCentralMeridianMatchesProj) {
  // proj -I -f %.12f +proj=utm +zone=38 +ellps=WGS84 <<< "500000 4000000"
  const Eigen::Vector3d g = convert(Frame::utm(38, true), Frame::geodetic(), {500000, 4000000, 0});
  EXPECT_NEAR(g.x(), 36.144718098818, kDegTol);
  EXPECT_NEAR(g.y(), 45.0, kDegTol);
}

TEST(GeodesyTest, GridScaleAndConvergenceMatchProj) {
  const GridScale off = grid_scale(Frame::utm(38, true), 33.3, 44.4);
  EXPECT_NEAR(off.convergence_deg, -0.32942222, 1e-8);  // proj -V: -0d19'45.92"
  EXPECT_NEAR(off.scale, 0.99963847, 1e-8);
  const GridScale on = grid_scale(Frame::utm(38, true), 20.0, 45.0);  // central meridian
  EXPECT_NEAR(on.convergence_deg, 0.0, 1e-12);
  EXPECT_NEAR(on.scale, 0.9996, 1e-12);
  EXPECT_ERROR_WITH(grid_scale(Frame::ecef(), 0, 0), "not a UTM/UPS frame");
}

TEST(GeodesyTest, EnuMatchesProjTopocentric) {
  const Frame zurich = Frame::enu(47.3707, 8.5361, 420.0);
  const Eigen::Vector3d p = to_ecef(Frame::geodetic(), {47.372, 8.54, 455.0});
  expect_near(from_ecef(zurich, p), {294.574334065, 144.549206454, 34.991570418}, kMetreTol);
  expect_near(to_ecef(zurich, {294.574334065, 144.549206454, 34.991570418}), p, kMetreTol);

  const Frame london = parse_frame("enu:51.49,-0.12,30:grs80");
  const Eigen::Vector3d q = to_ecef(Frame::geodetic(Ellipsoid::kGrs80), {51.5, -0.1, 80.0});
  expect_near(from_ecef(london, q), {1388.827688493, 1112.781014413, 49.751979796}, kMetreTol);
}

TEST(GeodesyTest, GeodeticRoundTripOverTheGlobe) {
  // Property: from_ecef(to_ecef(p)) == p for latitudes up to the poles and heights from the Dead
  // Sea to low orbit. Measured max errors: 1.4e-14 deg and 2.8e-9 m.
  const Frame g = Frame::geodetic(Ellipsoid::kGrs80);
  double max_deg = 0.0, max_m = 0.0;
  for (double lat : {-90.0, -89.999999, -60.0, -1e-9, 0.0, 12.5, 45.0, 80.0, 89.9999, 90.0}) {
    for (double lon : {-180.0, -179.5, -45.0, 0.0, 8.5, 90.0, 179.999}) {
      for (double h : {-430.0, 0.0, 4800.0, 4e5}) {
        const Eigen::Vector3d back = from_ecef(g, to_ecef(g, {lat, lon, h}));
        max_deg = std::max(max_deg, std::abs(back.x() - lat));
        // Longitude is undefined at the poles.
        if (std::abs(lat) < 90.0) {
          double dlon = std::abs(back.y() - lon);
          dlon = std::min(dlon, 360.0 - dlon);
          max_deg = std::max(max_deg, dlon * std::cos(lat * M_PI / 180.0));
        }
        max_m = std::max(max_m, std::abs(back.z() - h));
      }
    }
  }
  EXPECT_LT(max_deg, 1e-11);
  EXPECT_LT(max_m, 1e-8);
}

TEST(GeodesyTest, UtmRoundTripAcrossTheZoneIsNanometric) {
  // Krueger series forward/reverse consistency over the whole zone, both hemispheres: the
  // GeographicLib claim is 5 nm; we require 10 nm (measured 2.3e-9 m).
  double max_err = 0.0;
  for (bool north : {true, false}) {
    const Frame f = Frame::utm(33, north);
    // Eastings 100-900 km, northings 0-8.4e6 m (north) or 1e6-9.4e6 m (south) in 1050 km steps.
    for (int i = 1; i <= 9; ++i) {
      for (int j = 0; j < 9; ++j) {
        const double e = 100e3 * i;
        const double n = (north ? 0.0 : 1e6) + 1.05e6 * j;
        const Eigen::Vector3d grid(e, n, 250.0);
        const Eigen::Vector3d back = from_ecef(f, to_ecef(f, grid));
        max_err = std::max(max_err, (back - grid).cwiseAbs().maxCoeff());
      }
    }
  }
  EXPECT_LT(max_err, 1e-8);
}

TEST(GeodesyTest, UtmRejectsPointsOutsideTheZone) {
  const Frame utm32 = Frame::utm(32, true);
  // Zone 38's point is ~36 degrees from zone 32's central meridian: easting way beyond 1000 km.
  EXPECT_ERROR_WITH(convert(Frame::geodetic(), utm32, {33.3, 44.4, 0}), "too far from the zone");
  EXPECT_ERROR_WITH(convert(Frame::geodetic(), utm32, {33.3, 44.4, 0}), "easting");
  EXPECT_ERROR_WITH(convert(Frame::geodetic(), utm32, {10, -171, 0}), "central meridian");
  EXPECT_ERROR_WITH(to_ecef(utm32, {1200000, 5000000, 0}),
                    "easting 1200000 m outside [0, 1000000]");
  EXPECT_ERROR_WITH(to_ecef(Frame::utm(32, false), {500000, 100000, 0}),
                    "northing 100000 m outside [900000, 19600000] m of UTM zone 32S");
  EXPECT_ERROR_WITH(convert(Frame::geodetic(), Frame::ups(true), {-80, 0, 0}), "UPS N");
  // A northern frame continues across the equator (negative northings) as UTMUPS allows.
  const Eigen::Vector3d south = convert(Frame::geodetic(), utm32, {-1.0, 9.0, 0});
  EXPECT_LT(south.y(), 0.0);
  EXPECT_NEAR(convert(utm32, Frame::geodetic(), south).x(), -1.0, kDegTol);
}

TEST(GeodesyTest, InvalidInputsThrowWithTheCause) {
  EXPECT_ERROR_WITH(to_ecef(Frame::geodetic(), {91, 0, 0}), "latitude 91 outside [-90, 90]");
  EXPECT_ERROR_WITH(to_ecef(Frame::geodetic(), {-90.5, 0, 0}), "latitude -90.5");
  EXPECT_ERROR_WITH(to_ecef(Frame::geodetic(), {NAN, 0, 0}), "not finite");
  EXPECT_ERROR_WITH(from_ecef(Frame::geodetic(), {INFINITY, 0, 0}), "not finite");
  EXPECT_ERROR_WITH(to_ecef(Frame::local(), {1, 2, 3}), "'local' has no geodetic meaning");
  EXPECT_ERROR_WITH(from_ecef(Frame::local(), {1, 2, 3}), "'local'");
  EXPECT_ERROR_WITH(Frame::utm(61, true), "zone 61");
  EXPECT_ERROR_WITH(Frame::enu(95, 0, 0), "latitude 95");
  EXPECT_ERROR_WITH(enu_from_ecef_rotation(100, 0), "latitude 100");
  EXPECT_ERROR_WITH(geodetic_centroid(Eigen::Matrix3Xd(3, 0)), "no points");
}

TEST(GeodesyTest, BatchConversionsEqualPointwiseAndNameTheBadColumn) {
  Eigen::Matrix3Xd geo(3, 3);
  geo.col(0) << 47.1, 8.5, 420;
  geo.col(1) << 47.2, 8.6, 500;
  geo.col(2) << 46.9, 8.4, 380;
  const Frame utm = Frame::utm(32, true);
  const Eigen::Matrix3Xd grid = from_ecef_columns(utm, to_ecef_columns(Frame::geodetic(), geo));
  for (int i = 0; i < 3; ++i) {
    expect_near(grid.col(i), convert(Frame::geodetic(), utm, Eigen::Vector3d(geo.col(i))), 1e-9);
  }
  const Frame enu = Frame::enu(47.1, 8.5, 420);
  const Eigen::Matrix3Xd local = from_ecef_columns(enu, to_ecef_columns(utm, grid));
  expect_near(local.col(0), Eigen::Vector3d::Zero(), 1e-8);
  expect_near(to_ecef_columns(enu, local).col(2),
              to_ecef(Frame::geodetic(), Eigen::Vector3d(geo.col(2))), 1e-8);
  geo(0, 1) = 95.0;
  EXPECT_ERROR_WITH(to_ecef_columns(Frame::geodetic(), geo), "point 1: latitude 95");
}

TEST(GeodesyTest, EnuRotationHasTheDocumentedRows) {
  // At lat 0, lon 0: east = +Y, north = +Z, up = +X, exactly.
  Eigen::Matrix3d want;
  want << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  EXPECT_EQ(enu_from_ecef_rotation(0, 0), want);
  // At the north pole with lon 0: east = +Y, north = -X, up = +Z.
  want << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  EXPECT_EQ(enu_from_ecef_rotation(90, 0), want);
  for (double lat : {-89.0, -33.0, 0.5, 47.37}) {
    for (double lon : {-170.0, -8.0, 33.0, 151.2}) {
      const Eigen::Matrix3d r = enu_from_ecef_rotation(lat, lon);
      EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
      EXPECT_NEAR(r.determinant(), 1.0, 1e-15);
      // Up is the ellipsoid normal: it points from the ECEF point along increasing height.
      const Eigen::Vector3d d = to_ecef(Frame::geodetic(), {lat, lon, 10.0}) -
                                to_ecef(Frame::geodetic(), {lat, lon, 0.0});
      expect_near(r * d, {0, 0, 10}, 1e-8);
    }
  }
}

TEST(GeodesyTest, LocalTangentFrameRotatesResidualsIntoEnu) {
  const LocalTangentFrame ltf(-33.8688, 151.2093, 58.0);
  expect_near(ltf.enu_from_ecef(ltf.origin_ecef()), Eigen::Vector3d::Zero(), 1e-9);
  // A residual that is 1 cm along the local north, written in ECEF, comes back as dN = 0.01.
  const Eigen::Vector3d north_ecef = ltf.rotation().row(1).transpose() * 0.01;
  expect_near(ltf.rotate_to_enu(north_ecef), {0, 0.01, 0}, 1e-17);
  EXPECT_EQ(ltf.frame(), Frame::enu(-33.8688, 151.2093, 58.0));
  EXPECT_ERROR_WITH(LocalTangentFrame{Frame::ecef()}, "is not an enu frame");
}

TEST(GeodesyTest, GeodeticCentroidOfASymmetricBlockIsItsCentre) {
  // Four points 500 m E/W/N/S of an origin, at its height: the mean lies at the origin's
  // latitude/longitude and 2 cm below it (d^2 / (2 R) with d = 500 m).
  const LocalTangentFrame ltf(47.3707, 8.5361, 420.0);
  Eigen::Matrix3Xd enu(3, 4);
  enu << 500, -500, 0, 0, 0, 0, 500, -500, 0, 0, 0, 0;
  Eigen::Matrix3Xd ecef = ltf.ecef_from_enu_columns(enu);
  // Points ON the ellipsoidal surface at height 420: project each back to h = 420.
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector3d g = from_ecef(Frame::geodetic(), Eigen::Vector3d(ecef.col(i)));
    g.z() = 420.0;
    ecef.col(i) = to_ecef(Frame::geodetic(), g);
  }
  const Eigen::Vector3d c = geodetic_centroid(ecef);
  EXPECT_NEAR(c.x(), 47.3707, 1e-7);  // ~1 cm: the ellipsoid is not a sphere
  EXPECT_NEAR(c.y(), 8.5361, 1e-9);
  EXPECT_NEAR(c.z(), 420.0 - 500.0 * 500.0 / (2 * 6.37e6), 5e-3);
}

TEST(GeodesyTest, EcefJacobianMatchesFiniteDifferences) {
  // UTM: a central difference of to_ecef with 1 m steps (truncation error ~1e-14 relative).
  const Frame utm = Frame::utm(38, true);
  const Eigen::Vector3d grid(444140.5, 3684706.4, 6000.0);
  const Eigen::Matrix3d j = ecef_jacobian(utm, grid);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    step[k] = 1.0;
    const Eigen::Vector3d fd = (to_ecef(utm, grid + step) - to_ecef(utm, grid - step)) / 2.0;
    EXPECT_LT((j.col(k) - fd).norm(), 1e-8) << "column " << k;
  }
  // Off the central meridian the grid is rotated (convergence) and scaled: J is not orthogonal.
  EXPECT_GT(std::abs(j.col(0).norm() - 1.0), 3e-4);
  // Geodetic: metric (north, east, up) increments, so J is orthogonal with a permutation.
  const Eigen::Matrix3d jg = ecef_jacobian(Frame::geodetic(), {47.0, 8.0, 0.0});
  EXPECT_LT((jg.transpose() * jg - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  expect_near(jg.col(2), enu_from_ecef_rotation(47.0, 8.0).row(2).transpose(), 1e-15);
  expect_near(jg.col(0), enu_from_ecef_rotation(47.0, 8.0).row(1).transpose(), 1e-15);
}

TEST(GeodesyParseFrame, ValidSpecifications) {
  EXPECT_EQ(parse_frame("local"), Frame::local());
  EXPECT_EQ(parse_frame(" ECEF "), Frame::ecef());
  EXPECT_EQ(parse_frame("ecef:grs80"), Frame::ecef(Ellipsoid::kGrs80));
  EXPECT_EQ(parse_frame("geodetic"), Frame::geodetic());
  EXPECT_EQ(parse_frame("geodetic:GRS80"), Frame::geodetic(Ellipsoid::kGrs80));
  EXPECT_EQ(parse_frame("utm:32N"), Frame::utm(32, true));
  EXPECT_EQ(parse_frame("utm:1s"), Frame::utm(1, false));
  EXPECT_EQ(parse_frame("utm:33S:grs80"), Frame::utm(33, false, Ellipsoid::kGrs80));
  EXPECT_EQ(parse_frame("ups:N"), Frame::ups(true));
  EXPECT_EQ(parse_frame("ups:s:wgs84"), Frame::ups(false));
  EXPECT_EQ(parse_frame("enu:47.1,8.5,420"), Frame::enu(47.1, 8.5, 420));
  EXPECT_EQ(parse_frame("enu:-33.5, +151.25, -12:grs80"),
            Frame::enu(-33.5, 151.25, -12, Ellipsoid::kGrs80));
  EXPECT_NE(parse_frame("utm:32N"), parse_frame("utm:32S"));
}

TEST(GeodesyParseFrame, ToStringReadsBackExactly) {
  const std::vector<Frame> frames = {
      Frame::local(),
      Frame::ecef(Ellipsoid::kGrs80),
      Frame::geodetic(),
      Frame::utm(60, false, Ellipsoid::kGrs80),
      Frame::ups(true),
      Frame::enu(47.123456789012345, -8.000000000000002, 1e-7),
      Frame::enu(0.1 + 0.2, 179.99999999999997, 420.125),
  };
  for (const Frame& f : frames) {
    EXPECT_EQ(parse_frame(to_string(f)), f) << to_string(f);
  }
  EXPECT_EQ(to_string(Frame::utm(32, true)), "utm:32N:wgs84");
  EXPECT_EQ(to_string(Frame::enu(47.1, 8.5, 420)), "enu:47.1,8.5,420:wgs84");
  EXPECT_EQ(to_string(Frame::local()), "local");
  EXPECT_TRUE(is_geographic(Frame::ecef()));
  EXPECT_FALSE(is_geographic(Frame::local()));
}

TEST(GeodesyParseFrame, MalformedSpecificationsNameTheProblem) {
  EXPECT_ERROR_WITH(parse_frame("utm:61N"), "UTM zone 61 outside 1..60");
  EXPECT_ERROR_WITH(parse_frame("utm:0N"), "UTM zone 0 outside 1..60");
  EXPECT_ERROR_WITH(parse_frame("utm:32X"), "hemisphere 'X' is not N or S");
  EXPECT_ERROR_WITH(parse_frame("utm:N"), "UTM zone");
  EXPECT_ERROR_WITH(parse_frame("utm:abN"), "UTM zone 'ab' is not a number");
  EXPECT_ERROR_WITH(parse_frame("utm"), "missing parameters");
  EXPECT_ERROR_WITH(parse_frame("ups:Q"), "hemisphere 'Q'");
  EXPECT_ERROR_WITH(parse_frame("enu:91,8.5,420"), "latitude 91 outside [-90, 90]");
  EXPECT_ERROR_WITH(parse_frame("enu:47,8.5"), "lat,lon,h (3 numbers), got 2");
  EXPECT_ERROR_WITH(parse_frame("enu:47,8.5,abc"), "height 'abc' is not a finite number");
  EXPECT_ERROR_WITH(parse_frame("enu:47,nan,0"), "longitude 'nan'");
  EXPECT_ERROR_WITH(parse_frame("ecef:bessel"), "unknown ellipsoid 'bessel'");
  EXPECT_ERROR_WITH(parse_frame("ecef:wgs84:x"), "too many");
  EXPECT_ERROR_WITH(parse_frame("local:wgs84"), "'local' takes no parameters");
  EXPECT_ERROR_WITH(parse_frame("lambert"), "unknown frame kind 'lambert'");
  EXPECT_ERROR_WITH(parse_frame(""), "unknown frame kind ''");
}

}  // namespace
}  // namespace georient
