// Tests of georient/helmert.hpp, including a comparison with PROJ's own `cct` program.
#include "georient/helmert.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>  // NOLINT(modernize-deprecated-headers): POSIX mkstemp is declared here
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "georient/error.hpp"

namespace georient {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

using HC = HelmertConvention;

SimilarityTransform make_transform(double rx_rad, double ry_rad, double rz_rad) {
  // A rotation that is not of the form Rx Ry Rz with these angles in any simple way: rotate about
  // an oblique axis, then compose with the three elementary rotations.
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(rz_rad, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(ry_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rx_rad, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return SimilarityTransform(1.0 + 3.5e-6, r, Eigen::Vector3d(101.25, -48.5, 20.125));
}

std::vector<Eigen::Vector3d> ecef_points() {
  // Points on or near the WGS84 ellipsoid (Zurich, Sydney, Quito, the North Pole, 400 km up).
  return {{4282079.0, 635865.0, 4652254.0},
          {-4646427.0, 2553207.0, -3534410.0},
          {1272867.0, -6252772.0, -23832.0},
          {0.0, 0.0, 6356752.3},
          {6778137.0, 0.0, 0.0}};
}

TEST(HelmertTest, PositionVectorMatrixIsRxRyRz) {
  // Known answer from the definition (PROJ build_rot_matrix transposed): a pure +90 degree rz in
  // position_vector convention rotates the x axis onto the y axis.
  const Eigen::Matrix3d r = helmert_rotation_exact(0, 0, 324000.0, HC::kPositionVector);
  EXPECT_NEAR((r * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  // coordinate_frame with the same angle rotates the other way.
  const Eigen::Matrix3d c = helmert_rotation_exact(0, 0, 324000.0, HC::kCoordinateFrame);
  EXPECT_NEAR((c * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-15);
  // General angles: R_pv = Rx Ry Rz, R_cf = R_pv^T.
  const double a = 1000.0, b = -2000.0, g = 3000.0;
  const Eigen::Matrix3d expected =
      (Eigen::AngleAxisd(a / kArcsecondsPerRadian, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(b / kArcsecondsPerRadian, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(g / kArcsecondsPerRadian, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  EXPECT_LT((helmert_rotation_exact(a, b, g, HC::kPositionVector) - expected).cwiseAbs().maxCoeff(),
            1e-15);
  EXPECT_LT((helmert_rotation_exact(a, b, g, HC::kCoordinateFrame) - expected.transpose())
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
}

TEST(HelmertTest, RoundTripBothConventions) {
  for (const double angle : {5.0 / 3600.0 * kDeg, 2.0 * kDeg, 60.0 * kDeg}) {
    const SimilarityTransform t = make_transform(angle, -0.7 * angle, 1.3 * angle);
    for (const HC c : {HC::kPositionVector, HC::kCoordinateFrame}) {
      const HelmertParameters p = helmert_from_transform(t, c);
      const SimilarityTransform back = transform_from_helmert(p);
      EXPECT_LT((back.rotation - t.rotation).cwiseAbs().maxCoeff(), 1e-15) << angle;
      EXPECT_NEAR(back.scale, t.scale, 1e-15);
      EXPECT_EQ(back.translation, t.translation);
      for (const auto& x : ecef_points()) EXPECT_LT(((back * x) - (t * x)).norm(), 1e-8);
    }
  }
}

TEST(HelmertTest, ConventionsNegateAnglesToFirstOrderOnly) {
  // 5 arc-seconds: the angles of the two conventions are negatives up to products of two angles,
  // (5" * 5") / 206265" = 1.2e-4" -- 3 mm at the Earth's radius, so not negligible for geodesy.
  const SimilarityTransform small =
      make_transform(5.0 / 648000.0 * kPi, 4.0 / 648000.0 * kPi, -3.0 / 648000.0 * kPi);
  const HelmertParameters pv = helmert_from_transform(small, HC::kPositionVector);
  const HelmertParameters cf = helmert_from_transform(small, HC::kCoordinateFrame);
  const double small_diff =
      std::max({std::abs(pv.rx + cf.rx), std::abs(pv.ry + cf.ry), std::abs(pv.rz + cf.rz)});
  std::printf("5-arc-second rotation: max |r_pv + r_cf| = %.3g arc-seconds\n", small_diff);
  EXPECT_LT(small_diff, 2.5e-4);
  EXPECT_GT(small_diff, 1e-6);
  EXPECT_NEAR(pv.rx, 5.0, 1e-3);  // first-order: the elementary angles themselves
  EXPECT_NEAR(pv.s, 3.5, 1e-9);
  // 2 degrees: (2 deg)^2 in radians is 1.2e-3 rad, about 250 arc-seconds.
  const SimilarityTransform big = make_transform(2.0 * kDeg, 1.5 * kDeg, -1.0 * kDeg);
  const HelmertParameters pv2 = helmert_from_transform(big, HC::kPositionVector);
  const HelmertParameters cf2 = helmert_from_transform(big, HC::kCoordinateFrame);
  const double diff =
      std::max({std::abs(pv2.rx + cf2.rx), std::abs(pv2.ry + cf2.ry), std::abs(pv2.rz + cf2.rz)});
  std::printf("2-degree rotation: max |r_pv + r_cf| = %.3g arc-seconds\n", diff);
  EXPECT_GT(diff, 50.0);  // flipping signs would be wrong by minutes of arc
}

TEST(HelmertTest, SmallAngleMatchesExactToSecondOrder) {
  HelmertParameters p;
  p.rx = 5.0;
  p.ry = -3.0;
  p.rz = 4.0;
  p.s = 1.0;
  for (const HC c : {HC::kPositionVector, HC::kCoordinateFrame}) {
    p.convention = c;
    const AffineTransform approx = transform_from_helmert_small_angle(p);
    const SimilarityTransform exact = transform_from_helmert(p);
    // Second-order term: |r|^2 / 2 with |r| = sqrt(50)" = 3.4e-5 rad -> 5.9e-10.
    const double d = (approx.linear - exact.linear()).cwiseAbs().maxCoeff();
    EXPECT_LT(d, 1e-9);
    EXPECT_GT(d, 1e-11);
  }
}

TEST(HelmertTest, RejectsReflectionAndBadScale) {
  SimilarityTransform t;
  t.rotation = Eigen::Vector3d(1, 1, -1).asDiagonal();
  EXPECT_THROW(helmert_from_transform(t, HC::kPositionVector), Error);
  t.rotation.setIdentity();
  t.scale = 0.0;
  EXPECT_THROW(helmert_from_transform(t, HC::kPositionVector), Error);
  t.scale = std::nan("");
  EXPECT_THROW(helmert_from_transform(t, HC::kPositionVector), Error);
}

TEST(HelmertTest, ProjStringRoundTripsEveryDigit) {
  HelmertParameters p;
  p.tx = 0.1;
  p.ty = -123.456789012345678;
  p.tz = 1.0 / 3.0;
  p.rx = 1.0 / 7.0;
  p.ry = -2.5;
  p.rz = 7200.000000000001;
  p.s = -0.0123456789;
  p.convention = HC::kCoordinateFrame;
  const std::string s = proj_helmert_string(p);
  EXPECT_THAT(s, ::testing::StartsWith("+proj=helmert +x=0.1 +y="));
  EXPECT_THAT(s, ::testing::EndsWith(" +convention=coordinate_frame +exact"));
  auto value = [&](const std::string& key) {
    const auto pos = s.find(" +" + key + "=");
    return std::strtod(s.c_str() + pos + key.size() + 3, nullptr);
  };
  EXPECT_EQ(value("y"), p.ty);
  EXPECT_EQ(value("z"), p.tz);
  EXPECT_EQ(value("rx"), p.rx);
  EXPECT_EQ(value("rz"), p.rz);
  EXPECT_EQ(value("s"), p.s);
}

// Runs PROJ's cct on `points` with the given operation; returns the transformed points.
std::vector<Eigen::Vector3d> run_cct(const std::string& operation,
                                     const std::vector<Eigen::Vector3d>& points) {
  std::string input = (std::filesystem::temp_directory_path() / "georient_cct_XXXXXX").string();
  const int fd = mkstemp(input.data());
  EXPECT_GE(fd, 0);
  close(fd);
  {
    std::ofstream out(input);
    out.precision(17);
    for (const auto& p : points) out << p.x() << " " << p.y() << " " << p.z() << " 0\n";
  }
  const std::string command = "/usr/bin/cct -d 10 " + operation + " " + input + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  EXPECT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (pipe != nullptr && fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  std::remove(input.c_str());
  EXPECT_EQ(status, 0) << command << "\n" << output;
  std::vector<Eigen::Vector3d> result;
  std::istringstream lines(output);
  double x, y, z, t;
  while (lines >> x >> y >> z >> t) result.emplace_back(x, y, z);
  EXPECT_EQ(result.size(), points.size()) << command << "\n" << output;
  return result;
}

TEST(HelmertTest, AgreesWithProjCct) {
  if (access("/usr/bin/cct", X_OK) != 0) GTEST_SKIP() << "/usr/bin/cct (proj-bin) not installed";
  const auto points = ecef_points();
  struct Case {
    const char* name;
    SimilarityTransform t;
  };
  const double arcsec = kPi / 648000.0;
  const std::vector<Case> cases = {
      {"5 arc-seconds", make_transform(5.0 * arcsec, -4.0 * arcsec, 3.0 * arcsec)},
      {"2 degrees", make_transform(2.0 * kDeg, -1.5 * kDeg, 1.0 * kDeg)},
      {"rz only 2 degrees", make_transform(0.0, 0.0, 2.0 * kDeg)}};
  for (const auto& c : cases) {
    for (const HC conv : {HC::kPositionVector, HC::kCoordinateFrame}) {
      const HelmertParameters p = helmert_from_transform(c.t, conv);
      const std::string op = proj_helmert_string(p);
      const auto proj = run_cct(op, points);
      ASSERT_EQ(proj.size(), points.size());
      double worst = 0.0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        worst = std::max(worst, (proj[i] - c.t * points[i]).norm());
      }
      std::printf("%s, %s: max |PROJ - georient| = %.3g m\n", c.name, helmert_convention_name(conv),
                  worst);
      EXPECT_LT(worst, 1e-6) << c.name << " " << op;
    }
  }
}

TEST(HelmertTest, SmallAngleAgreesWithProjDefault) {
  if (access("/usr/bin/cct", X_OK) != 0) GTEST_SKIP() << "/usr/bin/cct (proj-bin) not installed";
  const auto points = ecef_points();
  HelmertParameters p;
  p.tx = -446.448;  // the OSGB36 -> WGS84 parameter set as published (position vector)
  p.ty = 125.157;
  p.tz = -542.060;
  p.rx = -0.1502;
  p.ry = -0.2470;
  p.rz = -0.8421;
  p.s = 20.4894;
  for (const HC conv : {HC::kPositionVector, HC::kCoordinateFrame}) {
    p.convention = conv;
    std::string op = proj_helmert_string(p);
    op.erase(op.size() - std::string(" +exact").size());
    const auto proj = run_cct(op, points);
    ASSERT_EQ(proj.size(), points.size());
    const AffineTransform ours = transform_from_helmert_small_angle(p);
    for (std::size_t i = 0; i < points.size(); ++i) {
      EXPECT_LT((proj[i] - ours * points[i]).norm(), 1e-6) << op;
    }
  }
}

}  // namespace
}  // namespace georient
