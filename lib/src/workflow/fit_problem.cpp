// Stage 3 of run_solve (solve_pipeline.hpp): the paired points into the fit frame, once.
#include <algorithm>
#include <optional>

#include "georient/error.hpp"
#include "solve_pipeline.hpp"

namespace georient::solve_stages {
namespace {

// Model coordinates the solver cannot take as read: geodetic ones (angles) and CRS ones (their
// axes may be angles, northing first or feet); they go to the ECEF of their datum.
bool model_goes_to_ecef(const Frame& f) {
  return f.kind == FrameKind::kGeodetic || f.kind == FrameKind::kCrs;
}

// Control on the Earth but not already in a tangent frame: geodetic, UTM/UPS or ECEF.
bool needs_tangent_frame(const Frame& f) {
  return f.kind != FrameKind::kLocal && f.kind != FrameKind::kEnu;
}

// The fit frame for control whose fit points have these ECEF positions (validate_request has
// refused ENU and ECEF for local control).
Frame choose_fit_frame(const SolveRequest& req, const Eigen::Matrix3Xd& fit_ecef) {
  const Frame& c = req.control_frame;
  FitFrameChoice choice = req.fit_frame;
  if (choice == FitFrameChoice::kAuto) {
    choice = needs_tangent_frame(c) ? FitFrameChoice::kEnu : FitFrameChoice::kControl;
  }
  switch (choice) {
    case FitFrameChoice::kEcef:  // the ECEF (and ENU) of the control's own datum
      return ecef_frame_of(c);
    case FitFrameChoice::kEnu: {
      const Eigen::Vector3d origin = geodetic_centroid(fit_ecef, c);
      return enu_frame_of(c, origin(0), origin(1), origin(2));
    }
    case FitFrameChoice::kControl:
      if (c.kind == FrameKind::kCrs) {
        // A grid fit would need the CRS's point scale factor and geoid explicitly: not done.
        throw Error(req.control_path + ": --fit-frame control is not available for the CRS '" +
                    frame_label(c) +
                    "': its grid is not a Cartesian frame (point scale factor, geoid); fit in "
                    "--fit-frame enu (the default) or ecef, whose residuals are in metres");
      }
      break;
    case FitFrameChoice::kAuto:
      break;
  }
  return c;
}

// "FILE:LINE: point 'ID': cause" for a point that a frame conversion refused.
Error point_error(const std::string& path, int line, std::string_view id, const char* cause) {
  return Error(path + ":" + std::to_string(line) + ": point '" + std::string(id) + "': " + cause);
}

// The ENU origin: centroid of the control points that take part in the fit (all of them when
// every point is a check point).
Frame fit_frame_of(const SolveRequest& req, const Eigen::Matrix3Xd& ecef,
                   const std::vector<bool>& check) {
  if (std::find(check.begin(), check.end(), true) == check.end()) {
    return choose_fit_frame(req, ecef);
  }
  Eigen::Matrix3Xd fit_ecef(
      3, static_cast<Eigen::Index>(std::count(check.begin(), check.end(), false)));
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < ecef.cols(); ++i) {
    if (!check[static_cast<std::size_t>(i)]) fit_ecef.col(k++) = ecef.col(i);
  }
  return choose_fit_frame(req, fit_ecef.cols() == 0 ? ecef : fit_ecef);
}

}  // namespace

Eigen::Matrix3d FitProblem::point_axes(Eigen::Index i) const {
  if (horizon.cols() == 0) return Eigen::Matrix3d::Identity();
  return enu_from_ecef_rotation(horizon(0, i), horizon(1, i)) * ecef_from_fit;
}

Eigen::Vector3d FitProblem::to_point_enu(Eigen::Index i, const Eigen::Vector3d& v) const {
  if (horizon.cols() == 0) return v;
  const Eigen::Vector3d v_ecef = ecef_from_fit * v;
  return enu_from_ecef_rotation(horizon(0, i), horizon(1, i)) * v_ecef;
}

Eigen::Matrix3Xd control_to_ecef(const SolveRequest& req, const PairedPoints& paired) {
  Eigen::Matrix3Xd ecef(3, paired.size());
  for (Eigen::Index i = 0; i < paired.size(); ++i) {
    try {
      ecef.col(i) = to_ecef(req.control_frame, paired.control.col(i));
    } catch (const Error& e) {  // say where: the frame conversion knows no file
      throw point_error(req.control_path, paired.control_line[static_cast<std::size_t>(i)],
                        paired.ids[static_cast<std::size_t>(i)], e.what());
    }
  }
  return ecef;
}

Eigen::Matrix3d control_ecef_jacobian(const SolveRequest& req, const PairedPoints& paired,
                                      Eigen::Index i) {
  return ecef_jacobian(req.control_frame, paired.control.col(i));
}

