#include "georient/pose_map.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "georient/atomic_file.hpp"
#include "georient/error.hpp"
#include "georient/workflow.hpp"

namespace georient {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The orthogonal factor of the polar decomposition J = Q P (the rotation nearest to J).
Eigen::Matrix3d polar_rotation(const Eigen::Matrix3d& j) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(j, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d q = svd.matrixU() * svd.matrixV().transpose();
  if (q.determinant() < 0.0) throw Error("the frame chain reverses orientation (det J < 0)");
  return q;
}

void check_similarity(const SimilarityTransform& t) {
  if (!(t.scale > 0.0) || !std::isfinite(t.scale)) {
    throw Error("camera model transform: the scale must be positive, got " +
                std::to_string(t.scale));
  }
  if (!is_rotation(t.rotation, 1e-9)) {
    throw RequestError(
        "camera model transform: the rotation is not proper (a reflection, det R = -1, would "
        "turn every camera frame left-handed)");
  }
}

std::string lower_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool is_colmap(CameraModelFormat f) {
  return f == CameraModelFormat::kColmapText || f == CameraModelFormat::kColmapBinary;
}

std::string degrees(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

}  // namespace

void transform_camera_model(CameraModel& model, const SimilarityTransform& t) {
  check_similarity(t);
  for (CameraImage& im : model.images) {
    if (!im.posed) continue;
    im.centre = t * im.centre;
    im.world_from_camera = t.rotation * im.world_from_camera;
  }
  for (ModelPoint& p : model.points) p.position = t * p.position;
}

CameraModelMapSummary transform_camera_model(CameraModel& model, const TransformFile& transform,
                                             const Frame& output_frame) {
  const TransformFile& tf = transform;
  if (tf.type == TransformType::kAffine) {
    throw RequestError(
        "an affine transform cannot be applied to a camera model: it does not map camera "
        "rotations to rotations (solve with --kind similarity or rigid)");
  }
  check_similarity(tf.similarity);
  const Frame source = parse_frame(tf.source_frame);
  const Frame fit = parse_frame(tf.effective_fit_frame());
  for (const auto& [frame, what] :
       {std::pair{source, "source"}, std::pair{output_frame, "output"}}) {
    if (frame.kind == FrameKind::kGeodetic) {
      throw RequestError(std::string("a camera model cannot be in a geodetic ") + what +
                         " frame (latitude, longitude in degrees have no axes for a camera "
                         "orientation): use ecef, enu:..., utm:... or local");
    }
  }
  // Not yet for PROJ frames: the camera centres and frame rotations below go through ECEF
  // without a datum transformation, which a CRS or a change of datum would need.
  for (const auto& [frame, what] :
       {std::pair{source, "source"}, std::pair{fit, "fit"}, std::pair{output_frame, "output"}}) {
    if (frame.kind == FrameKind::kCrs) {
      throw RequestError(std::string("a camera model in a CRS ") + what + " frame ('" +
                         frame_label(frame) +
                         "') is not supported yet: use the fit frame, ecef, enu:... or utm:... "
                         "on the same datum");
    }
  }
  if (fit != output_frame && needs_datum_change(fit, output_frame)) {
    throw RequestError("cannot map a camera model from '" + frame_label(fit) + "' to '" +
                       frame_label(output_frame) +
                       "': they are on different datums, and camera models do not take a datum "
                       "transformation yet");
  }
  const bool same = fit == output_frame;
  if (!same && (fit.kind == FrameKind::kLocal || output_frame.kind == FrameKind::kLocal)) {
    throw RequestError("cannot convert from the fit frame '" + to_string(fit) + "' to '" +
                       to_string(output_frame) + "': a local frame has no geodetic meaning");
  }
  CameraModelMapSummary s;
  s.grid = output_frame.kind == FrameKind::kUtmUps;
  const AffineTransform fit_from_source = tf.fit_from_source();
  const Eigen::Matrix3d& r = tf.similarity.rotation;
  bool first = true;
  for (CameraImage& im : model.images) {
    if (!im.posed) {
      ++s.unposed;
      continue;
    }
    const std::string where = model.path + ": image \"" + im.name + "\"";
    const Eigen::Vector3d y = fit_from_source * im.centre;
    Eigen::Matrix3d q = r;
    Eigen::Vector3d z = y;
    if (!same) {
      try {
        z = from_ecef(output_frame, to_ecef(fit, y));
        // The rotation of the frame chain at the camera (file comment of pose_map.hpp).
        const Eigen::Matrix3d j =
            ecef_jacobian(output_frame, z).inverse() * ecef_jacobian(fit, y) * r;
        q = polar_rotation(j);
      } catch (const Error& e) {
        throw Error(where + ": its centre cannot be converted to " + to_string(output_frame) +
                    ": " + e.what());
      }
    }
    if (!z.allFinite()) throw Error(where + ": the transform maps its centre out of range");
    const double extra = rotation_angle_between(r, q) * 180.0 / kPi;
    s.min_frame_rotation_deg = first ? extra : std::min(s.min_frame_rotation_deg, extra);
    s.max_frame_rotation_deg = first ? extra : std::max(s.max_frame_rotation_deg, extra);
    first = false;
    im.centre = z;
    im.world_from_camera = q * im.world_from_camera;
    ++s.images;
  }
  if (!model.points.empty()) {
    Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(model.points.size()));
    for (std::size_t i = 0; i < model.points.size(); ++i) {
      x.col(static_cast<Eigen::Index>(i)) = model.points[i].position;
    }
    try {
      x = apply_transform(tf, output_frame, x);
    } catch (const Error& e) {
      throw Error(model.path + ": a 3-D point cannot be mapped: " + e.what());
    }
    for (std::size_t i = 0; i < model.points.size(); ++i) {
      model.points[i].position = x.col(static_cast<Eigen::Index>(i));
    }
    s.points = model.points.size();
  }
  return s;
}

