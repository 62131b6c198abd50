// Survey QA renderings: the small SVG builder (shapes, pixel numbers, escaping) and the words for
// frames, axes and lengths that the map and the HTML page share.
#include "qa_report_internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "georient/error.hpp"
#include "georient/geodesy.hpp"

namespace georient::qa_report_internal {

// ------------------------------------------------------------------------------------------
// Text helpers

/// Escapes the five XML special characters, for element text and attribute values alike.
std::string esc(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // Control characters other than tab/newline are not allowed in XML 1.0: drop them.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') break;
        out += c;
    }
  }
  return out;
}

/// Pixel coordinates with 0.01 px resolution (more is noise, less would show in the tests).
std::string px(double v) { return fmt::format("{:.2f}", v); }

/// The nearest of {1, 1.5, 2, 2.5, 3, 4, 5, 6, 8} x 10^k to x > 0 on a log scale.
double round_number(double x) {
  static constexpr std::array<double, 10> kSteps = {1, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 10};
  const double e = std::floor(std::log10(x));
  const double p = std::pow(10.0, e);
  const double f = x / p;
  double best = kSteps[0];
  for (double s : kSteps) {
    if (std::abs(std::log(f / s)) < std::abs(std::log(f / best))) best = s;
  }
  return best * p;
}

/// The largest of {1, 2, 5} x 10^k that is <= x > 0 (scale bars read best in 1-2-5 steps).
double floor_125(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double f = x / p;
  // 1e-9: x exactly 2 or 5 times a power of ten must not round down through log10's rounding.
  return (f >= 5.0 - 1e-9 ? 5.0 : f >= 2.0 - 1e-9 ? 2.0 : 1.0) * p;
}

/// The multiples k * step (k integer) from the first one >= lo up to hi, for grid lines.
/// Counted with an integer and formed as k * step: repeated addition would drift.
std::vector<double> multiples_in(double lo, double hi, double step) {
  std::vector<double> out;
  for (auto k = static_cast<long long>(std::ceil(lo / step)); static_cast<double>(k) * step <= hi;
       ++k) {
    out.push_back(static_cast<double>(k) * step);
  }
  return out;
}

/// A length with a unit that reads well: "500 m", "2 km", "5 cm", "2 mm"; in another unit the
/// number and the unit's name ("20 ft", "0.05 units").
std::string length_label(double metres, LengthUnit unit) {
  if (unit != LengthUnit::kMetre) return fmt::format("{:g} {}", metres, length_unit_name(unit));
  if (metres >= 1000.0) return fmt::format("{:g} km", metres / 1000.0);
  if (metres >= 1.0) return fmt::format("{:g} m", metres);
  if (metres >= 0.01) return fmt::format("{:g} cm", std::round(metres * 1e4) / 100.0);
  return fmt::format("{:g} mm", std::round(metres * 1e6) / 1000.0);
}

/// A factor for display: "500", "1500", "0.25".
std::string factor_label(double f) { return fmt::format("{:g}", f); }

bool orthogonal_kind(const SolveReport& r) {
  return r.request.transform_type != TransformType::kAffine;
}

const char* use_words(const PointResidual& p) {
  return p.check ? "check" : p.rejected ? "control, rejected: not in the fit" : "control";
}

/// The last component of a path, for captions (the full path is in the HTML job table).
std::string base_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

