// Survey QA renderings of a SolveReport: HTML page, residual vector map (SVG), GeoJSON.
// Geometry and conventions are documented in qa_report.hpp.
#include "georient/qa_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <vector>

#include "georient/error.hpp"
#include "georient/geodesy.hpp"
#include "georient/helmert.hpp"
#include "georient/version.hpp"

namespace georient {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr const char* kFont = "DejaVu Sans, Helvetica, Arial, sans-serif";
constexpr const char* kControlColour = "#1f5fa8";  // control: blue triangles
constexpr const char* kCheckColour = "#d9731a";    // check: orange circles
constexpr const char* kControlArrow = "#173f73";
constexpr const char* kCheckArrow = "#a34f00";
constexpr const char* kRejectedColour = "#8c8c8c";  // control points rejected by snooping/RANSAC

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
std::string length_label(double metres, LengthUnit unit = LengthUnit::kMetre) {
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

/// Names of the map axes and of the three residual components, by fit frame.
struct AxisNames {
  const char* east;
  const char* north;
  const char* north_arrow;  // the letter at the north arrow
  const char* north_note;   // what "north" means here
  std::array<const char*, 3> residual;
};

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
// The residual map

struct MapPoint {
  const PointResidual* p = nullptr;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // map position, metres (east, north)
  Eigen::Vector2d v = Eigen::Vector2d::Zero();   // horizontal residual (dE, dN), metres
  bool clipped = false;  // a rejected point whose arrow is cut to the map (see layout_map)
};

/// Horizontal map positions: the fit frame's first two axes, or ENU at the control centroid for
/// an ECEF fit (ECEF has no horizontal axes).
std::vector<MapPoint> map_points(const SolveReport& r) {
  std::vector<MapPoint> out;
  std::optional<LocalTangentFrame> enu;
  if (r.fit_frame.kind == FrameKind::kEcef && !r.points.empty()) {
    std::vector<const PointResidual*> used;
    for (const PointResidual& p : r.points) {
      if (!p.check) used.push_back(&p);
    }
    if (used.empty()) {
      for (const PointResidual& p : r.points) used.push_back(&p);
    }
    Eigen::Matrix3Xd ecef(3, static_cast<Eigen::Index>(used.size()));
    for (std::size_t i = 0; i < used.size(); ++i) {
      ecef.col(static_cast<Eigen::Index>(i)) = used[i]->control;
    }
    const Eigen::Vector3d c = geodetic_centroid(ecef, r.fit_frame.ellipsoid);
    enu.emplace(c(0), c(1), c(2), r.fit_frame.ellipsoid);
  }
  for (const PointResidual& p : r.points) {
    MapPoint m;
    m.p = &p;
    m.xy = enu ? Eigen::Vector2d(enu->enu_from_ecef(p.control).head<2>())
               : Eigen::Vector2d(p.control.head<2>());
    m.v = p.residual_enu.head<2>();
    out.push_back(m);
  }
  return out;
}

/// Placement of the map: x_px = x0 + k (E - e0), y_px = y0 - k (N - n0).
struct MapLayout {
  double width = 0.0, height = 0.0;                                   // whole SVG, px
  double frame_x = 0.0, frame_y = 0.0, frame_w = 0.0, frame_h = 0.0;  // map frame, px
  double k = 1.0;                                                     // px per metre
  double x0 = 0.0, y0 = 0.0, e0 = 0.0, n0 = 0.0;
  double factor = 1.0;      // arrow exaggeration
  double max_residual = 0;  // largest horizontal residual of the points in the fit, metres
  double clip = 0.0;        // longest drawn arrow of a rejected point, metres at the map scale
  double extent = 0.0;      // larger side of the points' bounding box, metres
  double panel_x = 0.0;     // left edge of the legend panel
  double x(double e) const { return x0 + k * (e - e0); }
  double y(double n) const { return y0 - k * (n - n0); }
};

/// The arrow as drawn, metres at the map scale: F v, or cut to `clip` for a clipped point.
Eigen::Vector2d drawn_vector(const MapPoint& p, const MapLayout& m) {
  const Eigen::Vector2d v = m.factor * p.v;
  return p.clipped ? Eigen::Vector2d(v * (m.clip / v.norm())) : v;
}

constexpr double kMaxPlotW = 620.0, kMaxPlotH = 500.0;  // inner map area limits, px
constexpr double kPad = 40.0;                           // frame padding around the data, px
constexpr double kLeft = 78.0, kTop = 58.0, kBottom = 52.0, kPanelW = 230.0;

// The exaggeration comes from the control points IN the fit (a rejected blunder would shrink
// every other arrow to nothing); a rejected point's arrow, at the same exaggeration, is cut at
// 0.3 of the map's extent (and drawn dashed) when it is longer. Marks the cut points.
MapLayout layout_map(std::vector<MapPoint>& pts) {
  MapLayout m;
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  double max_any = 0.0;
  if (!pts.empty()) {
    lo = hi = pts.front().xy;
    for (const MapPoint& p : pts) {
      lo = lo.cwiseMin(p.xy);
      hi = hi.cwiseMax(p.xy);
      if (!p.p->check && !p.p->rejected) m.max_residual = std::max(m.max_residual, p.v.norm());
      if (!p.p->rejected) max_any = std::max(max_any, p.v.norm());
    }
  }
  if (!(m.max_residual > 0.0)) m.max_residual = max_any;  // no fitted point: the check points
  m.extent = (hi - lo).maxCoeff();
  if (!(m.extent > 0.0)) m.extent = std::max(1.0, 20.0 * m.max_residual);  // one point, or none
  // Residuals at the rounding level of the coordinates (an exact fit) are drawn as none.
  if (m.max_residual < 1e-12 * std::max(m.extent, hi.cwiseAbs().maxCoeff())) m.max_residual = 0;
  m.factor = m.max_residual > 0.0 ? round_number(0.15 * m.extent / m.max_residual) : 1.0;
  m.clip = 0.3 * m.extent;
  for (MapPoint& p : pts) {
    if (p.p->rejected && m.factor * p.v.norm() > m.clip) p.clipped = true;
  }
  // The drawn area holds the points and the (drawn) arrow tips.
  Eigen::Vector2d blo = lo, bhi = hi;
  for (const MapPoint& p : pts) {
    const Eigen::Vector2d tip = p.xy + drawn_vector(p, m);
    blo = blo.cwiseMin(tip);
    bhi = bhi.cwiseMax(tip);
  }
  Eigen::Vector2d size = bhi - blo;
  if (!(size(0) > 0.0)) size(0) = m.extent;
  if (!(size(1) > 0.0)) size(1) = m.extent;
  // The inner area is at least 1/4 as high as wide (and vice versa), so a line of points still
  // gives a map with room for its labels.
  const double side = size.maxCoeff();
  for (int i = 0; i < 2; ++i) {
    if (size(i) < 0.25 * side) {
      const double grow = 0.25 * side - size(i);
      blo(i) -= grow / 2;
      size(i) = 0.25 * side;
    }
  }
  m.k = std::min(kMaxPlotW / size(0), kMaxPlotH / size(1));
  m.frame_x = kLeft;
  m.frame_y = kTop;
  m.frame_w = size(0) * m.k + 2 * kPad;
  m.frame_h = size(1) * m.k + 2 * kPad;
  m.e0 = blo(0);
  m.n0 = blo(1);
  m.x0 = m.frame_x + kPad;
  m.y0 = m.frame_y + m.frame_h - kPad;
  m.panel_x = m.frame_x + m.frame_w + 24.0;
  m.width = m.panel_x + kPanelW;
  m.height = m.frame_y + std::max(m.frame_h, 420.0) + kBottom;
  return m;
}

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
           const std::string& cls, const std::string& id, bool dashed = false) {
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

/// The <svg> element of the map (no XML declaration), for the standalone file and the HTML page.
std::string map_svg_element(const SolveReport& r) {
  const AxisNames names = axis_names(r.fit_frame);
  std::vector<MapPoint> pts = map_points(r);
  const MapLayout m = layout_map(pts);
  const char* u = unit_name(r);
  std::string s;
  s += fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" class=\"residual-map\" "
      "width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" font-family=\"{2}\" "
      "data-exaggeration=\"{3}\">\n",
      px(m.width), px(m.height), kFont, factor_label(m.factor));
  s += "<title>Horizontal residuals: " + esc(r.request.control_path) + "</title>\n";
  s += fmt::format("<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>\n",
                   px(m.width), px(m.height));

  // Title block.
  s += fmt::format(
      "<text x=\"{}\" y=\"24\" font-size=\"17\" font-weight=\"bold\" fill=\"#1a1a1a\">"
      "Horizontal residuals ({}, {})</text>\n",
      px(m.frame_x), names.residual[0], names.residual[1]);
  s += fmt::format(
      "<text x=\"{}\" y=\"43\" font-size=\"11.5\" fill=\"#444444\">{} ({}); fit frame {}; "
      "{} control{}, {} check points</text>\n",
      px(m.frame_x), esc(base_name(r.request.control_path)),
      esc(to_string(r.request.control_frame)), esc(frame_caption(r.fit_frame)),
      r.control_summary.count,
      r.rejected_ids().empty() ? std::string()
                               : fmt::format(" in the fit ({} rejected)", r.rejected_ids().size()),
      r.check_summary.count);

  // Map frame and grid.
  s += fmt::format(
      "<rect class=\"map-frame\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#f7f8f5\" "
      "stroke=\"#3a3a3a\" stroke-width=\"1\"/>\n",
      px(m.frame_x), px(m.frame_y), px(m.frame_w), px(m.frame_h));
  if (!pts.empty()) {
    const double e_lo = m.e0 - kPad / m.k, e_hi = e_lo + m.frame_w / m.k;
    const double n_lo = m.n0 - kPad / m.k, n_hi = n_lo + m.frame_h / m.k;
    const double step = floor_125(std::max(e_hi - e_lo, n_hi - n_lo) / 4.0);
    s += "<g class=\"grid\" stroke=\"#d6d9d0\" stroke-width=\"0.8\">\n";
    std::string labels;
    for (const double e : multiples_in(e_lo, e_hi, step)) {
      const double x = m.x(e);
      if (x < m.frame_x + 2 || x > m.frame_x + m.frame_w - 2) continue;
      s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\"/>\n", px(x),
                       px(m.frame_y), px(m.frame_y + m.frame_h));
      labels += fmt::format(
          "<text x=\"{}\" y=\"{}\" font-size=\"10\" fill=\"#555555\" text-anchor=\"middle\">{:g}"
          "</text>\n",
          px(x), px(m.frame_y + m.frame_h + 14), std::round(e / step) * step);
    }
    for (const double n : multiples_in(n_lo, n_hi, step)) {
      const double y = m.y(n);
      if (y < m.frame_y + 2 || y > m.frame_y + m.frame_h - 2) continue;
      s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\"/>\n", px(m.frame_x),
                       px(y), px(m.frame_x + m.frame_w));
      labels += fmt::format(
          "<text x=\"{}\" y=\"{}\" font-size=\"10\" fill=\"#555555\" text-anchor=\"end\">{:g}"
          "</text>\n",
          px(m.frame_x - 5), px(y + 3.5), std::round(n / step) * step);
    }
    s += "</g>\n" + labels;
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#333333\" text-anchor=\"middle\">{} "
        "({})</text>\n",
        px(m.frame_x + m.frame_w / 2), px(m.frame_y + m.frame_h + 32), names.east, u);
    s += fmt::format(
        "<text x=\"{0}\" y=\"{1}\" font-size=\"11\" fill=\"#333333\" text-anchor=\"middle\" "
        "transform=\"rotate(-90 {0} {1})\">{2} ({3})</text>\n",
        px(m.frame_x - 58), px(m.frame_y + m.frame_h / 2), names.north, u);
  } else {
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"13\" fill=\"#8a1c1c\" text-anchor=\"middle\">No "
        "residuals: {}: {}</text>\n",
        px(m.frame_x + m.frame_w / 2), px(m.frame_y + m.frame_h / 2),
        status_name(r.estimate.status), esc(r.estimate.message()));
  }

  // Arrows first, then symbols and labels on top.
  s += "<g class=\"arrows\">\n";
  for (const MapPoint& p : pts) {
    const double x = m.x(p.xy(0)), y = m.y(p.xy(1));
    const Eigen::Vector2d d = drawn_vector(p, m);
    const double x2 = m.x(p.xy(0) + d(0)), y2 = m.y(p.xy(1) + d(1));
    arrow(s, x, y, x2, y2,
          p.p->check      ? kCheckArrow
          : p.p->rejected ? kRejectedColour
                          : kControlArrow,
          std::string(p.p->check ? "arrow check" : "arrow control") +
              (p.p->rejected ? " rejected" : "") + (p.clipped ? " clipped" : ""),
          p.p->id, p.clipped);
    s += "\n";
  }
  s += "</g>\n<g class=\"points\">\n";
  for (const MapPoint& p : pts) {
    const PointResidual& q = *p.p;
    const double x = m.x(p.xy(0)), y = m.y(p.xy(1));
    s += fmt::format("<g class=\"point {}{}\" data-id=\"{}\" transform=\"translate({},{})\">",
                     q.check ? "check" : "control", q.rejected ? " rejected" : "", esc(q.id), px(x),
                     px(y));
    s += fmt::format("<title>{} ({}): {} {:+.4f} {u}, {} {:+.4f} {u}, {} {:+.4f} {u}</title>",
                     esc(q.id), use_words(q), names.residual[0], q.residual_enu(0),
                     names.residual[1], q.residual_enu(1), names.residual[2], q.residual_enu(2),
                     fmt::arg("u", u));
    if (q.check) {
      circle(s, 5.0, kCheckColour);
    } else {
      triangle(s, 12.0, q.rejected ? kRejectedColour : kControlColour);
    }
    s += "</g>\n";
  }
  s += "</g>\n<g class=\"labels\" font-size=\"11\" fill=\"#1a1a1a\" stroke=\"#ffffff\" "
       "stroke-width=\"3\" stroke-linejoin=\"round\" paint-order=\"stroke\">\n";
  for (const MapPoint& p : pts) {
    // The label goes on the side away from the arrow, so the two do not overlap.
    const double x = m.x(p.xy(0)), y = m.y(p.xy(1));
    const bool left = p.v(0) > 0.0;
    const bool below = p.v(1) > 0.0;
    s += fmt::format(
        "<text class=\"label\" data-id=\"{}\" x=\"{}\" y=\"{}\" text-anchor=\"{}\">{}</text>\n",
        esc(p.p->id), px(x + (left ? -8.0 : 8.0)), px(y + (below ? 15.0 : -7.0)),
        left ? "end" : "start", esc(p.p->id) + (p.p->rejected ? " (rejected)" : ""));
    if (p.clipped) {  // the true length at the cut tip
      const Eigen::Vector2d d = drawn_vector(p, m);
      s += fmt::format(
          "<text class=\"cut-label\" data-id=\"{}\" x=\"{}\" y=\"{}\" fill=\"#555555\" "
          "font-size=\"10\">{:.3f} {} (cut)</text>\n",
          esc(p.p->id), px(m.x(p.xy(0) + d(0)) + 6.0), px(m.y(p.xy(1) + d(1)) + 4.0), p.v.norm(),
          u);
    }
  }
  s += "</g>\n";

  // Legend panel: north arrow, symbols, scale bars, RMS.
  const double lx = m.panel_x;
  double ly = m.frame_y;
  s += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ffffff\" stroke=\"#bbbbbb\" "
      "stroke-width=\"0.8\"/>\n",
      px(lx - 10), px(ly), px(kPanelW - 14), px(std::max(m.frame_h, 420.0)));
  {
    const double cx = lx + 18, top = ly + 14, bottom = ly + 58;
    s += fmt::format(
        "<g id=\"north-arrow\" data-points-to=\"{}\">"
        "<polygon points=\"{},{} {},{} {},{}\" fill=\"#1a1a1a\"/>"
        "<polygon points=\"{},{} {},{} {},{}\" fill=\"#ffffff\" stroke=\"#1a1a1a\" "
        "stroke-width=\"1\"/>"
        "<text x=\"{}\" y=\"{}\" font-size=\"13\" font-weight=\"bold\" text-anchor=\"middle\" "
        "fill=\"#1a1a1a\">{}</text></g>\n",
        esc(names.north_note), px(cx), px(top + 12), px(cx - 7), px(bottom), px(cx), px(bottom - 8),
        px(cx), px(top + 12), px(cx + 7), px(bottom), px(cx), px(bottom - 8), px(cx), px(top + 8),
        names.north_arrow);
    s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"10\" fill=\"#555555\">{}</text>\n",
                     px(lx + 36), px(ly + 40), esc(names.north_note));
    ly += 74;
  }
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" font-size=\"12\" font-weight=\"bold\" "
      "fill=\"#1a1a1a\">Legend</text>\n",
      px(lx), px(ly));
  ly += 20;
  s += fmt::format("<g class=\"legend-control\" transform=\"translate({},{})\">", px(lx + 8),
                   px(ly - 4));
  triangle(s, 12.0, kControlColour);
  s += fmt::format(
      "</g><text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#1a1a1a\">control point "
      "(in the fit)</text>\n",
      px(lx + 22), px(ly));
  ly += 20;
  s += fmt::format("<g class=\"legend-check\" transform=\"translate({},{})\">", px(lx + 8),
                   px(ly - 4));
  circle(s, 5.0, kCheckColour);
  s += fmt::format(
      "</g><text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#1a1a1a\">check point "
      "(not in the fit)</text>\n",
      px(lx + 22), px(ly));
  ly += 20;
  if (std::any_of(r.points.begin(), r.points.end(),
                  [](const PointResidual& p) { return p.rejected; })) {
    s += fmt::format("<g class=\"legend-rejected\" transform=\"translate({},{})\">", px(lx + 8),
                     px(ly - 4));
    triangle(s, 12.0, kRejectedColour);
    s += fmt::format(
        "</g><text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#1a1a1a\">rejected: not in "
        "the fit</text>\n",
        px(lx + 22), px(ly));
    ly += 20;
    arrow(s, lx, ly - 4, lx + 16, ly - 4, kRejectedColour, "legend-arrow-rejected", "", true);
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#1a1a1a\">rejected residual "
        "(dashed: cut)</text>\n",
        px(lx + 22), px(ly));
    ly += 20;
  }
  arrow(s, lx, ly - 4, lx + 16, ly - 4, kControlArrow, "legend-arrow", "");
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#1a1a1a\">residual v = "
      "control &#8722; fitted</text>\n",
      px(lx + 22), px(ly));
  ly += 16;
  s += fmt::format(
      "<text id=\"exaggeration\" x=\"{}\" y=\"{}\" font-size=\"11\" "
      "fill=\"#1a1a1a\">arrows exaggerated &#215;{}</text>\n",
      px(lx + 22), px(ly), factor_label(m.factor));
  ly += 30;

  // Map scale bar: the largest 1-2-5 length up to 170 px, four alternating segments.
  {
    const double len = floor_125(170.0 / m.k);
    const double w = len * m.k;
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" font-weight=\"bold\" "
        "fill=\"#1a1a1a\">Map scale</text>\n",
        px(lx), px(ly));
    ly += 10;
    s += fmt::format("<g id=\"map-scale-bar\" data-length-m=\"{:g}\">", len);
    for (int i = 0; i < 4; ++i) {
      s += fmt::format(
          "<rect class=\"bar\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"6\" fill=\"{}\" "
          "stroke=\"#1a1a1a\" stroke-width=\"0.8\"/>",
          px(lx + i * w / 4), px(ly), px(w / 4), i % 2 ? "#ffffff" : "#1a1a1a");
    }
    s += fmt::format(
        "<text class=\"scale-label\" x=\"{}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\" "
        "fill=\"#1a1a1a\">0</text><text class=\"scale-label\" x=\"{}\" y=\"{}\" font-size=\"10\" "
        "text-anchor=\"middle\" fill=\"#1a1a1a\">{}</text></g>\n",
        px(lx), px(ly + 19), px(lx + w), px(ly + 19), length_label(len, r.unit));
    ly += 42;
  }
  // Residual scale bar: the largest 1-2-5 residual whose exaggerated length fits 150 px.
  if (m.max_residual > 0.0) {
    const double len = floor_125(150.0 / (m.k * m.factor));
    const double w = len * m.k * m.factor;
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" font-weight=\"bold\" "
        "fill=\"#1a1a1a\">Residual scale (&#215;{})</text>\n",
        px(lx), px(ly), factor_label(m.factor));
    ly += 12;
    s += fmt::format("<g id=\"residual-scale-bar\" data-length-m=\"{:g}\">", len);
    s += fmt::format(
        "<line class=\"bar\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#1a1a1a\" "
        "stroke-width=\"2\"/><line x1=\"{0}\" y1=\"{3}\" x2=\"{0}\" y2=\"{4}\" stroke=\"#1a1a1a\" "
        "stroke-width=\"1\"/><line x1=\"{2}\" y1=\"{3}\" x2=\"{2}\" y2=\"{4}\" stroke=\"#1a1a1a\" "
        "stroke-width=\"1\"/>",
        px(lx), px(ly), px(lx + w), px(ly - 4), px(ly + 4));
    s += fmt::format(
        "<text class=\"scale-label\" x=\"{}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\" "
        "fill=\"#1a1a1a\">0</text><text class=\"scale-label\" x=\"{}\" y=\"{}\" font-size=\"10\" "
        "text-anchor=\"middle\" fill=\"#1a1a1a\">{}</text></g>\n",
        px(lx), px(ly + 17), px(lx + w), px(ly + 17), length_label(len, r.unit));
    ly += 42;
  }
  // RMS figures.
  s += fmt::format(
      "<text x=\"{}\" y=\"{}\" font-size=\"11\" font-weight=\"bold\" "
      "fill=\"#1a1a1a\">RMS (horizontal / vertical)</text>\n",
      px(lx), px(ly));
  ly += 16;
  for (const auto& [label, sum] :
       {std::pair<const char*, const ResidualSummary*>{"control", &r.control_summary},
        {"check", &r.check_summary}}) {
    if (sum->count == 0) continue;
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#1a1a1a\">{} ({}): {:.3f} / "
        "{:.3f} {}</text>\n",
        px(lx), px(ly), label, sum->count, sum->rms_horizontal, sum->rms_vertical, u);
    ly += 15;
  }
  if (r.control_summary.count > 0) {
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#1a1a1a\">largest: {} "
        "{:.3f} {}</text>\n",
        px(lx), px(ly), esc(r.control_summary.largest_id), r.control_summary.largest, u);
  }
  s += "</svg>\n";
  return s;
}