CoordinateFile camera_centres(const CameraModel& model, const Frame& frame) {
  CoordinateFile f;
  f.path = model.path;
  f.frame = frame;
  for (const CameraImage& im : model.images) {
    if (!im.posed) continue;
    CoordinateRecord r;
    r.id = im.name;
    r.coords = im.centre;
    r.line = im.line;
    f.records.push_back(std::move(r));
  }
  if (f.records.empty()) throw Error(model.path + ": the model has no posed cameras");
  return f;
}

CameraModelFormat camera_model_output_format(CameraModelFormat input, const std::string& output,
                                             std::optional<CameraModelFormat> requested) {
  CameraModelFormat out = input;
  if (requested) {
    out = *requested;
  } else {
    const std::string e = lower_extension(output);
    const bool folder = is_directory(output) || (!output.empty() && output.back() == '/') ||
                        (e.empty() && is_colmap(input));
    if (folder) {
      out = is_colmap(input) ? input : CameraModelFormat::kColmapText;
    } else if (e == "out") {
      out = CameraModelFormat::kBundler;
    } else if (e == "txt") {
      out = is_eo_table(input) ? input : CameraModelFormat::kPix4dEo;
    } else if (e == "csv") {
      out = is_eo_table(input) ? input : CameraModelFormat::kEoCsv;
    } else if (!e.empty() || is_colmap(input)) {
      throw RequestError(output +
                         ": cannot tell the camera-model format from the name (a folder "
                         "for COLMAP, .out, .txt, .csv), use --output-type");
    }
  }
  if (const auto why = camera_model_conversion_refused(input, out)) {
    throw RequestError(output + ": cannot write " + camera_model_format_name(out) + ": " + *why);
  }
  return out;
}

CameraModelApplyResult apply_to_camera_model(const TransformFile& transform,
                                             const std::string& transform_name,
                                             const Frame& output_frame, const std::string& input,
                                             const std::string& output,
                                             std::optional<CameraModelFormat> input_format,
                                             std::optional<CameraModelFormat> output_format) {
  CameraModelApplyResult r;
  // The output format first (a usage error before anything is read), then the model.
  const auto detected = input_format ? input_format : detect_camera_model(input);
  if (!detected) throw Error(input + ": not a camera model");
  r.input_format = *detected;
  r.output_format = camera_model_output_format(r.input_format, output, output_format);
  CameraModel model = read_camera_model(input, r.input_format);
  r.summary = transform_camera_model(model, transform, output_frame);
  std::vector<std::string> comments = {"georient apply " + transform_name + ": " +
                                       transform.source_frame + " -> " + to_string(output_frame) +
                                       "; C' = s R C + t, R_wc' = R R_wc (camera_model.hpp)"};
  if (is_eo_table(r.output_format)) {
    comments.emplace_back(
        "omega phi kappa in degrees, PATB: R = Rx(omega) Ry(phi) Rz(kappa) maps camera "
        "(x right, y up, z back) to world");
  }
  if (r.summary.grid) {
    comments.push_back("orientations relative to GRID north of " + to_string(output_frame) +
                       ": meridian convergence applied per camera (" +
                       degrees(r.summary.min_frame_rotation_deg) + " to " +
                       degrees(r.summary.max_frame_rotation_deg) + " degrees)");
  }
  r.files = write_camera_model(model, output, r.output_format, comments);
  return r;
}

}  // namespace georient
