// Lorusso, Eggert, Fisher (BMVC 1995), §3.1 "The accuracy experiment", for every orthogonal
// closed form of georient.
//
// Per trial (100 per size and noise level in the paper): N new points m_i uniform in the 2x2x2
// cube about the origin; a uniformly random unit quaternion q (rotation R) and a translation T
// with components U[-10, 10]; d_i = R (m_i + v_i) + T with v_i isotropic Gaussian noise of
// standard deviation sigma, added *before* transforming, as the paper says. Every method solves
// the same trial. Recorded per (sigma, N, method): mean and max of ||T_hat - T|| and of
// ||q_hat - q|| (q_hat sign-aligned to q), and how many trials the method answered (a usable
// status with det R = +1).
//
// Output: CSV on stdout (or --out FILE). Columns:
//   sigma,n,method,trials,answered,reflections,mean_t_err,mean_q_err,max_t_err,max_q_err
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
      "lorusso_accuracy [--trials 100] [--sizes 4,5,...,10000] [--sigmas 0,1e-3,1e-2,1e-1]\n"
      "                 [--seed 1995] [--out accuracy.csv]\n";
  const Args args(argc, argv,
                  {{"trials", "100"},
                   {"sizes", "4,5,6,8,10,15,20,30,50,100,200,500,1000,2000,5000,10000"},
                   {"sigmas", "0,1e-3,1e-2,1e-1"},
                   {"seed", "1995"},
                   {"out", "-"}},
                  usage);
  const long trials = args.integer("trials");
  const std::vector<Method> methods = bench::orthogonal_methods();

  std::ofstream file;
  if (args.str("out") != "-") file.open(args.str("out"));
  std::ostream& out = args.str("out") == "-" ? std::cout : file;
  out << "sigma,n,method,trials,answered,reflections,mean_t_err,mean_q_err,max_t_err,max_q_err\n";
  out << std::setprecision(6);

  const auto start = std::chrono::steady_clock::now();
  std::mt19937_64 rng(static_cast<std::uint64_t>(args.integer("seed")));
  for (double sigma : args.list("sigmas")) {
    for (double size : args.list("sizes")) {
      const auto n = static_cast<Eigen::Index>(size);
      struct Acc {
        long answered = 0, reflections = 0;
        double sum_t = 0, sum_q = 0, max_t = 0, max_q = 0;
      };
      std::vector<Acc> acc(methods.size());
      std::uniform_real_distribution<double> ut(-10.0, 10.0);
      for (long trial = 0; trial < trials; ++trial) {
        const Eigen::Matrix3Xd m = bench::cube_points(n, Eigen::Vector3d::Ones(), rng);
        const Eigen::Quaterniond q = bench::random_quaternion(rng);
        const Eigen::Vector3d t(ut(rng), ut(rng), ut(rng));
        Eigen::Matrix3Xd noisy = m;
        bench::add_noise(noisy, Eigen::Vector3d::Constant(sigma), rng);
        const Eigen::Matrix3Xd d = (q.toRotationMatrix() * noisy).colwise() + t;
        for (std::size_t k = 0; k < methods.size(); ++k) {
          const Estimate e = solve(methods[k], m, d);
          if (!e.ok()) continue;
          if (e.similarity.rotation.determinant() < 0) {
            ++acc[k].reflections;  // an O(3) answer: no quaternion to compare
            continue;
          }
          const double et = (e.similarity.translation - t).norm();
          const double eq =
              bench::quaternion_error(Eigen::Quaterniond(e.similarity.rotation).normalized(), q);
          Acc& a = acc[k];
          ++a.answered;
          a.sum_t += et;
          a.sum_q += eq;
          a.max_t = std::max(a.max_t, et);
          a.max_q = std::max(a.max_q, eq);
        }
      }
      for (std::size_t k = 0; k < methods.size(); ++k) {
        const Acc& a = acc[k];
        const double nan = std::numeric_limits<double>::quiet_NaN();
        out << sigma << ',' << n << ',' << method_name(methods[k]) << ',' << trials << ','
            << a.answered << ',' << a.reflections << ','
            << (a.answered ? a.sum_t / a.answered : nan) << ','
            << (a.answered ? a.sum_q / a.answered : nan) << ',' << a.max_t << ',' << a.max_q
            << '\n';
      }
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "lorusso_accuracy: " << seconds << " s\n";
  return 0;
}
