// Private to the text and JSON reports (not installed): what report.cpp (text) and
// report_json.cpp share.
#pragma once

#include <cmath>
#include <optional>
#include <string>

#include "georient/helmert.hpp"
#include "georient/report.hpp"
#include "georient/workflow.hpp"

namespace georient::report_internal {

inline constexpr double kRadToDeg = 180.0 / M_PI;

inline bool orthogonal_kind(const SolveReport& r) {
  return r.request.transform_type != TransformType::kAffine;
}

// The PROJ step, when the fit is in ECEF and the rotation proper (PROJ has no reflections).
inline std::optional<std::string> proj_step(const SolveReport& r, const SimilarityTransform& t,
                                            HelmertConvention convention) {
  if (r.fit_frame.kind != FrameKind::kEcef || !orthogonal_kind(r) || !r.ok() ||
      t.rotation.determinant() < 0.0) {
    return std::nullopt;
  }
  return proj_helmert_string(helmert_from_transform(t, convention));
}

}  // namespace georient::report_internal
