// georient: the one statistics pass shared by every closed-form solver.
//
// For corresponding points p_i (source) and q_i (target) with weights w_i >= 0 it forms, in one
// pass over the data, with no copy and no allocation:
//
//     W  = sum w_i                                   weight sum
//     p̄  = sum w_i p_i / W,  q̄ = sum w_i q_i / W     weighted centroids
//     M  = sum w_i (q_i - q̄)(p_i - p̄)^T             cross-covariance, target x source^T
//     Sp = sum w_i (p_i - p̄)(p_i - p̄)^T             source scatter (P'P'^t of Makovetskii eq. 23)
//     Sq = sum w_i (q_i - q̄)(q_i - q̄)^T             target scatter
//
// M is Makovetskii et al.'s matrix of eq. (11) (M = Q'P'^t), the transpose of Lorusso et al.'s
// correlation matrix H of eq. (2). Every orthogonal solver maximises <R, M> (Makovetskii eq. 12).
//
// Precision: survey coordinates are large (UTM ~1e6 m, ECEF ~6.4e6 m) while a block spans a few
// hundred metres. Every point is first shifted by a reference point (the first point with positive
// weight), so the products are of numbers of the size of the block, not of the coordinates; the
// centred sums are then recovered from the shifted sums. With the reference inside the data the
// offset of the centroid is at most the extent of the block, so the recovery loses at most a factor
// (extent / spread)^2 of one ulp, whatever the magnitude of the coordinates. The unit-weight sums
// are blocked: 256 points into fresh accumulators (into each lane of one, in the AVX-512 loop),
// 256 such blocks into a running sum, only those into the totals, so no running sum adds more
// than 256 terms and the rounding of a 1e6-point pass stays at a few hundred ulp.
//
// Loops: the weighted pass is a plain scalar loop (a zero weight must skip its point exactly).
// With unit weights the loop is picked at run time by CPU check (the build itself stays
// portable; detail::MomentsKernel): AVX-512F (eight points per step) from 96 points on, AVX2 +
// FMA (one point per step; up to 256 points it finalises the sums in its registers) below that
// and for arrays with an outer stride other than 3, else a portable two-lane loop. From 2^18
// points (arrays in main memory) the faster of the AVX-512 and AVX2 loops as measured once on
// this machine (detail::moments_calibration()): the instruction set alone does not say which. All
// give the sums of the scalar reference loop (detail::MomentsKernel::kScalar) to rounding; the
// tests check that, and docs/PERFORMANCE.md has their measured times. Layer: core (target
// georient_core, sources in lib/src/core/; docs/ARCHITECTURE.md).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string_view>

#include "georient/names.hpp"

namespace georient {

/// Sums of one pass over corresponding points; see the file comment for the definitions.
struct PointMoments {
  Eigen::Index num_points = 0;  ///< points with a positive weight
  double weight_sum = 0.0;      ///< W
  bool finite = true;           ///< false if any coordinate or weight was NaN or infinite

  /// The shift applied before any product: the first point with positive weight.
  Eigen::Vector3d source_reference = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_reference = Eigen::Vector3d::Zero();

  /// Raw sums of the shifted coordinates p~ = p - source_reference, q~ = q - target_reference:
  /// sum w p~, sum w q~, sum w q~ p~^T, sum w p~ p~^T, sum w q~ q~^T. (The dual quaternion solver
  /// works on these, as Walker et al. do on uncentred data.)
  Eigen::Vector3d shifted_source_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d shifted_target_sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d shifted_cross = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d shifted_source_scatter = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d shifted_target_scatter = Eigen::Matrix3d::Zero();