// ------------------------------------------------------------------------------------------
// The vertical residual chart (HTML page)

// Bars in mm for metres (survey residuals are millimetres), else in the report's unit. The axis
// range comes from the points not rejected; a rejected point's bar is grey and, when longer,
// cut at the axis end with its value printed there.
std::string vertical_chart_svg(const SolveReport& r) {
  const AxisNames names = axis_names(r.fit_frame);
  const bool metric = r.unit == LengthUnit::kMetre;
  const double to_display = metric ? 1000.0 : 1.0;
  const std::string unit = metric ? "mm" : unit_name(r);
  const std::size_t n = r.points.size();
  const bool any_rejected = std::any_of(r.points.begin(), r.points.end(),
                                        [](const PointResidual& p) { return p.rejected; });
  const double left = 70, top = 20,
               bar_step = std::clamp(720.0 / std::max<std::size_t>(n, 1), 14.0, 48.0);
  const double plot_w = bar_step * static_cast<double>(std::max<std::size_t>(n, 1));
  const double plot_h = 200, legend_y = top + plot_h + 76;
  const double width = std::max(left + plot_w + 20, any_rejected ? 820.0 : 480.0),
               height = legend_y + 16;
  double vmax = 0.0;
  for (const PointResidual& p : r.points) {
    if (!p.rejected) vmax = std::max(vmax, std::abs(p.residual_enu(2)));
  }
  const double vmax_d = vmax > 0.0 ? vmax * to_display : 1.0;
  const double tick = floor_125(vmax_d / 2.0);
  const int half_ticks = static_cast<int>(std::ceil(vmax_d / tick));
  const double lim = half_ticks * tick;  // axis from -lim to +lim display units
  const double k = plot_h / 2.0 / lim, y0 = top + plot_h / 2.0;
  std::string s;
  s += fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" class=\"vertical-chart\" "
      "width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" font-family=\"{2}\">\n",
      px(width), px(height), kFont);
  s += fmt::format("<title>Vertical residuals {} per point</title>\n", names.residual[2]);
  s += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#f7f8f5\" stroke=\"#3a3a3a\" "
      "stroke-width=\"1\"/>\n",
      px(left), px(top), px(plot_w), px(plot_h));
  for (int i = -half_ticks; i <= half_ticks; ++i) {
    const double t = i * tick;
    const double y = y0 - k * t;
    s += fmt::format(
        "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#d6d9d0\" "
        "stroke-width=\"0.8\"/><text x=\"{3}\" y=\"{4}\" font-size=\"10\" fill=\"#555555\" "
        "text-anchor=\"end\">{5:g}</text>\n",
        px(left), px(y), px(left + plot_w), px(left - 5), px(y + 3.5), std::round(t * 1e6) / 1e6);
  }
  s += fmt::format(
      "<line class=\"zero-line\" x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"#1a1a1a\" "
      "stroke-width=\"1.2\"/>\n",
      px(left), px(y0), px(left + plot_w));
  s += fmt::format(
      "<text x=\"{0}\" y=\"{1}\" font-size=\"11\" fill=\"#333333\" text-anchor=\"middle\" "
      "transform=\"rotate(-90 {0} {1})\">{2} ({3})</text>\n",
      px(22), px(y0), names.residual[2], unit);
  for (std::size_t i = 0; i < n; ++i) {
    const PointResidual& p = r.points[i];
    const double v = p.residual_enu(2) * to_display;
    const double x = left + bar_step * (static_cast<double>(i) + 0.5);
    const bool cut = std::abs(v) > lim;
    const double h = std::min(std::abs(v), lim) * k, bw = bar_step * 0.6;
    const char* fill = p.check ? kCheckColour : p.rejected ? kRejectedColour : kControlColour;
    s += fmt::format(
        "<rect class=\"bar {}{}{}\" data-id=\"{}\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" "
        "fill=\"{}\"{}><title>{} ({}): {} {:+.1f} {}</title></rect>\n",
        p.check ? "check" : "control", p.rejected ? " rejected" : "", cut ? " clipped" : "",
        esc(p.id), px(x - bw / 2), px(v >= 0 ? y0 - h : y0), px(bw), px(h), fill,
        p.rejected ? " stroke=\"#1a1a1a\" stroke-width=\"0.8\" stroke-dasharray=\"3 2\"" : "",
        esc(p.id), use_words(p), names.residual[2], v, unit);
    if (cut) {  // the bar runs off the axis: say by how much
      s += fmt::format(
          "<text class=\"cut-label\" data-id=\"{}\" x=\"{}\" y=\"{}\" font-size=\"9\" "
          "fill=\"#1a1a1a\" text-anchor=\"middle\">{:+.0f}</text>\n",
          esc(p.id), px(x), px(v >= 0 ? top + 10 : top + plot_h - 3), v);
    }
    s += fmt::format(
        "<text x=\"{0}\" y=\"{1}\" font-size=\"10\" fill=\"#1a1a1a\" text-anchor=\"end\" "
        "transform=\"rotate(-50 {0} {1})\">{2}</text>\n",
        px(x + 3), px(top + plot_h + 12), esc(p.id));
  }
  // Legend: what the colours mean.
  double lx = left;
  auto entry = [&](const char* cls, const char* fill, const char* extra, const char* text) {
    s += fmt::format(
        "<g class=\"{}\"><rect x=\"{}\" y=\"{}\" width=\"10\" height=\"10\" fill=\"{}\"{}/>"
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" fill=\"#1a1a1a\">{}</text></g>\n",
        cls, px(lx), px(legend_y - 9), fill, extra, px(lx + 14), px(legend_y), text);
    lx += 14 + 6.2 * static_cast<double>(std::string_view(text).size()) + 22;
  };
  entry("legend-control", kControlColour, "", "control (in the fit)");
  entry("legend-check", kCheckColour, "", "check (not in the fit)");
  if (any_rejected) {
    entry("legend-rejected", kRejectedColour,
          " stroke=\"#1a1a1a\" stroke-width=\"0.8\" stroke-dasharray=\"3 2\"",
          "rejected (not in the fit; cut bars show their value)");
  }
  s += "</svg>\n";
  return s;
}

