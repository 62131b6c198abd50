// Private to the QA renderings (not installed): what the residual map, the vertical chart
// (qa_residual_map.cpp) and the HTML page (qa_report.cpp) share: the small SVG builder and the
// words for frames, axes and lengths (qa_svg.cpp).
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "georient/qa_report.hpp"

namespace georient::qa_report_internal {

inline constexpr double kRadToDeg = 180.0 / M_PI;
inline constexpr const char* kFont = "DejaVu Sans, Helvetica, Arial, sans-serif";
inline constexpr const char* kControlColour = "#1f5fa8";  // control: blue triangles
inline constexpr const char* kCheckColour = "#d9731a";    // check: orange circles
inline constexpr const char* kControlArrow = "#173f73";
inline constexpr const char* kCheckArrow = "#a34f00";
inline constexpr const char* kRejectedColour =
    "#8c8c8c";  // control points rejected by snooping/RANSAC

/// Escapes the five XML special characters, for element text and attribute values alike.
std::string esc(std::string_view s);

/// Pixel coordinates with 0.01 px resolution (more is noise, less would show in the tests).
std::string px(double v);

/// The nearest of {1, 1.5, 2, 2.5, 3, 4, 5, 6, 8} x 10^k to x > 0 on a log scale.
double round_number(double x);

/// The largest of {1, 2, 5} x 10^k that is <= x > 0 (scale bars read best in 1-2-5 steps).
double floor_125(double x);

/// The multiples k * step (k integer) from the first one >= lo up to hi, for grid lines.
/// Counted with an integer and formed as k * step: repeated addition would drift.
std::vector<double> multiples_in(double lo, double hi, double step);

/// A length with a unit that reads well: "500 m", "2 km", "5 cm", "2 mm"; in another unit the
/// number and the unit's name ("20 ft", "0.05 units").
std::string length_label(double metres, LengthUnit unit = LengthUnit::kMetre);

/// A factor for display: "500", "1500", "0.25".
std::string factor_label(double f);

bool orthogonal_kind(const SolveReport& r);

const char* use_words(const PointResidual& p);

/// The last component of a path, for captions (the full path is in the HTML job table).
std::string base_name(const std::string& path);

/// A frame in words, for the HTML header: "WGS84 geodetic latitude, longitude, ellipsoidal
/// height", "UTM zone 32N on WGS84", ...; a local frame with its unit (`unit`) when known.
std::string frame_words(const Frame& f, LengthUnit unit);

/// A short description of a frame for captions: the ENU origin in readable precision.
std::string frame_caption(const Frame& f);

/// Names of the map axes and of the three residual components, by fit frame.
struct AxisNames {
  const char* east;
  const char* north;
  const char* north_arrow;  // the letter at the north arrow
  const char* north_note;   // what "north" means here
  std::array<const char*, 3> residual;
};
AxisNames axis_names(const Frame& fit);

void triangle(std::string& s, double size, const char* fill);

void circle(std::string& s, double radius, const char* fill);

/// An arrow from (x1, y1) to the tip (x2, y2): a line and a filled head at the tip.
void arrow(std::string& s, double x1, double y1, double x2, double y2, const char* colour,
           const std::string& cls, const std::string& id, bool dashed = false);

// The <svg> element of the map (no XML declaration), for the standalone file and the HTML page.
std::string map_svg_element(const SolveReport& r);
// The vertical residual chart of the HTML page.
std::string vertical_chart_svg(const SolveReport& r);

}  // namespace georient::qa_report_internal
