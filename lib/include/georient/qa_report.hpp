// georient: survey QA outputs of a solve job — an HTML report, a residual vector map (SVG) and the
// points as GeoJSON for a GIS. Each function renders a SolveReport (workflow.hpp) to one string;
// the caller writes it (atomically, atomic_file.hpp). Nothing here reads files or the network.
//
// Residual map (residual_map_svg, and the same SVG inside html_report):
//   * axes: the fit frame's horizontal axes, east to the right and north up — for an ENU fit the
//     E/N axes of the ENU frame, for a grid fit (--fit-frame control on UTM/UPS) grid easting and
//     northing, for a local fit x and y; for an ECEF fit the points are drawn in the ENU frame at
//     the geodetic centroid of the control points (ECEF has no horizontal axes).
//   * one symbol per control point (blue triangle), check point (orange circle) and rejected
//     control point (grey triangle, "(rejected)"), labelled with its id; one arrow per point from
//     its surveyed position along the horizontal residual v = control - fitted model (the final
//     transform), (dE, dN) of PointResidual::residual_enu, drawn F times longer. The exaggeration
//     F is a round number (1, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times a power of ten, the nearest on a
//     log scale) chosen so that the largest arrow of the control points IN the fit is about 15 %
//     (12-19 %) of the larger side of the points' bounding box; it is printed on the map. A
//     rejected point's arrow longer than 0.3 of that side is cut there (class "clipped", dashed),
//     its true length printed at the tip. (dE, dN) are taken in each
//     point's own horizon; against the ENU axes of the map they turn by the angle between the
//     two verticals, about 1.6e-4 rad per km of distance from the map origin — invisible.
//   * two scale bars (map distance; residual length at F) and a north arrow (grid north for a
//     grid fit, +y for a local fit).
//   Lengths are in the report's unit (SolveReport::unit: metres, feet, US survey feet or
//   "units"); geometry is a uniform scale k (pixels per unit) with y flipped: x_px = x0 + k (E -
//   E0), y_px = y0 - k (N - N0). Elements carry classes (point, arrow, label, ...) and data-id
//   attributes so that the map can be checked by machine (tests/qa_report_test.cpp does).
//
// GeoJSON (RFC 7946): a FeatureCollection of Point features, positions [longitude, latitude,
// ellipsoidal height] on WGS84 (decimal degrees rounded to 1e-9 degree, ~0.1 mm; height to
// 0.1 mm), computed from the control coordinates in the fit frame through ECEF with no datum
// shift (geodesy.hpp; a GRS80 frame is taken as WGS84, < 0.1 mm apart). Properties per feature:
// id, use ("control" or "check"), dE, dN, dU, horizontal, residual_3d (metres, rounded to
// 0.01 mm) and weight, plus refinement statistics where the report carries them and
// "rejected": true on a rejected point. The collection's foreign member "georient" names the
// final transform's method ("arun_svd+refined" after an adjustment), its origin, the unit ("m")
// and the rejected ids.
//
// Failure: all text is escaped (ids may hold <, &, quotes). A report whose solve did not succeed
// renders its status and reason (map without points, GeoJSON with no features); geojson() throws
// georient::Error for a local (not Earth-tied) fit, which has no WGS84 coordinates.
// Layer: report (target georient_report, sources in lib/src/report/; docs/ARCHITECTURE.md).
#pragma once

#include <string>

#include "georient/workflow.hpp"

namespace georient {

/// One self-contained HTML page (inline CSS and SVG, no external assets): its provenance (when it
/// was made, UTC ISO 8601 from SolveReport::created_utc; the georient version; the request's
/// command line; the control frame in words), the job, the final transform and its precision
/// where known, the closed form it started from, the horizontal residual map, a bar chart of the
/// vertical residuals (rejected points grey and dashed, with a legend), the residual table, RMS
/// summaries, the final adjustment, diagnostics and the closed form's optimality certificate.
std::string html_report(const SolveReport& report);

/// The horizontal residual vector map alone, a standalone SVG 1.1 document (see the file
/// comment for its geometry).
std::string residual_map_svg(const SolveReport& report);

/// The control and check points as an RFC 7946 GeoJSON FeatureCollection (see the file comment).
/// Throws georient::Error when the fit frame is local (no WGS84 coordinates).
std::string geojson(const SolveReport& report);

}  // namespace georient
