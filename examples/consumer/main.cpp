// A minimal georient consumer: georeference five model points on surveyed control with a
// 7-parameter similarity (target = s * R * source + t) and print the transform and residuals.
// The control was made from a known similarity (below), so the program also checks the result
// and exits non-zero when it is not recovered.
#include <cmath>
#include <cstdio>

#include "georient/closed_form.hpp"
#include "georient/transform.hpp"
#include "georient/version.hpp"

int main() {
  using georient::Method;
  // Model points (arbitrary photogrammetric frame), one per column.
  Eigen::Matrix3Xd model(3, 5);
  model << 0.0, 10.0, 10.0, 0.0, 5.0,  //
      0.0, 0.0, 8.0, 8.0, 4.0,         //
      0.0, 0.5, 1.0, -0.5, 3.0;
  // Truth: s = 25, omega-phi-kappa = (2, -3, 130) degrees, t at UTM magnitude.
  const double deg = M_PI / 180.0;
  const georient::SimilarityTransform truth(
      25.0, georient::rotation_from_omega_phi_kappa({2.0 * deg, -3.0 * deg, 130.0 * deg}),
      Eigen::Vector3d(461594.25, 5216105.5, 426.75));
  const Eigen::Matrix3Xd control = truth.apply(model);

  georient::SolveOptions options;
  options.scale = georient::ScaleMode::kUmeyama;
  const georient::Estimate e = georient::solve(Method::kArunSvd, model, control, options);

  std::printf("georient %s consumer\n", GEORIENT_VERSION);
  std::printf("method %s, status %s\n", georient::method_name(e.method),
              georient::status_name(e.status));
  if (!e.ok()) {
    std::printf("not determined: %s\n", e.reason.c_str());
    return 1;
  }
  const georient::SimilarityTransform& s = e.similarity;
  const georient::OmegaPhiKappa opk = georient::omega_phi_kappa_from_rotation(s.rotation);
  std::printf("scale %.9f\n", s.scale);
  std::printf("omega phi kappa (deg) %.9f %.9f %.9f\n", opk.omega / deg, opk.phi / deg,
              opk.kappa / deg);
  std::printf("translation (m) %.4f %.4f %.4f\n", s.translation(0), s.translation(1),
              s.translation(2));
  const double rms = std::sqrt((control - s.apply(model)).colwise().squaredNorm().mean());
  std::printf("RMS residual (m) %.6f\n", rms);

  const bool recovered = std::abs(s.scale - truth.scale) < 1e-9 &&
                         georient::rotation_angle_between(s.rotation, truth.rotation) < 1e-9 &&
                         (s.translation - truth.translation).norm() < 1e-6 && rms < 1e-6;
  std::printf("%s\n", recovered ? "recovered the known transform" : "WRONG RESULT");
  return recovered ? 0 : 1;
}