namespace {

// One control covariance `as_read` (nullptr: the isotropic --sigma) at control coordinates `c`
// in the fit frame (`fit_enu` when it is a tangent frame other than the control frame).
Eigen::Matrix3d control_covariance_in_fit(const SolveRequest& req, const Frame& fit,
                                          const LocalTangentFrame* fit_enu,
                                          const Eigen::Vector3d& c_read,
                                          const Eigen::Matrix3d* as_read) {
  const double sigma = req.adjustment.apriori_sigma_m.value_or(1.0);
  Eigen::Matrix3d c =
      as_read ? *as_read : Eigen::Matrix3d(sigma * sigma * Eigen::Matrix3d::Identity());
  if (fit != req.control_frame) {
    const Eigen::Matrix3d j = ecef_jacobian(req.control_frame, c_read);
    c = j * c * j.transpose();
    if (fit_enu) c = fit_enu->rotation() * c * fit_enu->rotation().transpose();
  }
  return 0.5 * (c + c.transpose());
}

// The control covariances in the fit frame: C_fit = G J C J^T G^T, J = d(ecef)/d(coords) of the
// control frame, G the ECEF -> fit rotation (identity for ECEF; neither when fitting in the
// control frame itself). An isotropic --sigma stands in for a file without sigma columns.
std::vector<Eigen::Matrix3d> control_covariances_in_fit(const SolveRequest& req,
                                                        const PairedPoints& paired,
                                                        const Frame& fit) {
  std::vector<Eigen::Matrix3d> out;
  out.reserve(static_cast<std::size_t>(paired.size()));
  std::optional<LocalTangentFrame> fit_enu;
  if (fit.kind == FrameKind::kEnu && fit != req.control_frame) fit_enu.emplace(fit);
  for (Eigen::Index i = 0; i < paired.size(); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    out.push_back(
        control_covariance_in_fit(req, fit, fit_enu ? &*fit_enu : nullptr, paired.control.col(i),
                                  paired.control_sigmas ? &paired.control_covariance[k] : nullptr));
  }
  return out;
}

// Model covariances, Cartesian: geodetic and CRS ones through their Jacobian to ECEF.
std::vector<Eigen::Matrix3d> model_covariances(const SolveRequest& req, PairedPoints& paired) {
  std::vector<Eigen::Matrix3d> out = std::move(paired.model_covariance);
  if (!model_goes_to_ecef(req.model_frame)) return out;
  for (Eigen::Index i = 0; i < paired.size(); ++i) {
    const Eigen::Matrix3d j = ecef_jacobian(req.model_frame, paired.model.col(i));
    Eigen::Matrix3d& c = out[static_cast<std::size_t>(i)];
    c = j * c * j.transpose();
  }
  return out;
}

// Finite provisional values for the unknown coordinates of partial points (place_partial_points
// replaces them from the closed form): the mean of the coordinate over the points that know it.
void fill_placeholders(Eigen::Matrix3Xd& control, const std::vector<unsigned char>& known) {
  for (int k = 0; k < 3; ++k) {
    double sum = 0.0;
    int count = 0;
    for (Eigen::Index i = 0; i < control.cols(); ++i) {
      if ((known[static_cast<std::size_t>(i)] >> k) & 1u) {
        sum += control(k, i);
        ++count;
      }
    }
    const double value = count > 0 ? sum / count : 0.0;
    for (Eigen::Index i = 0; i < control.cols(); ++i) {
      if (((known[static_cast<std::size_t>(i)] >> k) & 1u) == 0) control(k, i) = value;
    }
  }
}

}  // namespace

double place_partial_points(const SolveRequest& req, FitProblem& f,
                            const AffineTransform& fit_from_source) {
  std::optional<LocalTangentFrame> fit_enu;
  if (f.fit.kind == FrameKind::kEnu && f.fit != req.control_frame) fit_enu.emplace(f.fit);
  const bool own = f.fit == req.control_frame;
  const Frame geodetic = own ? Frame{} : geodetic_frame_of(req.control_frame);
  const bool covariances = !f.target_covariances.empty();
  double moved = 0.0;
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    if (!f.partial(i)) continue;
    const std::size_t k = static_cast<std::size_t>(i);
    try {
      const Eigen::Vector3d fitted = fit_from_source * Eigen::Vector3d(f.source.col(i));
      Eigen::Vector3d ecef;
      Eigen::Vector3d c;
      if (own) {
        c = fitted;
      } else {
        ecef = fit_enu ? fit_enu->ecef_from_enu(fitted) : fitted;
        c = from_ecef(req.control_frame, ecef);
      }
      for (int j = 0; j < 3; ++j) {
        if ((f.known[k] >> j) & 1u) c[j] = f.control_as_read(j, i);
      }
      Eigen::Vector3d target = c;
      if (!own) {
        ecef = to_ecef(req.control_frame, c);
        target = fit_enu ? fit_enu->enu_from_ecef(ecef) : ecef;
        if (f.horizon.cols() > 0) f.horizon.col(i) = from_ecef(geodetic, ecef).head<2>();
      }
      moved = std::max(moved, (target - f.target.col(i)).norm());
      f.target.col(i) = target;
      if (covariances) {
        f.target_covariances[k] = control_covariance_in_fit(
            req, f.fit, fit_enu ? &*fit_enu : nullptr, c,
            f.control_covariance_as_read.empty() ? nullptr : &f.control_covariance_as_read[k]);
      }
    } catch (const Error& e) {
      throw point_error(req.control_path, f.control_line[k], f.ids[k], e.what());
    }
  }
  return moved;
}

