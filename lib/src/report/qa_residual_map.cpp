// Survey QA renderings: the residual vector map (SVG) and the vertical residual chart.
#include "qa_report_internal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "georient/error.hpp"
#include "georient/geodesy.hpp"

namespace georient::qa_report_internal {

namespace {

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
    const Eigen::Vector3d c = geodetic_centroid(ecef, r.fit_frame);
    enu.emplace(enu_frame_of(r.fit_frame, c(0), c(1), c(2)));
  }
  for (const PointResidual& p : r.points) {
    MapPoint m;
    m.p = &p;
    m.xy = enu ? Eigen::Vector2d(enu->enu_from_ecef(p.control).head<2>())
               : Eigen::Vector2d(p.control.head<2>());
    m.v = p.residual_enu.head<2>().array().isNaN().select(
        0.0, p.residual_enu.head<2>());  // 1-D: no arrow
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

}  // namespace

namespace {

// The <svg> element's start and the title block.
void map_title(std::string& s, const SolveReport& r, const MapLayout& m, const AxisNames& names) {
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
}

// The map frame with its grid and axis labels, or the reason why there is nothing to draw.
void map_grid(std::string& s, const SolveReport& r, const MapLayout& m,
              const std::vector<MapPoint>& pts, const AxisNames& names, const char* u) {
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
        status_name(r.estimate.status), esc(r.estimate.reason));
  }
}

// The residual vectors: arrows first, then symbols and labels on top.
void map_vectors(std::string& s, const MapLayout& m, const std::vector<MapPoint>& pts,
                 const AxisNames& names, const char* u) {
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
    // "—": a component a partial point does not know.
    const auto value = [&](int k) {
      return std::isnan(q.residual_enu(k)) ? std::string("\u2014")
                                           : fmt::format("{:+.4f} {}", q.residual_enu(k), u);
    };
    s += fmt::format("<title>{} ({}): {} {}, {} {}, {} {}</title>", esc(q.id), use_words(q),
                     names.residual[0], value(0), names.residual[1], value(1), names.residual[2],
                     value(2));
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
}

// The legend panel's frame, north arrow and symbols, from `ly` down (`ly` ends below them).
void legend_symbols(std::string& s, const SolveReport& r, const MapLayout& m,
                    const AxisNames& names, double& ly) {
  const double lx = m.panel_x;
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
}

// The map scale bar and the residual scale bar.
void legend_scale_bars(std::string& s, const SolveReport& r, const MapLayout& m, double& ly) {
  const double lx = m.panel_x;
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
}

// The RMS figures at the bottom of the legend.
void legend_rms(std::string& s, const SolveReport& r, const MapLayout& m, const char* u,
                double& ly) {
  const double lx = m.panel_x;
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
}

}  // namespace

/// The <svg> element of the map (no XML declaration), for the standalone file and the HTML page.
std::string map_svg_element(const SolveReport& r) {
  const AxisNames names = axis_names(r.fit_frame);
  std::vector<MapPoint> pts = map_points(r);
  const MapLayout m = layout_map(pts);
  const char* u = unit_name(r);
  std::string s;
  map_title(s, r, m, names);
  map_grid(s, r, m, pts, names, u);
  map_vectors(s, m, pts, names, u);
  // Legend panel: north arrow, symbols, scale bars, RMS.
  double ly = m.frame_y;
  legend_symbols(s, r, m, names, ly);
  legend_scale_bars(s, r, m, ly);
  legend_rms(s, r, m, u, ly);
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
    const double v =
        std::isnan(p.residual_enu(2)) ? 0.0 : p.residual_enu(2) * to_display;  // 2-D: no bar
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

}  // namespace georient::qa_report_internal
