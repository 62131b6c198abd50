// georient: transform value types and rotation conversions.
//
// Convention, the same everywhere in georient (library, apps, reports, files):
//
//     target = scale * R * source + t
//
// A transform maps a point of the *source* frame (typically the photogrammetric model) into the
// *target* frame (typically the surveyed ground control). In names this reads `target_from_source`.
// Rotations are active, right-handed, applied to column vectors. Units: translation in the target
// frame's unit (metres for ground control), angles in radians unless a name says `_deg`.
//
// Omega-phi-kappa (photogrammetric angles) are defined by
//
//     R = Rx(omega) * Ry(phi) * Rz(kappa),
//
// with Rx, Ry, Rz the elementary counter-clockwise rotations about the x, y and z axes
// (Rx(a) = [1 0 0; 0 cos a -sin a; 0 sin a cos a], and so on). Applied to a source vector this is
// kappa about z first, then phi about y, then omega about x (fixed axes), i.e. omega is the
// primary rotation, as in Kraus, "Photogrammetry", vol. 1. phi is in [-pi/2, pi/2]; at phi = ±pi/2
// (gimbal lock) kappa is reported as 0 and omega carries the whole rotation about the common axis.
//
// Unit quaternions are Hamilton quaternions (w, x, y, z) as Eigen::Quaterniond, reported with
// w >= 0 (q and -q are the same rotation).
// Layer: core (target georient_core, sources in lib/src/core/; docs/ARCHITECTURE.md).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string_view>

#include "georient/names.hpp"

namespace georient {

/// The type of a transform: which parameters it has. One enum for every layer: the transform
/// file's "kind", the adjustment's parameter set (refine, adjustment statistics), the solve
/// request (`--kind`). A closed form's Method and ScaleMode are a different thing (how the
/// parameters are estimated); closed_form.hpp's transform_type() maps them to the type they give.
enum class TransformType {
  kRigid,       ///< target = R source + t: R, t (6 parameters; the scale is 1)
  kSimilarity,  ///< target = s R source + t: s, R, t (7 parameters)
  kAffine,      ///< target = A source + t: A, t (12 parameters)
};

/// The name table: "rigid", "similarity", "affine" (names.hpp).
EnumNames<TransformType> transform_type_names();
const char* transform_type_name(TransformType type);
/// Inverse of transform_type_name; std::nullopt for an unknown name.
std::optional<TransformType> transform_type_from_name(std::string_view name);
/// Number of parameters u: 6, 7, 12.
int parameter_count(TransformType type);

/// Rigid transform: target = R * source + t, with R a proper rotation (det R = +1).
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& source) const {
    return rotation * source + translation;
  }
  /// The map target -> source.
  RigidTransform inverse() const;
  /// (a * b)(x) = a(b(x)): apply b first.
  RigidTransform operator*(const RigidTransform& b) const;
  /// Homogeneous 4x4 matrix [R t; 0 1].
  Eigen::Matrix4d matrix() const;
};

/// Similarity (7-parameter Helmert) transform: target = scale * R * source + t.
/// `rotation` is orthogonal. Solvers for SO(3) always return det +1; the O(3) solvers of the
/// reference papers may return det -1 (a reflection), and say so in their status.
struct SimilarityTransform {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  SimilarityTransform() = default;
  SimilarityTransform(double s, const Eigen::Matrix3d& r, const Eigen::Vector3d& t)
      : scale(s), rotation(r), translation(t) {}
  // Implicit on purpose: every rigid transform is a similarity (s = 1).
  // NOLINTNEXTLINE(google-explicit-constructor)
  /* implicit */ SimilarityTransform(const RigidTransform& rigid)
      : rotation(rigid.rotation), translation(rigid.translation) {}

  Eigen::Vector3d operator*(const Eigen::Vector3d& source) const {
    return scale * (rotation * source) + translation;
  }
  /// Applies the transform to every column of `source`.
  Eigen::Matrix3Xd apply(const Eigen::Matrix3Xd& source) const;
  /// The map target -> source: scale 1/s, rotation R^T, translation -R^T t / s. Requires s != 0.
  SimilarityTransform inverse() const;
  /// (a * b)(x) = a(b(x)): apply b first.
  SimilarityTransform operator*(const SimilarityTransform& b) const;
  /// Homogeneous 4x4 matrix [s R, t; 0 1].
  Eigen::Matrix4d matrix() const;
  /// The linear part s * R.
  Eigen::Matrix3d linear() const { return scale * rotation; }
};

/// Affine transform: target = A * source + t, A any 3x3 matrix (GL(3) when invertible).
struct AffineTransform {
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  AffineTransform() = default;
  AffineTransform(const Eigen::Matrix3d& a, const Eigen::Vector3d& t) : linear(a), translation(t) {}
  // Implicit on purpose: every similarity is an affine map (A = s R).
  // NOLINTNEXTLINE(google-explicit-constructor)
  /* implicit */ AffineTransform(const SimilarityTransform& s)
      : linear(s.linear()), translation(s.translation) {}

  Eigen::Vector3d operator*(const Eigen::Vector3d& source) const {
    return linear * source + translation;
  }
  Eigen::Matrix3Xd apply(const Eigen::Matrix3Xd& source) const;
  /// The inverse map. Throws georient::Error when A is singular (|det A| below 1e-300 or
  /// its condition number above 1e15).
  AffineTransform inverse() const;
  AffineTransform operator*(const AffineTransform& b) const;
  Eigen::Matrix4d matrix() const;
};

/// Photogrammetric angles in radians; see the file comment for the convention.
struct OmegaPhiKappa {
  double omega = 0.0;
  double phi = 0.0;
  double kappa = 0.0;
};

/// R = Rx(omega) * Ry(phi) * Rz(kappa).
Eigen::Matrix3d rotation_from_omega_phi_kappa(const OmegaPhiKappa& opk);

/// Inverse of rotation_from_omega_phi_kappa for a proper rotation. Accurate to a few ulp of the
/// angles away from gimbal lock; uses atan2 throughout (no asin/acos loss near ±90 degrees).
OmegaPhiKappa omega_phi_kappa_from_rotation(const Eigen::Matrix3d& rotation);

/// Unit quaternion of a proper rotation, w >= 0.
Eigen::Quaterniond quaternion_from_rotation(const Eigen::Matrix3d& rotation);

/// Rotation angle in radians (in [0, pi]) of R_a^T R_b: the geodesic distance on SO(3).
double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

/// True when R^T R = I within `tolerance` (max-abs entry) — orthogonal, either determinant.
bool is_orthogonal(const Eigen::Matrix3d& r, double tolerance = 1e-9);

/// True when R is orthogonal within `tolerance` and det R > 0.
bool is_rotation(const Eigen::Matrix3d& r, double tolerance = 1e-9);

}  // namespace georient