  /// Centred quantities (valid when weight_sum > 0).
  Eigen::Vector3d source_centroid = Eigen::Vector3d::Zero();   ///< p̄
  Eigen::Vector3d target_centroid = Eigen::Vector3d::Zero();   ///< q̄
  Eigen::Matrix3d cross_covariance = Eigen::Matrix3d::Zero();  ///< M = sum w q' p'^T
  Eigen::Matrix3d source_scatter = Eigen::Matrix3d::Zero();    ///< Sp = sum w p' p'^T
  Eigen::Matrix3d target_scatter = Eigen::Matrix3d::Zero();    ///< Sq = sum w q' q'^T
};

/// One pass with unit weights. `source` and `target` hold one point per column and must have the
/// same number of columns (else georient::Error).
PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target);

/// One pass with per-point weights (same length as the point arrays, each >= 0; a negative weight
/// throws georient::Error). A zero weight removes the point exactly; an integer weight k is the
/// same as the point repeated k times.
PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target,
                             const Eigen::Ref<const Eigen::VectorXd>& weights);

namespace detail {

/// The loops of the unit-weight pass, for tests and benchmarks; compute_moments() picks kAuto.
/// They differ only in the order of the roundings (all but kScalar add every sum in blocks of
/// 256 points).
enum class MomentsKernel {
  kAuto,      ///< kAvx512 where the CPU has AVX-512F (checked at run time), else kAvx2Fma where
              ///< it has AVX2 and FMA, else kPortable; below 96 points kAvx512 runs as kAvx2Fma,
              ///< from 2^18 points as moments_calibration().large
  kPortable,  ///< two points per step in SSE2-width lanes; any CPU
  kAvx2Fma,   ///< one point per step in a 4-wide AVX2 register with fused multiply-adds (x86-64)
  kAvx512,    ///< eight points per step, transposed to x, y, z in 8-wide AVX-512 registers
              ///< (x86-64 with AVX-512F); arrays with an outer stride other than 3 run kAvx2Fma
  kScalar,    ///< the reference: one point at a time in plain doubles, unblocked (the loop of the
              ///< weighted pass); any CPU, never chosen by kAuto
};
/// True if this build and this CPU can run `kernel`.
bool moments_kernel_available(MomentsKernel kernel);
/// The name table (names.hpp): "auto", "portable", "avx2_fma", "avx512", "scalar".
EnumNames<MomentsKernel> moments_kernel_names();
/// "portable", "avx2_fma", "avx512" or "scalar": what `kernel` runs here (kAuto resolved).
const char* moments_kernel_name(MomentsKernel kernel);
/// Inverse of the table ("auto" gives kAuto); std::nullopt for an unknown name.
std::optional<MomentsKernel> moments_kernel_from_name(std::string_view name);
/// The loop kAuto runs for large arrays (from 2^18 points), measured once per process on first
/// use: where both kAvx512 and kAvx2Fma are available, both are timed (this thread's CPU time,
/// best of three each, alternately) on two private arrays of 2^20 points (48 MB, written first,
/// freed after; ~20 ms), and kAvx512 is chosen only when it takes less than 0.9 of kAvx2Fma's
/// time (if the 48 MB cannot be allocated, kAvx2Fma untimed). Elsewhere `large` is what kAuto
/// resolves to and nothing is timed (points = 0). The two loops add in different orders, so
/// where their times are close (near 0.9) two processes on one machine may choose differently
/// and give moments of 2^18+ points that differ at rounding (not beyond the tests' tolerances);
/// detail::compute_moments with an explicit kernel is reproducible bit for bit.
struct MomentsCalibration {
  MomentsKernel large = MomentsKernel::kPortable;
  Eigen::Index points = 0;  ///< of each timed array; 0 when nothing was timed
  double avx2_ns = 0.0;     ///< best time of the kAvx2Fma loop over the arrays
  double avx512_ns = 0.0;   ///< best time of the kAvx512 loop
};
const MomentsCalibration& moments_calibration();
/// compute_moments() with unit weights through the given loop; Error if it is not available.
PointMoments compute_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& source,
                             const Eigen::Ref<const Eigen::Matrix3Xd>& target,
                             MomentsKernel kernel);

}  // namespace detail

}  // namespace georient
