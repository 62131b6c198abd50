// Lorusso, Eggert, Fisher (BMVC 1995), §3.2 "The stability experiments", for every closed form
// of georient (the affine ones included).
//
// Sequences of data sets whose volume shrinks from the 2x2x2 cube towards
//   plane: z extent divided by the degeneracy ratio r (the X-Y plane),
//   line:  x and y extents divided by r (the Z axis),
//   point: all extents divided by r (the origin).
// Per trial: N points m_i uniform in the shrunk box, a uniformly random rotation, translation
// U[-10, 10]^3, Gaussian noise added before transforming (d_i = R (m_i + v_i) + T), either
//   isotropic:   sd sigma on every axis, or
//   anisotropic: sd sigma * (extent of the axis / 1), i.e. shrinking with the volume in the
//                degenerate directions (the paper's "reduced proportional to the changing
//                volume's dimensions").
// Error criterion (the paper's): RMS distance between a control set of 100 points uniform in the
// 2x2x2 cube moved by the true and by the estimated transform. We also record the RMS residual of
// the data themselves, ||T_hat(m_i) - d_i||, which is the quantity that tends to sqrt(3) sigma
// (isotropic) and sqrt(2) sigma (anisotropic) for large N.
//
// georient refuses degenerate data with a status (planar / collinear / coincident): `answered`
// counts the trials with a usable status and the error columns average over those only;
// `refusal` names the most frequent refusing status.
//
// Output CSV columns:
//   kind,noise,sigma,n,ratio,method,trials,answered,refusal,mean_control_rms,median_control_rms,
//   max_control_rms,mean_residual_rms
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>

#include "experiment_common.hpp"
#include "georient/closed_form.hpp"

using namespace georient;
using georient::bench::Args;

int main(int argc, char** argv) {
  const std::string usage =
      "lorusso_stability [--trials 20] [--sizes 10,100,1000] [--sigmas 0,1e-3,1e-2]\n"
      "                  [--max-log-ratio 12] [--steps-per-decade 2] [--kinds plane,line,point]\n"
      "                  [--seed 1995] [--out stability.csv]\n";
  const Args args(argc, argv,
                  {{"trials", "20"},
                   {"sizes", "10,100,1000"},
                   {"sigmas", "0,1e-3,1e-2"},
                   {"max-log-ratio", "12"},
                   {"steps-per-decade", "2"},
                   {"kinds", "plane,line,point"},
                   {"seed", "1995"},
                   {"out", "-"}},
                  usage);
  const long trials = args.integer("trials");
  const std::vector<Method>& methods = all_methods();
  const int steps = static_cast<int>(args.num("max-log-ratio") * args.num("steps-per-decade"));

  std::vector<std::string> kinds;
  {
    std::stringstream in(args.str("kinds"));
    std::string item;
    while (std::getline(in, item, ',')) kinds.push_back(item);
  }

  std::ofstream file;
  if (args.str("out") != "-") file.open(args.str("out"));
  std::ostream& out = args.str("out") == "-" ? std::cout : file;
  out << "kind,noise,sigma,n,ratio,method,trials,answered,refusal,mean_control_rms,"
         "median_control_rms,max_control_rms,mean_residual_rms\n";
  out << std::setprecision(6);

  const auto start = std::chrono::steady_clock::now();
  std::mt19937_64 rng(static_cast<std::uint64_t>(args.integer("seed")));
  std::uniform_real_distribution<double> ut(-10.0, 10.0);
  for (const std::string& kind : kinds) {
    if (kind != "plane" && kind != "line" && kind != "point") {
      std::cerr << "unknown kind " << kind << "\n";
      return 2;
    }
    for (double sigma : args.list("sigmas")) {
      // With sigma = 0 both noise models are the same data: run it once.
      for (const std::string noise : {"isotropic", "anisotropic"}) {
        if (sigma == 0.0 && noise == std::string("anisotropic")) continue;
        for (double size : args.list("sizes")) {
          const auto n = static_cast<Eigen::Index>(size);
          for (int step = 0; step <= steps; ++step) {
            const double ratio = std::pow(10.0, step / args.num("steps-per-decade"));
            Eigen::Vector3d scale = Eigen::Vector3d::Ones();
            if (kind == "plane") scale(2) = 1.0 / ratio;
            if (kind == "line") scale.head<2>().setConstant(1.0 / ratio);
            if (kind == "point") scale.setConstant(1.0 / ratio);
            const Eigen::Vector3d noise_sd = noise == std::string("isotropic")
                                                 ? Eigen::Vector3d::Constant(sigma)
                                                 : Eigen::Vector3d(sigma * scale);

            std::vector<std::vector<double>> control(methods.size());
            std::vector<double> residual_sum(methods.size(), 0.0);
            std::vector<std::map<std::string, int>> refusals(methods.size());
            for (long trial = 0; trial < trials; ++trial) {
              const Eigen::Matrix3Xd m = bench::cube_points(n, scale, rng);
              const Eigen::Matrix3d r = bench::random_quaternion(rng).toRotationMatrix();
              const Eigen::Vector3d t(ut(rng), ut(rng), ut(rng));
              Eigen::Matrix3Xd noisy = m;
              bench::add_noise(noisy, noise_sd, rng);
              const Eigen::Matrix3Xd d = (r * noisy).colwise() + t;
              const Eigen::Matrix3Xd c = bench::cube_points(100, Eigen::Vector3d::Ones(), rng);
              const Eigen::Matrix3Xd c_true = (r * c).colwise() + t;
              for (std::size_t k = 0; k < methods.size(); ++k) {
                const Estimate e = solve(methods[k], m, d);
                if (!e.ok()) {
                  ++refusals[k][status_name(e.status)];
                  continue;
                }
                const Eigen::Matrix3Xd c_hat = e.affine.apply(c);
                control[k].push_back(std::sqrt((c_hat - c_true).squaredNorm() / 100.0));
                residual_sum[k] +=
                    std::sqrt((e.affine.apply(m) - d).squaredNorm() / static_cast<double>(n));
              }
            }
            for (std::size_t k = 0; k < methods.size(); ++k) {
              std::vector<double>& v = control[k];
              const double nan = std::numeric_limits<double>::quiet_NaN();
              double mean = nan, median = nan, max = nan, res = nan;
              if (!v.empty()) {
                double sum = 0;
                for (double x : v) sum += x;
                mean = sum / static_cast<double>(v.size());
                std::sort(v.begin(), v.end());
                median = v[v.size() / 2];
                max = v.back();
                res = residual_sum[k] / static_cast<double>(v.size());
              }
              std::string refusal = "none";
              int most = 0;
              for (const auto& [name, count] : refusals[k]) {
                if (count > most) {
                  most = count;
                  refusal = name;
                }
              }
              out << kind << ',' << noise << ',' << sigma << ',' << n << ',' << ratio << ','
                  << method_name(methods[k]) << ',' << trials << ',' << v.size() << ',' << refusal
                  << ',' << mean << ',' << median << ',' << max << ',' << res << '\n';
            }
          }
        }
      }
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "lorusso_stability: " << seconds << " s\n";
  return 0;
}
