// georient: constrained rigid/similarity models: parameters held fixed at given values (`solve
// --fix`, `--kind site4|site5|translation`), and their closed forms.
//
// Parameters (the convention of transform.hpp, target = s R source + t):
//   rx, ry, rz   the rotation as R = Rx(rx) Ry(ry) Rz(rz) (omega-phi-kappa, transform.hpp), angles
//                about the TARGET (fit) frame's axes; in an ENU, UTM or CRS fit frame z is the up
//                axis, in a local frame z is taken as the vertical. Only 0 can be held: fixing rx
//                and ry leaves a rotation about the vertical, all three the identity.
//   tx, ty, tz   the translation t, target units (the fit frame's origin: of the ENU frame at the
//                control centroid by default).
//   scale        s, dimensionless (1: no scale change).
// A rigid type has its scale held at 1 already; an affine type takes no constraints.
//
// Closed forms (constrained_closed_form): translation only (all rotations held, scale held) is
// the weighted mean difference, exact; rotation about the vertical with the scale held is a 2-D
// Procrustes in the horizontal plane plus the weighted mean height difference, exact for scalar
// weights; with a free scale the 2-D similarity in the plane plus the height shift at that scale
// is only a start (the heights also carry the scale). Any other subset starts from the full
// closed form with the fixed angles set to their values. The adjustment (refine.hpp) then finds
// the least-squares optimum with the parameters held.
//
// Errors: parse errors of the text form throw georient::Error naming the item.
// Layer: refine (target georient_refine, sources in lib/src/refine/; docs/ARCHITECTURE.md).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "georient/names.hpp"
#include "georient/transform.hpp"

namespace georient {

/// The 7 parameters of a similarity, in this order.
enum class HelmertParameter { kRx, kRy, kRz, kTx, kTy, kTz, kScale };

/// The name table (names.hpp): "rx", "ry", "rz", "tx", "ty", "tz", "scale".
EnumNames<HelmertParameter> helmert_parameter_names();
const char* helmert_parameter_name(HelmertParameter p);
std::optional<HelmertParameter> helmert_parameter_from_name(std::string_view name);

/// Parameters held fixed, with their values (radians, target units, scale factor).
struct ParameterConstraints {
  std::array<bool, 7> fixed{};    ///< by HelmertParameter
  std::array<double, 7> value{};  ///< the held value (rotations: 0 only)

  bool any() const;
  bool is_fixed(HelmertParameter p) const { return fixed[static_cast<int>(p)]; }
  double value_of(HelmertParameter p) const { return value[static_cast<int>(p)]; }
  void fix(HelmertParameter p, double v) {
    fixed[static_cast<int>(p)] = true;
    value[static_cast<int>(p)] = v;
  }
  /// Number of fixed rotation angles (0..3).
  int fixed_rotations() const;
  /// Free parameters u of a `type` (rigid or similarity) with these constraints (the rigid
  /// type's scale counts as fixed).
  int free_count(TransformType type) const;
  /// "rx=0,ry=0,scale=1.0000123" (canonical order, shortest round-trip values), "" when none is
  /// fixed.
  std::string to_text() const;
};

/// Parses "rx,ry,scale=1.0000123,tz=0.5": names of the table, each optionally "=VALUE" (default
/// 0; scale 1). A rotation value other than 0, a repeated name, an unknown name, a non-finite
/// or non-positive scale throw georient::Error naming the item.
ParameterConstraints parse_parameter_constraints(const std::string& text);

/// The constrained models that have names (`--kind`): rotation about the vertical and shifts
/// (site4: rigid, rx ry held), with scale (site5: similarity, rx ry held), translation only
/// (rigid, rx ry rz held).
enum class ConstrainedModel { kNone, kSite4, kSite5, kTranslation };
/// The name table: "none", "site4", "site5", "translation".
EnumNames<ConstrainedModel> constrained_model_names();
const char* constrained_model_name(ConstrainedModel m);
std::optional<ConstrainedModel> constrained_model_from_name(std::string_view name);
/// The transform type and the constraints of a named model (kNone: similarity, none).
TransformType constrained_model_type(ConstrainedModel m);
ParameterConstraints constrained_model_constraints(ConstrainedModel m);
/// The named model that these constraints and type are, or kNone.
ConstrainedModel constrained_model_of(TransformType type, const ParameterConstraints& c);

/// The result of constrained_closed_form.
struct ConstrainedStart {
  std::string reason;  ///< empty when ok: why the points cannot determine the model
  bool ok() const { return reason.empty(); }
  bool exact = false;  ///< the least-squares optimum itself (no refinement needed for it)
  /// How the start was computed, in words for the reports ("rotation about the vertical by a
  /// 2-D Procrustes in the horizontal plane, shifts from the weighted centroids"); empty when
  /// not ok.
  std::string description;
  SimilarityTransform similarity;
};

/// The closed form (or start) of a constrained model with scalar weights (> 0: in the fit), see
/// the file comment. Refuses (reason) what the held parameters leave undetermined: translation
/// only needs 1 point (2 with a free scale); a rotation about the vertical 2 points at distinct
/// horizontal positions (in both sets); other rotations 3 points (the caller's full closed form
/// decides collinearity for them).
ConstrainedStart constrained_closed_form(const Eigen::Matrix3Xd& source,
                                         const Eigen::Matrix3Xd& target,
                                         const Eigen::VectorXd& weights, TransformType type,
                                         const ParameterConstraints& constraints);

}  // namespace georient