FitProblem make_fit_problem(const SolveRequest& req, PairedPoints&& paired) {
  FitProblem f;
  const Eigen::Index n = paired.size();
  f.model_sigmas = paired.model_sigmas;
  f.control_sigmas = paired.control_sigmas;
  const bool tied = is_geographic(req.control_frame);
  std::vector<bool> not_centred = paired.check;  // the tangent frame's origin: 3-D control only
  if (!paired.known.empty()) {
    f.known = paired.known;
    f.control_as_read = paired.control;
    if (paired.control_sigmas && !paired.control_covariance.empty()) {
      f.control_covariance_as_read = paired.control_covariance;
    }
    fill_placeholders(paired.control, paired.known);
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      if (paired.known[k] != 7) not_centred[k] = true;
    }
    if (std::find(not_centred.begin(), not_centred.end(), false) == not_centred.end()) {
      not_centred = paired.check;  // no 3-D control point: the closed form will say so
    }
  }
  Eigen::Matrix3Xd ecef = tied ? control_to_ecef(req, paired) : Eigen::Matrix3Xd(3, 0);
  // Local control is fitted in its own frame (validate_request refused ENU and ECEF for it). With
  // no common point there is nothing to centre a tangent frame on; solve() then reports it.
  f.fit = tied && n > 0 ? fit_frame_of(req, ecef, not_centred) : req.control_frame;
  f.unit = f.fit.kind == FrameKind::kLocal ? req.local_unit : LengthUnit::kMetre;

  const AdjustmentRequest& a = req.adjustment;
  if (a.any() && (paired.control_sigmas || a.apriori_sigma_m)) {
    f.target_covariances = control_covariances_in_fit(req, paired, f.fit);
  }
  if (a.any() && paired.model_sigmas) f.source_covariances = model_covariances(req, paired);

  // The control points in the fit frame, and each one's horizon for its (dE, dN, dU).
  std::optional<LocalTangentFrame> fit_enu;
  if (f.fit.kind == FrameKind::kEnu) fit_enu.emplace(f.fit);
  if (fit_enu || f.fit.kind == FrameKind::kEcef) {
    if (fit_enu) f.ecef_from_fit = fit_enu->rotation().transpose();
    f.horizon.resize(2, n);
    const Frame geodetic = geodetic_frame_of(req.control_frame);
    for (Eigen::Index i = 0; i < n; ++i) {
      f.horizon.col(i) = from_ecef(geodetic, Eigen::Vector3d(ecef.col(i))).head<2>();
    }
  }
  if (f.fit == req.control_frame) {
    f.target = std::move(paired.control);
  } else if (f.fit.kind == FrameKind::kEcef) {
    f.target = std::move(ecef);
  } else {
    for (Eigen::Index i = 0; i < n; ++i) {
      ecef.col(i) = fit_enu->enu_from_ecef(Eigen::Vector3d(ecef.col(i)));
    }
    f.target = std::move(ecef);
  }
  paired.control = Eigen::Matrix3Xd();

  // The model points, Cartesian, and the closed-form weights.
  // Geodetic and CRS models (angles, northing first, feet) go to the ECEF of their datum.
  const bool geodetic_model = model_goes_to_ecef(req.model_frame);
  if (geodetic_model) f.source.resize(3, n);
  f.weights.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    if (geodetic_model) {
      try {
        f.source.col(i) = to_ecef(req.model_frame, paired.model.col(i));
      } catch (const Error& e) {
        throw point_error(req.model_path, paired.model_line[k], paired.ids[k], e.what());
      }
    }
    double w = 1.0;
    if (req.weighting == Weighting::kSigma) {
      if (!paired.control_sigmas) {
        throw Error(req.control_path + ":" + std::to_string(paired.control_line[k]) + ": point '" +
                    std::string(paired.ids[k]) +
                    "' has no standard deviations, but --weights sigma needs them");
      }
      w = 3.0 / paired.control_trace[k];  // the inverse of the mean variance (frame-invariant)
    }
    // Partial points: not in the closed form (it starts from the 3-D points), in the adjustment.
    const bool partial = !paired.known.empty() && paired.known[k] != 7;
    f.weights(i) = paired.check[k] || partial ? 0.0 : w;
  }
  if (geodetic_model) {
    f.model_as_read = std::move(paired.model);
  } else {
    f.source = std::move(paired.model);  // as read: the solver takes them as they are
  }
  f.ids = std::move(paired.ids);
  f.model_line = std::move(paired.model_line);
  f.control_line = std::move(paired.control_line);
  f.check = std::move(paired.check);
  return f;
}

}  // namespace georient::solve_stages