// ------------------------------------------------------------------------------------------
// The HTML page

constexpr const char* kCss = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; color: #1a1a1a; margin: 0;
       background: #eef0ea; }
main { max-width: 1120px; margin: 0 auto; padding: 24px 32px 48px; background: #ffffff; }
h1 { font-size: 22px; margin: 0 0 4px; }
h3 { font-size: 14px; margin: 18px 0 6px; }
h2 { font-size: 16px; margin: 28px 0 8px; padding-bottom: 3px; border-bottom: 2px solid #1f5fa8; }
p.sub { color: #555555; margin: 0 0 12px; }
table { border-collapse: collapse; font-size: 13px; margin: 6px 0; }
th, td { padding: 3px 10px; border-bottom: 1px solid #dddddd; text-align: left; }
th { background: #f0f2ec; }
td.n { text-align: right; font-family: "DejaVu Sans Mono", monospace; white-space: nowrap; }
tr.check td { background: #fff6ec; }
tr.flag td { color: #8a1c1c; font-weight: bold; }
.status-ok { color: #1b6e20; font-weight: bold; }
.status-bad { color: #8a1c1c; font-weight: bold; }
.note { color: #555555; font-size: 12px; }
figure { margin: 8px 0; overflow-x: auto; }
code { font-family: "DejaVu Sans Mono", monospace; font-size: 12px; }
)";

std::string row(std::initializer_list<std::string> cells, const char* cls = nullptr) {
  std::string s = cls ? fmt::format("<tr class=\"{}\">", cls) : std::string("<tr>");
  bool first = true;
  for (const std::string& c : cells) {
    s += first ? "<th>" + c + "</th>" : "<td>" + c + "</td>";
    first = false;
  }
  return s + "</tr>\n";
}

std::string num_cell(double v, const char* f = "{:.4f}") {
  return "<td class=\"n\">" + fmt::format(fmt::runtime(f), v) + "</td>";
}

/// The refinement's precision report, when one was computed and is usable.
const AdjustmentStatistics* statistics(const SolveReport& r) {
  if (!r.refinement || !r.refinement->ok() || !r.refinement->statistics) return nullptr;
  return r.refinement->statistics->ok() ? &*r.refinement->statistics : nullptr;
}

/// The ids, comma separated and escaped.
std::string id_list(const std::vector<std::string>& ids) {
  std::string out;
  for (const std::string& id : ids) out += (out.empty() ? "" : ", ") + esc(id);
  return out;
}

/// How the final transform came about, in words.
std::string final_origin(const SolveReport& r) {
  if (!r.refinement) return fmt::format("the closed form {}", method_name(r.method));
  const char* how = r.snooping ? "data snooping, then a least-squares adjustment"
                    : r.ransac ? "RANSAC, then a least-squares adjustment"
                    : r.request.adjustment.loss.type != LossType::kSquared
                        ? "a robust adjustment"
                        : "a least-squares adjustment";
  return fmt::format("{} on {} points", how, r.fitted_count());
}

std::string job_section(const SolveReport& r) {
  const SolveRequest& q = r.request;
  std::string s = "<h2>Job</h2>\n<table>\n";
  s += row(
      {"model", "<code>" + esc(q.model_path) + "</code> (" + esc(to_string(q.model_frame)) + ")"});
  s += row({"control", "<code>" + esc(q.control_path) + "</code> (" +
                           esc(to_string(q.control_frame)) +
                           "): " + esc(frame_words(q.control_frame, q.local_unit))});
  s += row({"fit frame", "<code>" + esc(to_string(r.fit_frame)) +
                             "</code>: " + esc(frame_words(r.fit_frame, r.unit))});
  s += row({"units", r.unit == LengthUnit::kUnknown
                         ? std::string("unknown: a local control frame whose unit was not "
                                       "stated (<code>--units m|ft|usft</code>); lengths are "
                                       "in the control file's units")
                         : std::string(unit_name(r))});
  std::string method =
      fmt::format("{} ({} transform", method_name(r.method), transform_type_name(q.transform_type));
  if (q.transform_type == TransformType::kSimilarity)
    method += fmt::format(", {} scale", scale_mode_name(q.scale_mode));
  method += ")";
  if (r.refinement) method += "; final transform: " + final_origin(r);
  s += row({"method", esc(method)});
  s += row({"weights of the final fit", esc(weights_description(r))});
  const std::vector<std::string> rejected = r.rejected_ids();
  s +=
      row({"points",
           rejected.empty()
               ? fmt::format("{} control, {} check", r.fitted_count(), r.check_summary.count)
               : fmt::format("{} control, of them {} in the final fit and {} rejected "
                             "({}); {} check",
                             r.fitted_count() + static_cast<int>(rejected.size()), r.fitted_count(),
                             rejected.size(), id_list(rejected), r.check_summary.count)});
  if (!q.check_ids.empty()) s += row({"check ids", id_list(q.check_ids)});
  s += row({"status",
            fmt::format("<span class=\"{}\">{}</span>: {}", r.ok() ? "status-ok" : "status-bad",
                        status_name(r.estimate.status), esc(r.estimate.message()))});
  if (!r.adjustment_error().empty()) {
    s += row(
        {"adjustment", "<span class=\"status-bad\">failed</span>: " + esc(r.adjustment_error())});
  }
  if (r.snooping) {
    std::string removed;
    for (const PointResidual& p : r.points) {
      if (p.removal_order == 0) continue;
      removed +=
          fmt::format("{}{}. {} (test statistic {:.2f} &gt; {:.2f})", removed.empty() ? ": " : "; ",
                      p.removal_order, esc(p.id), p.removal_statistic, p.removal_critical);
    }
    s +=
        row({"data snooping", fmt::format("before the final adjustment, {} point(s) removed{}{}",
                                          r.snooping->removals.size(), removed,
                                          r.snooping->ok() ? "" : "; " + esc(r.snooping->reason))});
  }
  if (r.ransac) {
    s += row({"RANSAC", fmt::format("before the final adjustment: {} inliers after {} samples, {} "
                                    "rejected{}{}",
                                    r.ransac->num_inliers, r.ransac->iterations, rejected.size(),
                                    rejected.empty() ? "" : " (" + id_list(rejected) + ")",
                                    r.ransac->ok() ? "" : "; " + esc(r.ransac->reason))});
  }
  for (const std::string& w : r.warnings) {
    s += row({"warning", "<span class=\"status-bad\">" + esc(w) + "</span>"});
  }
  if (!r.only_in_model.empty()) {
    s += row({"only in model (unused)", id_list(r.only_in_model)});
  }
  if (!r.only_in_control.empty()) {
    s += row({"only in control (unused)", id_list(r.only_in_control)});
  }
  return s + "</table>\n";
}

/// The parameter table of one transform; `st` adds the precision of the final adjustment.
std::string transform_table(const SolveReport& r, const SimilarityTransform& t,
                            const AffineTransform& a, const AdjustmentStatistics* st) {
  const char* u = unit_name(r);
  std::string s = "<table>\n";
  if (!orthogonal_kind(r)) {
    for (int i = 0; i < 3; ++i) {
      s += "<tr><th>" + std::string(i == 0 ? "A" : "") + "</th>" +
           num_cell(a.linear(i, 0), "{:.12f}") + num_cell(a.linear(i, 1), "{:.12f}") +
           num_cell(a.linear(i, 2), "{:.12f}") + "</tr>\n";
    }
    s += fmt::format("<tr><th>translation t ({})</th>", u) + num_cell(a.translation(0)) +
         num_cell(a.translation(1)) + num_cell(a.translation(2)) + "</tr>\n</table>\n";
    return s;
  }
  // ppm is the unit of a Helmert scale near 1; for a model's arbitrary scale it means nothing.
  s += "<tr><th>scale s</th>" + num_cell(t.scale, "{:.12f}") +
       (std::abs(t.scale - 1.0) < 0.01
            ? "<td class=\"n\" colspan=\"2\">" +
                  fmt::format("s &#8722; 1 = {:.3f} ppm", (t.scale - 1.0) * 1e6) + "</td>"
            : std::string()) +
       (st && r.request.transform_type == TransformType::kSimilarity
            ? fmt::format("<td class=\"n\">&#177; {:.3f} ppm</td>", st->scale_sd_ppm)
            : std::string()) +
       "</tr>\n";
  for (int i = 0; i < 3; ++i) {
    s += "<tr><th>" + std::string(i == 0 ? "rotation R" : "") + "</th>" +
         num_cell(t.rotation(i, 0), "{:.12f}") + num_cell(t.rotation(i, 1), "{:.12f}") +
         num_cell(t.rotation(i, 2), "{:.12f}") + "</tr>\n";
  }
  if (t.rotation.determinant() > 0.0) {
    const Eigen::Quaterniond qu = quaternion_from_rotation(t.rotation);
    const OmegaPhiKappa opk = omega_phi_kappa_from_rotation(t.rotation);
    s += "<tr><th>quaternion (w, x, y, z)</th>" + num_cell(qu.w(), "{:.12f}") +
         num_cell(qu.x(), "{:.12f}") + num_cell(qu.y(), "{:.12f}") + num_cell(qu.z(), "{:.12f}") +
         "</tr>\n";
    s += "<tr><th>&#969;, &#966;, &#954; (deg)</th>" + num_cell(opk.omega * kRadToDeg, "{:.8f}") +
         num_cell(opk.phi * kRadToDeg, "{:.8f}") + num_cell(opk.kappa * kRadToDeg, "{:.8f}") +
         "</tr>\n";
    if (st) {
      s += "<tr><th>rotation &#177; (arc-seconds, about the fit frame's x, y, z)</th>" +
           num_cell(st->rotation_sd_arcsec(0), "{:.3f}") +
           num_cell(st->rotation_sd_arcsec(1), "{:.3f}") +
           num_cell(st->rotation_sd_arcsec(2), "{:.3f}") + "</tr>\n";
    }
  } else {
    s += "<tr><th>det R = &#8722;1</th><td colspan=\"3\">a reflection: no quaternion or "
         "&#969;-&#966;-&#954;</td></tr>\n";
  }
  s += fmt::format("<tr><th>translation t ({})</th>", u) + num_cell(t.translation(0)) +
       num_cell(t.translation(1)) + num_cell(t.translation(2)) + "</tr>\n";
  if (st) {
    s += fmt::format("<tr><th>translation &#177; ({}, of t)</th>", u) +
         num_cell(st->origin_translation_sd_m(0)) + num_cell(st->origin_translation_sd_m(1)) +
         num_cell(st->origin_translation_sd_m(2)) + "</tr>\n";
    s += fmt::format("<tr><th>shift &#177; at the model centroid ({})</th>", u) +
         num_cell(st->translation_sd_m(0)) + num_cell(st->translation_sd_m(1)) +
         num_cell(st->translation_sd_m(2)) + "</tr>\n";
  }
  return s + "</table>\n";
}

std::string parameters_section(const SolveReport& r) {
  std::string s = "<h2>Transform parameters</h2>\n";
  if (!r.ok()) {
    return s + "<p class=\"status-bad\">No transform: the data cannot determine it (" +
           std::string(status_name(r.estimate.status)) + ").</p>\n";
  }
  const AdjustmentStatistics* st = statistics(r);
  s += std::string(
           "<p class=\"final-transform\">The final transform, used for every residual "
           "below and for the transform file: ") +
       (orthogonal_kind(r) ? "fit = s &#183; R &#183; model + t" : "fit = A &#183; model + t") +
       " in the fit frame <code>" + esc(to_string(r.fit_frame)) + "</code>, from " +
       esc(final_origin(r)) + ".</p>\n";
  s += transform_table(r, r.final_similarity(), r.fit_from_source(), st);
  if (st) {
    s += "<p class=\"note\">&#177;: a-posteriori standard deviations (1 &#963;) of the "
         "least-squares adjustment" +
         std::string(r.apriori_sigmas ? ""
                                      : "; no a-priori sigmas were given, so they rest on "
                                        "the residuals alone") +
         ".</p>\n";
  }
  if (orthogonal_kind(r)) {
    s += "<p class=\"note\">R = Rx(&#969;) Ry(&#966;) Rz(&#954;), active rotations of column "
         "vectors; quaternion Hamilton, w &#8805; 0.</p>\n";
  }
  const SimilarityTransform t = r.final_similarity();
  if (orthogonal_kind(r) && r.fit_frame.kind == FrameKind::kEcef &&
      t.rotation.determinant() > 0.0) {
    s += "<table>\n";
    for (HelmertConvention c :
         {HelmertConvention::kPositionVector, HelmertConvention::kCoordinateFrame}) {
      s += row({std::string("PROJ (") + helmert_convention_name(c) + ")",
                "<code>" + esc(proj_helmert_string(helmert_from_transform(t, c))) + "</code>"});
    }
    s += "</table>\n";
  }
  if (r.refinement) {
    const std::vector<std::string> later = r.rejected_ids();
    s += "<h3>Initial estimate</h3>\n";
    s += fmt::format(
        "<p class=\"initial-estimate\">The closed form {} on all {} control points{}, {} "
        "weights: where the adjustment started. Not used for the residuals.</p>\n",
        method_name(r.method), r.estimate.diagnostics.num_points,
        later.empty() ? std::string() : " (" + id_list(later) + " included, rejected later)",
        r.request.weighting == Weighting::kSigma ? "1/&#963;&#178;" : "unit");
    s += transform_table(r, r.estimate.similarity, r.estimate.affine, nullptr);
  }
  return s;
}

std::string residual_table(const SolveReport& r) {
  const AxisNames names = axis_names(r.fit_frame);
  const char* u = unit_name(r);
  std::string s = "<h2>Residuals</h2>\n";
  if (r.points.empty()) return s + "<p>No residuals.</p>\n";
  s += fmt::format(
      "<p class=\"sub\">v = control &#8722; fitted model (the final transform), {}; {}, {} "
      "horizontal, {} vertical</p>\n",
      r.unit == LengthUnit::kMetre ? "metres" : u, names.residual[0], names.residual[1],
      names.residual[2]);
  auto any = [&](auto pred) { return std::any_of(r.points.begin(), r.points.end(), pred); };
  const bool has_w = any([](const PointResidual& p) { return p.w_max.has_value(); });
  const bool has_r = any([](const PointResidual& p) { return p.redundancy.has_value(); });
  const bool has_loo = any([](const PointResidual& p) { return p.loo_residual_enu.has_value(); });
  const AdjustmentStatistics* st = statistics(r);
  s += "<table>\n<tr><th>id</th><th>use</th><th>weight</th>";
  for (const char* c : names.residual) s += fmt::format("<th>{} ({})</th>", c, u);
  s += fmt::format("<th>horizontal ({0})</th><th>3-D ({0})</th>", u);
  if (has_w) s += "<th>|w| max</th>";
  if (has_r) s += "<th>r<sub>i</sub></th>";
  if (has_loo) s += fmt::format("<th>left out: horizontal, vertical ({})</th>", u);
  s += "</tr>\n";
  for (const PointResidual& p : r.points) {
    const bool largest = (!p.check && p.id == r.control_summary.largest_id) ||
                         (p.check && p.id == r.check_summary.largest_id);
    // Flagged: the w-test rejects the point, or snooping/RANSAC removed it.
    const bool flag = p.rejected || p.w_rejected;
    s += fmt::format("<tr class=\"{}{}{}{}\"><td>{}</td><td>{}</td>", p.check ? "check" : "control",
                     p.rejected ? " rejected" : "", largest ? " largest" : "", flag ? " flag" : "",
                     esc(p.id),
                     p.check      ? "check"
                     : p.rejected ? "rejected"
                                  : "control");
    s += num_cell(p.weight, "{:.4g}") + num_cell(p.residual_enu(0)) + num_cell(p.residual_enu(1)) +
         num_cell(p.residual_enu(2)) + num_cell(p.horizontal()) + num_cell(p.norm());
    if (has_w) s += p.w_max ? num_cell(*p.w_max, "{:.2f}") : std::string("<td></td>");
    if (has_r) s += p.redundancy ? num_cell(*p.redundancy, "{:.2f}") : std::string("<td></td>");
    if (has_loo) {
      s += p.loo_residual_enu
               ? fmt::format("<td class=\"n\">{:.4f}, {:.4f}</td>",
                             p.loo_residual_enu->head<2>().norm(), (*p.loo_residual_enu)(2))
               : std::string("<td></td>");
    }
    s += "</tr>\n";
  }
  s += "</table>\n";
  if (has_w && st && st->blunder_test == BlunderTest::kPerComponent) {
    s += fmt::format(
        "<p class=\"note\">|w| max: Baarda's normalised residual in the final adjustment; the "
        "test at &#945;<sub>0</sub> = {:g} rejects |w| &gt; {:.2f} (flagged red, as are the "
        "points rejected before it, which have no |w|).{}</p>\n",
        st->blunder_alpha, st->blunder_critical,
        r.apriori_sigmas ? ""
                         : " No a-priori sigmas were given: the test is "
                           "not meaningful.");
  }
  s += "<h2>RMS</h2>\n<table>\n<tr><th>group</th><th>n</th>";
  for (const char* c : names.residual) s += fmt::format("<th>{} ({})</th>", c, u);
  s += fmt::format(
      "<th>horizontal ({0})</th><th>vertical ({0})</th><th>3-D ({0})</th><th>largest</th></tr>\n",
      u);
  for (const auto& [label, sum] :
       {std::pair<const char*, const ResidualSummary*>{"control", &r.control_summary},
        {"check", &r.check_summary}}) {
    if (sum->count == 0) continue;
    s += fmt::format("<tr><td>{}</td><td class=\"n\">{}</td>", label, sum->count) +
         num_cell(sum->rms_enu(0)) + num_cell(sum->rms_enu(1)) + num_cell(sum->rms_enu(2)) +
         num_cell(sum->rms_horizontal) + num_cell(sum->rms_vertical) + num_cell(sum->rms_3d) +
         fmt::format("<td>{} ({:.4f} {})</td></tr>\n", esc(sum->largest_id), sum->largest, u);
  }
  return s + "</table>\n";
}

std::string diagnostics_section(const SolveReport& r) {
  const Diagnostics& d = r.diagnostics();
  std::string s = "<h2>Diagnostics</h2>\n";
  s += fmt::format("<p class=\"sub\">Geometry of the {} points of the {}.</p>\n<table>\n",
                   d.num_points, r.final_diagnostics ? "final fit" : "fit");
  auto vec = [](const Eigen::Vector3d& v) {
    return fmt::format(
        "<td class=\"n\">{:.4g}</td><td class=\"n\">{:.4g}</td>"
        "<td class=\"n\">{:.4g}</td>",
        v(0), v(1), v(2));
  };
  s += "<tr><th>model extent (RMS, principal axes)</th>" + vec(d.source_extent) + "</tr>\n";
  s += fmt::format("<tr><th>control extent (RMS, principal axes, {})</th>", unit_name(r)) +
       vec(d.target_extent) + "</tr>\n";
  s += "<tr><th>singular values of M / W</th>" + vec(d.cross_singular_values) + "</tr>\n";
  s += fmt::format("<tr><th>sign det M</th><td class=\"n\">{}</td></tr>\n", d.cross_det_sign);
  s += fmt::format("<tr><th>uniqueness gap</th><td class=\"n\">{:.3g}</td></tr>\n",
                   d.uniqueness_gap);
  s += fmt::format("<tr><th>model condition</th><td class=\"n\">{:.3g}</td></tr>\n",
                   d.source_condition);
  s += fmt::format(
      "<tr><th>points in the fit, weight sum</th><td class=\"n\">{}</td>"
      "<td class=\"n\">{:.4g}</td></tr>\n",
      d.num_points, d.weight_sum);
  return s + "</table>\n";
}

std::string adjustment_section(const SolveReport& r) {
  const AdjustmentStatistics* st = statistics(r);
  if (!st) return {};
  std::string s = "<h2>Final least-squares adjustment</h2>\n";
  const std::vector<std::string> removed = r.rejected_ids();
  if (!removed.empty()) {
    s += fmt::format(
        "<p class=\"sub\">On the {} points left after {} removed {}; every line below describes "
        "this final adjustment.</p>\n",
        st->num_points, r.snooping ? "data snooping" : "RANSAC", id_list(removed));
  }
  s += "<table>\n";
  s += fmt::format(
      "<tr><th>points, observations, parameters, redundancy</th><td class=\"n\">{}, "
      "{}, {}, {}</td></tr>\n",
      st->num_points, st->num_observations, st->num_parameters, st->redundancy);
  s += row({"weights", esc(weights_description(r))});
  if (r.request.adjustment.loss.type != LossType::kSquared) {
    s += row({"loss", fmt::format("robust, scale {:g} {}; the statistics weight every point "
                                  "fully at the robust optimum",
                                  r.request.adjustment.loss.scale_m, unit_name(r))});
  }
  s += fmt::format(
      "<tr><th>&#963;<sub>0</sub> (a posteriori)</th><td class=\"n\">{:.4f}</td>"
      "</tr>\n",
      st->sigma0);
  s += fmt::format(
      "<tr><th>global test (&#945; = {:g})</th><td class=\"n\">&#937; = {:.3f} in "
      "[{:.3f}, {:.3f}]: <span class=\"{}\">{}</span></td></tr>\n",
      st->global_alpha, st->weighted_square_sum, st->chi2_lower, st->chi2_upper,
      st->global_test_passed ? "status-ok" : "status-bad",
      st->global_test_passed ? "passed" : "failed");
  if (const std::string advice = global_test_advice(*st); !advice.empty()) {
    s += "<tr><th>if the global test fails</th><td>" + esc(advice) + "</td></tr>\n";
  }
  std::vector<std::string> flagged;
  for (const PointResidual& p : r.points) {
    if (p.w_rejected) flagged.push_back(p.id);
  }
  s += fmt::format(
      "<tr><th>blunder test</th><td class=\"blunder-test\">on the {} points of the final fit: "
      "{}{}; {}</td></tr>\n",
      st->num_points,
      flagged.empty() ? std::string("rejects no point")
                      : "rejects " + id_list(flagged) + " (still in the fit; --snoop removes them)",
      removed.empty() ? std::string() : " (after removing " + id_list(removed) + ")",
      r.apriori_sigmas ? "a-priori sigmas from the files"
                       : "no a-priori sigmas: tests not meaningful");
  return s + "</table>\n";
}

std::string certificate_section(const SolveReport& r) {
  const OptimalityCertificate* c = r.certificate  ? &*r.certificate
                                   : r.refinement ? &r.refinement->certificate
                                                  : nullptr;
  if (!c && !r.certificate_skipped.empty()) {
    return "<h2>Optimality certificate of the closed form</h2>\n<p class=\"sub\">" +
           esc(r.certificate_skipped) + ".</p>\n";
  }
  if (!c) return {};
  std::string s = "<h2>Optimality certificate of the closed form</h2>\n";
  s += "<p class=\"sub\">Ceres started from the closed form on the same problem: a relative cost "
       "decrease and a relative gradient at rounding level (~1e-15) certify that the closed form "
       "is the least-squares optimum.</p>\n<table>\n";
  s += "<tr><th></th><th>start</th><th>end</th></tr>\n";
  s += "<tr><th>cost F</th>" + num_cell(c->initial_cost, "{:.6e}") +
       num_cell(c->final_cost, "{:.6e}") + "</tr>\n";
  s += "<tr><th>gradient max-norm</th>" + num_cell(c->initial_gradient_max_norm, "{:.3e}") +
       num_cell(c->final_gradient_max_norm, "{:.3e}") + "</tr>\n";
  s += "<tr><th>relative gradient</th>" + num_cell(c->initial_relative_gradient, "{:.3e}") +
       num_cell(c->final_relative_gradient, "{:.3e}") + "</tr>\n";
  s += "<tr><th>relative cost decrease</th>" + num_cell(c->relative_cost_decrease, "{:.3e}") +
       "<td></td></tr>\n";
  s += fmt::format("<tr><th>iterations, termination</th><td colspan=\"2\">{}, {}</td></tr>\n",
                   c->iterations, esc(c->termination));
  return s + "</table>\n";
}

}  // namespace

std::string residual_map_svg(const SolveReport& report) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n" + map_svg_element(report);
}

std::string html_report(const SolveReport& r) {
  std::string s;
  s += "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n"
       "<meta charset=\"utf-8\"/>\n";
  s += "<title>georient solve: " + esc(r.request.control_path) + "</title>\n";
  s += "<style>" + std::string(kCss) + "</style>\n</head>\n<body>\n<main>\n";
  s += "<h1>Georeferencing QA report</h1>\n";
  s += "<p class=\"sub\">georient solve &#8212; model <code>" + esc(r.request.model_path) +
       "</code> on control <code>" + esc(r.request.control_path) + "</code></p>\n";
  // Who made this page, when and how: a signed QA report must say.
  s += "<table class=\"provenance\">\n";
  s += row({"created (UTC)", "<time class=\"created\" datetime=\"" + esc(r.created_utc) + "\">" +
                                 esc(r.created_utc) + "</time>"});
  s += row({"software", "georient " GEORIENT_VERSION});
  if (!r.request.command_line.empty()) {
    s += row({"command line",
              "<code class=\"command-line\">" + esc(r.request.command_line) + "</code>"});
  }
  s += row({"control frame", "<span class=\"frame-words\">" +
                                 esc(frame_words(r.request.control_frame, r.request.local_unit)) +
                                 "</span>"});
  s += "</table>\n";
  s += job_section(r);
  s += parameters_section(r);
  s += "<h2>Horizontal residual map</h2>\n";
  s += "<p class=\"sub\">Each arrow starts at the surveyed point and shows its horizontal "
       "residual v = control &#8722; fitted model, exaggerated by the factor on the map. Arrows "
       "that point the same way reveal a systematic error (a shift or rotation left in the "
       "data); one long arrow among short ones is a blunder; long arrows at check points only "
       "mean the control does not represent the block.</p>\n";
  s += "<figure>\n" + map_svg_element(r) + "</figure>\n";
  s += "<h2>Vertical residuals</h2>\n";
  if (r.points.empty()) {
    s += "<p>No residuals.</p>\n";
  } else {
    s += "<figure>\n" + vertical_chart_svg(r) + "</figure>\n";
  }
  s += residual_table(r);
  s += adjustment_section(r);
  s += diagnostics_section(r);
  s += certificate_section(r);
  s += "<p class=\"note\">Conventions: fit = s R model + t; residual v = control &#8722; fitted "
       "model in the local horizon of each point (grid axes for a grid fit, x y z for a local "
       "fit).</p>\n";
  s += "</main>\n</body>\n</html>\n";
  return s;
}

std::string geojson(const SolveReport& r) {
  using nlohmann::json;
  if (!is_geographic(r.fit_frame)) {
    throw Error("GeoJSON needs WGS84 coordinates, but the fit frame is local (control frame '" +
                to_string(r.request.control_frame) +
                "'): give an Earth-tied control frame (geodetic, utm:..., ecef, enu:...)");
  }
  // Rounding: 1e-9 degree is 0.1 mm on the ground, the resolution of the best survey files.
  // Multiplying and dividing by an exact power of ten gives the double nearest the rounded
  // decimal, so the JSON shows it in its short form (8.493912116, not 8.4939121160000006).
  auto round_to = [](double v, double digits) {
    const double p = std::pow(10.0, digits);
    return std::round(v * p) / p;
  };
  const Frame wgs84 = Frame::geodetic(Ellipsoid::kWgs84);
  json features = json::array();
  for (const PointResidual& p : r.points) {
    const Eigen::Vector3d llh = from_ecef(wgs84, to_ecef(r.fit_frame, p.control));
    json props = {{"id", p.id},
                  {"use", p.check ? "check" : "control"},
                  {"dE", round_to(p.residual_enu(0), 5)},
                  {"dN", round_to(p.residual_enu(1), 5)},
                  {"dU", round_to(p.residual_enu(2), 5)},
                  {"horizontal", round_to(p.horizontal(), 5)},
                  {"residual_3d", round_to(p.norm(), 5)},
                  {"weight", p.weight}};
    if (p.rejected) props["rejected"] = true;
    if (p.w_max) props["w_max"] = round_to(*p.w_max, 3);
    if (p.redundancy) props["redundancy"] = round_to(*p.redundancy, 3);
    if (p.loo_residual_enu) {
      props["loo_dE"] = round_to((*p.loo_residual_enu)(0), 5);
      props["loo_dN"] = round_to((*p.loo_residual_enu)(1), 5);
      props["loo_dU"] = round_to((*p.loo_residual_enu)(2), 5);
    }
    features.push_back(
        {{"type", "Feature"},
         {"geometry",
          {{"type", "Point"},
           {"coordinates", {round_to(llh(1), 9), round_to(llh(0), 9), round_to(llh(2), 4)}}}},
         {"properties", props}});
  }
  json j = {{"type", "FeatureCollection"}, {"features", features}};
  // Foreign members (RFC 7946 §6.1): what the residuals belong to.
  j["georient"] = {
      {"control", r.request.control_path},
      {"control_frame", to_string(r.request.control_frame)},
      {"fit_frame", to_string(r.fit_frame)},
      {"method", std::string(method_name(r.method)) + (r.refinement ? "+refined" : "")},
      {"transform",
       r.refinement ? "final: " + final_origin(r) : std::string("final: the closed form")},
      {"unit", unit_name(r)},
      {"rejected", r.rejected_ids()},
      {"status", status_name(r.estimate.status)},
      {"reason", r.estimate.message()},
      {"residual",
       "control - fitted model (the final transform), metres, local "
       "horizon of each point"}};
  return j.dump(1) + "\n";
}

}  // namespace georient