/// A frame in words, for the HTML header: "WGS84 geodetic latitude, longitude, ellipsoidal
/// height", "UTM zone 32N on WGS84", ...; a local frame with its unit (`unit`) when known.
std::string frame_words(const Frame& f, LengthUnit unit) {
  if (f.kind == FrameKind::kCrs || !f.crs.empty()) {  // a CRS, or a frame on a CRS's datum
    return frame_label(f) + "; heights: " + describe_frame(f).height_system;
  }
  std::string e(ellipsoid_name(f.ellipsoid));
  for (char& c : e) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  switch (f.kind) {
    case FrameKind::kGeodetic:
      return e + " geodetic latitude, longitude (degrees), ellipsoidal height (m)";
    case FrameKind::kUtmUps:
      return f.zone > 0 ? fmt::format(
                              "UTM zone {}{} on {} (easting, northing, ellipsoidal "
                              "height, m)",
                              f.zone, f.north ? 'N' : 'S', e)
                        : fmt::format("UPS {} on {} (easting, northing, ellipsoidal height, m)",
                                      f.north ? "north" : "south", e);
    case FrameKind::kEcef:
      return "Earth-centred, Earth-fixed X, Y, Z on " + e + " (m)";
    case FrameKind::kEnu:
      return fmt::format("local east, north, up at {:.6f}\u00b0, {:.6f}\u00b0, {:.1f} m on {} (m)",
                         f.origin(0), f.origin(1), f.origin(2), e);
    case FrameKind::kLocal:
    case FrameKind::kCrs:
      break;
  }
  switch (unit) {
    case LengthUnit::kMetre:
      return "local Cartesian x, y, z, not Earth-tied, in metres";
    case LengthUnit::kFoot:
      return "local Cartesian x, y, z, not Earth-tied, in international feet";
    case LengthUnit::kUsSurveyFoot:
      return "local Cartesian x, y, z, not Earth-tied, in US survey feet";
    case LengthUnit::kMillimetre:
      return "local Cartesian x, y, z, not Earth-tied, in millimetres";
    case LengthUnit::kCentimetre:
      return "local Cartesian x, y, z, not Earth-tied, in centimetres";
    case LengthUnit::kUnknown:
      break;
  }
  return "local Cartesian x, y, z, not Earth-tied, unit not stated (--units)";
}

/// A short description of a frame for captions: the ENU origin in readable precision.
std::string frame_caption(const Frame& f) {
  if (f.kind == FrameKind::kEnu) {
    return fmt::format("ENU at {:.6f}\u00b0, {:.6f}\u00b0, {:.1f} m", f.origin(0), f.origin(1),
                       f.origin(2));
  }
  return to_string(f);
}

AxisNames axis_names(const Frame& fit) {
  switch (fit.kind) {
    case FrameKind::kLocal:
      return {"x", "y", "+y", "+y axis (local frame)", {"dx", "dy", "dz"}};
    case FrameKind::kUtmUps:
      return {"grid E", "grid N", "GN", "grid north", {"dE", "dN", "dH"}};
    default:  // kEnu, and kEcef (mapped in ENU at the control centroid, see map_points)
      return {"E", "N", "N", "true north", {"dE", "dN", "dU"}};
  }
}

// ------------------------------------------------------------------------------------------
// SVG shapes

void triangle(std::string& s, double size, const char* fill) {
  // Equilateral, centred on its centroid, apex up: the surveyor's control-point symbol.
  const double h = size * std::sqrt(3.0) / 2.0;
  s += fmt::format(
      "<polygon points=\"0,{} {},{} {},{}\" fill=\"{}\" stroke=\"#ffffff\" stroke-width=\"1\"/>",
      px(-2.0 * h / 3.0), px(size / 2), px(h / 3.0), px(-size / 2), px(h / 3.0), fill);
}

void circle(std::string& s, double radius, const char* fill) {
  s += fmt::format(
      "<circle cx=\"0\" cy=\"0\" r=\"{}\" fill=\"{}\" stroke=\"#ffffff\" "
      "stroke-width=\"1\"/>",
      px(radius), fill);
}

/// An arrow from (x1, y1) to the tip (x2, y2): a line and a filled head at the tip.
void arrow(std::string& s, double x1, double y1, double x2, double y2, const char* colour,
           const std::string& cls, const std::string& id, bool dashed) {
  const double len = std::hypot(x2 - x1, y2 - y1);
  s += fmt::format(
      "<line class=\"{}\"{} x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" "
      "stroke-width=\"1.6\" stroke-linecap=\"butt\"{}/>",
      cls, id.empty() ? "" : " data-id=\"" + esc(id) + "\"", px(x1), px(y1), px(x2), px(y2), colour,
      dashed ? " stroke-dasharray=\"5 3\"" : "");
  if (len < 1e-6) return;
  const double ux = (x2 - x1) / len, uy = (y2 - y1) / len;
  const double head = std::min(9.0, 0.6 * len), half = head * 0.42;
  const double bx = x2 - ux * head, by = y2 - uy * head;
  // The head covers the line's last pixels, so the line may run to the tip itself.
  s += fmt::format("<polygon class=\"arrow-head\" points=\"{},{} {},{} {},{}\" fill=\"{}\"/>",
                   px(x2), px(y2), px(bx - uy * half), px(by + ux * half), px(bx + uy * half),
                   px(by - ux * half), colour);
}

}  // namespace georient::qa_report_internal
