// Makovetskii, Voronin, Voronin, Makovetskaya (2022), §7: convergence rate of point-to-point ICP
// with the exact SO(3) closed form (PtP_es = Method::kExactSO3, [M] §6.6) against the projection
// of the affine solution onto SO(3) (PtP_pr = Method::kAffineProjectedSO3, [M] §6.7).
//
// Clouds: the xyz files given with --clouds (columns x y z [nx ny nz ...], only x y z are used),
// subsampled to --points (1024) by farthest-point sampling started at the file's first point
// (deterministic, no random numbers), then centred on their centroid and scaled so the farthest
// point is at distance 1 (a centred unit sphere).
// Trial: rotation by the fixed angle about a uniformly random axis, translation components
// U(0, 1); Q = R P + t; ICP registers P (source) onto Q (target) from the identity. Both methods
// get the same trials. Converged means: the ICP result's rotation is within --rot-tol (1e-3) rad
// of R (geodesic angle) and its translation within --trans-tol (1e-3, unit-sphere units) of t.
//
// Output CSV columns:
//   cloud,angle_deg,method,trials,converged,rate,mean_iterations,max_iteration_stops,failures
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>

#include "experiment_common.hpp"
#include "georient/error.hpp"
#include "georient/icp.hpp"

using namespace georient;
using georient::bench::Args;

namespace {

// Reads the first three columns of a whitespace-separated file; names file:line on error.
Eigen::Matrix3Xd read_xyz(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  std::vector<double> xyz;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    std::istringstream fields(line);
    double v[3];
    for (int k = 0; k < 3; ++k) {
      if (!(fields >> v[k])) {
        throw Error(path + ":" + std::to_string(number) + ": column " + std::to_string(k + 1) +
                    ": not a number");
      }
      xyz.push_back(v[k]);
    }
  }
  const auto n = static_cast<Eigen::Index>(xyz.size() / 3);
  if (n == 0) throw Error(path + ": no points");
  return Eigen::Map<const Eigen::Matrix3Xd>(xyz.data(), 3, n);
}

// Farthest-point sampling: repeatedly takes the point farthest from those already taken.
Eigen::Matrix3Xd farthest_point_sample(const Eigen::Matrix3Xd& cloud, Eigen::Index k) {
  const Eigen::Index n = cloud.cols();
  if (k >= n) return cloud;
  Eigen::Matrix3Xd out(3, k);
  Eigen::VectorXd nearest = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  Eigen::Index next = 0;
  for (Eigen::Index j = 0; j < k; ++j) {
    out.col(j) = cloud.col(next);
    Eigen::Index far = 0;
    double far_d = -1.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      nearest(i) = std::min(nearest(i), (cloud.col(i) - cloud.col(next)).squaredNorm());
      if (nearest(i) > far_d) {
        far_d = nearest(i);
        far = i;
      }
    }
    next = far;
  }
  return out;
}

Eigen::Matrix3Xd unit_sphere(Eigen::Matrix3Xd p) {
  const Eigen::Vector3d centroid = p.rowwise().mean();
  p.colwise() -= centroid;
  p /= p.colwise().norm().maxCoeff();
  return p;
}

std::string stem(const std::string& path) {
  std::string s = path.substr(path.find_last_of('/') + 1);
  return s.substr(0, s.find('.'));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string usage =
      "makovetskii_icp --clouds bunny.xyz,armadillo_low.xyz [--trials 100] [--angles 0,10,...,90]\n"
      "                [--points 1024] [--max-iterations 100] [--rot-tol 1e-3] [--trans-tol 1e-3]\n"
      "                [--seed 2022] [--out icp.csv]\n";
  const Args args(argc, argv,
                  {{"clouds", ""},
                   {"trials", "100"},
                   {"angles", "0,10,20,30,40,50,60,70,80,90"},
                   {"points", "1024"},
                   {"max-iterations", "100"},
                   {"rot-tol", "1e-3"},
                   {"trans-tol", "1e-3"},
                   {"seed", "2022"},
                   {"out", "-"}},
                  usage);
  std::vector<std::string> paths;
  {
    std::stringstream in(args.str("clouds"));
    std::string item;
    while (std::getline(in, item, ',')) paths.push_back(item);
  }
  if (paths.empty()) {
    std::cerr << "no --clouds given\n" << usage;
    return 2;
  }
  const long trials = args.integer("trials");
  const double rot_tol = args.num("rot-tol"), trans_tol = args.num("trans-tol");
  const Method methods[2] = {Method::kExactSO3, Method::kAffineProjectedSO3};
  const char* labels[2] = {"PtP_es", "PtP_pr"};
  IcpOptions options;
  options.max_iterations = static_cast<int>(args.integer("max-iterations"));

  std::ofstream file;
  if (args.str("out") != "-") file.open(args.str("out"));
  std::ostream& out = args.str("out") == "-" ? std::cout : file;
  out << "cloud,angle_deg,method,trials,converged,rate,mean_iterations,max_iteration_stops,"
         "failures\n";
  out << std::setprecision(6);

  const auto start = std::chrono::steady_clock::now();
  try {
    for (const std::string& path : paths) {
      const Eigen::Matrix3Xd cloud =
          unit_sphere(farthest_point_sample(read_xyz(path), args.integer("points")));
      std::mt19937_64 rng(static_cast<std::uint64_t>(args.integer("seed")));
      std::uniform_real_distribution<double> u01(0.0, 1.0);
      for (double angle_deg : args.list("angles")) {
        long converged[2] = {0, 0}, max_stops[2] = {0, 0}, failures[2] = {0, 0};
        double iterations[2] = {0, 0};
        for (long trial = 0; trial < trials; ++trial) {
          const Eigen::Matrix3d r =
              Eigen::AngleAxisd(angle_deg * 3.14159265358979323846 / 180.0, bench::random_axis(rng))
                  .toRotationMatrix();
          const Eigen::Vector3d t(u01(rng), u01(rng), u01(rng));
          const IcpTarget target(Eigen::Matrix3Xd((r * cloud).colwise() + t));
          for (int k = 0; k < 2; ++k) {
            options.method = methods[k];
            const IcpResult result = target.align(cloud, options);
            iterations[k] += result.iterations;
            if (result.status == IcpStatus::kMaxIterations) ++max_stops[k];
            // A max-iterations stop still holds solves: judged by its accuracy, as converged ones.
            if ((!result.ok() && result.status != IcpStatus::kMaxIterations) ||
                !result.similarity) {
              ++failures[k];
              continue;
            }
            if (rotation_angle_between(result.similarity->rotation, r) < rot_tol &&
                (result.similarity->translation - t).norm() < trans_tol) {
              ++converged[k];
            }
          }
        }
        for (int k = 0; k < 2; ++k) {
          out << stem(path) << ',' << angle_deg << ',' << labels[k] << ',' << trials << ','
              << converged[k] << ',' << static_cast<double>(converged[k]) / trials << ','
              << iterations[k] / trials << ',' << max_stops[k] << ',' << failures[k] << '\n';
        }
        out.flush();
      }
    }
  } catch (const Error& e) {
    std::cerr << "ERROR: " << e.what() << "\n";
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "makovetskii_icp: " << seconds << " s\n";
  return 0;
}
