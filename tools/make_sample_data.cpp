// Writes sample_data/: a UAV block's model coordinates of 15 targets and their surveyed
// coordinates in WGS84 geodetic, UTM 32N and ECEF, made from a documented true transform and
// noise (sample_data/README.md states both). Deterministic: the same files on every machine
// (own uniform and Gaussian draws from std::mt19937_64, whose output the standard fixes).
//
//   make_sample_data OUTPUT_DIR [SEED]
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "georient/atomic_file.hpp"
#include "georient/geodesy.hpp"
#include "georient/transform.hpp"

namespace {

constexpr double kDeg = M_PI / 180.0;

// The truth, also written to sample_data/README.md (keep both in step).
constexpr double kOriginLat = 47.1000, kOriginLon = 8.5000, kOriginH = 430.0;  // WGS84
constexpr double kScale = 23.5;  // model unit -> metres
constexpr double kOmegaDeg = 12.5, kPhiDeg = -4.2, kKappaDeg = 131.7;
const Eigen::Vector3d kTranslation(120.0, -340.0, 25.0);        // metres, ENU at the origin
constexpr double kSurveySigmaH = 0.008, kSurveySigmaU = 0.015;  // GNSS survey, metres
constexpr double kModelSigma = 0.010;                           // model noise, metres on ground
const Eigen::Vector3d kBlunder(-0.12, 0.25, 0.0);               // added to GCP07's survey (ENU)
constexpr std::uint64_t kSampleSeed = 20261215;                 // see main()

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double gauss() {  // Box-Muller, one value per call
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  Eigen::Vector3d gauss3() {  // x, y, z drawn in that order
    Eigen::Vector3d v;
    v(0) = gauss();
    v(1) = gauss();
    v(2) = gauss();
    return v;
  }

 private:
  std::mt19937_64 rng_;
};

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::cerr << "usage: make_sample_data OUTPUT_DIR [SEED]\n";
    return 2;
  }
  const std::string dir = argv[1];
  try {
    // The seed of sample_data/: its noise draw passes the global test after snooping (a sample
    // job shows the normal case). SEED overrides it, to look at other draws.
    Draw draw(argc == 3 ? std::stoull(argv[2]) : kSampleSeed);
    const georient::LocalTangentFrame enu(kOriginLat, kOriginLon, kOriginH);
    const georient::SimilarityTransform truth(
        kScale,
        georient::rotation_from_omega_phi_kappa(
            {kOmegaDeg * kDeg, kPhiDeg * kDeg, kKappaDeg * kDeg}),
        kTranslation);
    const georient::SimilarityTransform model_from_enu = truth.inverse();

    // 12 control points on a jittered 4 x 3 grid over 900 m x 600 m, 3 check points inside;
    // heights follow a gentle slope and a hill (a quarry rim), 40 m of relief.
    std::vector<std::string> ids;
    std::vector<Eigen::Vector3d> ground;
    auto terrain = [](double e, double n) {
      return 0.02 * e - 0.015 * n +
             25.0 * std::exp(-((e - 150) * (e - 150) + (n + 80) * (n + 80)) / 6e4);
    };
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 4; ++col) {
        const double e = -450.0 + 300.0 * col + 40.0 * (draw.uniform() - 0.5);
        const double n = -300.0 + 300.0 * row + 40.0 * (draw.uniform() - 0.5);
        char id[16];
        std::snprintf(id, sizeof id, "GCP%02d", row * 4 + col + 1);
        ids.emplace_back(id);
        ground.emplace_back(e, n, terrain(e, n) + 2.0 * draw.uniform());
      }
    }
    const double check[3][2] = {{-160.0, -130.0}, {210.0, 40.0}, {-20.0, 190.0}};
    for (int k = 0; k < 3; ++k) {
      ids.push_back("CP" + std::to_string(k + 1));
      ground.emplace_back(check[k][0], check[k][1], terrain(check[k][0], check[k][1]) + 1.5);
    }

    const georient::Frame utm = georient::Frame::utm(32, true);
    const georient::Frame geodetic = georient::Frame::geodetic();
    std::ostringstream model, geo, grid, ecef;
    const char* header =
        "# Sample UAV block, made by tools/make_sample_data.cpp; truth in sample_data/README.md\n";
    model << header
          << "# model coordinates (arbitrary photogrammetric frame, model units) and their sigma\n"
          << "id,x,y,z,sigma\n";
    geo << header << "# WGS84 geodetic: latitude, longitude (degrees), ellipsoidal height (m);\n"
        << "# sigmas in metres (north, east, up)\nid,lat,lon,h,slat,slon,sh\n";
    grid << header << "# UTM zone 32N on WGS84: easting, northing, ellipsoidal height (m)\n"
         << "id,e,n,h,se,sn,su\n";
    ecef << header << "# WGS84 ECEF (m)\nid,x,y,z\n";
    for (std::size_t i = 0; i < ids.size(); ++i) {
      // One draw per statement: the order of function arguments is unspecified in C++
      // (Vector3d(gauss(), gauss(), gauss()) differs between GCC and Clang).
      const Eigen::Vector3d m_noise = draw.gauss3();
      const Eigen::Vector3d m = model_from_enu * (ground[i] + kModelSigma * m_noise);
      const Eigen::Vector3d s_noise = draw.gauss3();
      Eigen::Vector3d surveyed =
          ground[i] + Eigen::Vector3d(kSurveySigmaH * s_noise(0), kSurveySigmaH * s_noise(1),
                                      kSurveySigmaU * s_noise(2));
      if (ids[i] == "GCP07") surveyed += kBlunder;
      const Eigen::Vector3d x = enu.ecef_from_enu(surveyed);
      const Eigen::Vector3d llh = georient::from_ecef(geodetic, x);
      const Eigen::Vector3d enh = georient::from_ecef(utm, x);
      model << ids[i] << ',' << fixed(m(0), 6) << ',' << fixed(m(1), 6) << ',' << fixed(m(2), 6)
            << ',' << fixed(kModelSigma / kScale, 7) << '\n';
      geo << ids[i] << ',' << fixed(llh(0), 10) << ',' << fixed(llh(1), 10) << ','
          << fixed(llh(2), 4) << ',' << kSurveySigmaH << ',' << kSurveySigmaH << ','
          << kSurveySigmaU << '\n';
      grid << ids[i] << ',' << fixed(enh(0), 4) << ',' << fixed(enh(1), 4) << ','
           << fixed(enh(2), 4) << ',' << kSurveySigmaH << ',' << kSurveySigmaH << ','
           << kSurveySigmaU << '\n';
      ecef << ids[i] << ',' << fixed(x(0), 4) << ',' << fixed(x(1), 4) << ',' << fixed(x(2), 4)
           << '\n';
    }
    // A small model point cloud (terrain seen by the block) for `georient apply`.
    std::ostringstream cloud;
    const int n_cloud = 400;
    cloud << "ply\nformat ascii 1.0\ncomment sample model cloud, tools/make_sample_data.cpp\n"
          << "element vertex " << n_cloud << "\nproperty double x\nproperty double y\n"
          << "property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
          << "end_header\n";
    for (int k = 0; k < n_cloud; ++k) {
      const double e = -450.0 + 900.0 * draw.uniform(), n = -300.0 + 600.0 * draw.uniform();
      const double u = terrain(e, n);
      const Eigen::Vector3d m = model_from_enu * Eigen::Vector3d(e, n, u);
      const int shade = 60 + static_cast<int>(std::lround(4.0 * (u + 20.0)));
      cloud << fixed(m(0), 6) << ' ' << fixed(m(1), 6) << ' ' << fixed(m(2), 6) << ' '
            << std::min(shade, 255) << ' ' << std::min(shade + 20, 255) << ' ' << 90 << '\n';
    }
    georient::write_file_atomically(dir + "/model.csv", model.str());
    georient::write_file_atomically(dir + "/control_geodetic.csv", geo.str());
    georient::write_file_atomically(dir + "/control_utm32n.csv", grid.str());
    georient::write_file_atomically(dir + "/control_ecef.csv", ecef.str());
    georient::write_file_atomically(dir + "/model_cloud.ply", cloud.str());
  } catch (const std::exception& e) {
    std::cerr << "make_sample_data: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
