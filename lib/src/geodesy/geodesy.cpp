// georient: coordinate frames through GeographicLib; see geodesy.hpp for the model and ranges.
#include "georient/geodesy.hpp"

#include <GeographicLib/Constants.hpp>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/Math.hpp>
#include <GeographicLib/PolarStereographic.hpp>
#include <GeographicLib/TransverseMercator.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

#include "crs_internal.hpp"
#include "geodesy_internal.hpp"
#include "georient/error.hpp"
#include "text/text.hpp"

namespace georient {
namespace {

namespace gl = GeographicLib;
using geodesy_internal::fmt_num;

// UTM/UPS constants as in GeographicLib::UTMUPS (which is tied to WGS84, hence rebuilt here).
constexpr double kUtmFalseEasting = 500e3;
constexpr double kUtmFalseNorthingSouth = 10000e3;
constexpr double kUpsFalseEastingNorthing = 2000e3;
// Allowed ranges, those of UTMUPS::Reverse (100 km wider than MGRS).
constexpr double kUtmMinEasting = 0.0, kUtmMaxEasting = 1000e3;
constexpr double kUtmNorthMinNorthing = -9100e3, kUtmNorthMaxNorthing = 9600e3;
constexpr double kUtmSouthMinNorthing = 900e3, kUtmSouthMaxNorthing = 19600e3;
constexpr double kUpsNorthMin = 1200e3, kUpsNorthMax = 2800e3;
constexpr double kUpsSouthMin = 700e3, kUpsSouthMax = 3300e3;

const gl::Geocentric& geocentric(Ellipsoid e) {
  static const gl::Geocentric wgs84(gl::Constants::WGS84_a(), gl::Constants::WGS84_f());
  static const gl::Geocentric grs80(ellipsoid_parameters(Ellipsoid::kGrs80).a,
                                    ellipsoid_parameters(Ellipsoid::kGrs80).f);
  return e == Ellipsoid::kWgs84 ? wgs84 : grs80;
}

const gl::TransverseMercator& utm_projection(Ellipsoid e) {
  static const gl::TransverseMercator wgs84(gl::Constants::WGS84_a(), gl::Constants::WGS84_f(),
                                            gl::Constants::UTM_k0());
  static const gl::TransverseMercator grs80(ellipsoid_parameters(Ellipsoid::kGrs80).a,
                                            ellipsoid_parameters(Ellipsoid::kGrs80).f,
                                            gl::Constants::UTM_k0());
  return e == Ellipsoid::kWgs84 ? wgs84 : grs80;
}

const gl::PolarStereographic& ups_projection(Ellipsoid e) {
  static const gl::PolarStereographic wgs84(gl::Constants::WGS84_a(), gl::Constants::WGS84_f(),
                                            gl::Constants::UPS_k0());
  static const gl::PolarStereographic grs80(ellipsoid_parameters(Ellipsoid::kGrs80).a,
                                            ellipsoid_parameters(Ellipsoid::kGrs80).f,
                                            gl::Constants::UPS_k0());
  return e == Ellipsoid::kWgs84 ? wgs84 : grs80;
}

// The ellipsoid of an Earth-centred frame: the CRS datum's when it is tied to one.
const gl::Geocentric& geocentric(const Frame& f) {
  return f.crs.empty() ? geocentric(f.ellipsoid) : crs_detail::datum_ellipsoid(f.crs);
}

// The CRS standing for a frame's datum in datum comparisons (built-in wgs84: WGS 84).
std::string datum_key(const Frame& f) {
  if (!f.crs.empty()) return f.crs;
  if (f.kind == FrameKind::kLocal) {
    throw Error("frame 'local' has no datum: no conversion to a CRS");
  }
  if (f.ellipsoid == Ellipsoid::kGrs80) {
    throw Error("frame '" + to_string(f) +
                "' names an ellipsoid (grs80), not a datum: to convert between it and a CRS, give "
                "the frame as a CRS (e.g. EPSG:4937 for ETRS89 geographic 3-D, EPSG:25832 for "
                "ETRS89 / UTM 32N)");
  }
  return crs_detail::kWgs84Geocentric;
}

void check_finite(const Eigen::Vector3d& v, const char* what) {
  if (!v.allFinite()) {
    throw Error(std::string(what) + " (" + fmt_num(v.x()) + ", " + fmt_num(v.y()) + ", " +
                fmt_num(v.z()) + ") is not finite");
  }
}

void check_latitude(double lat) {
  if (!(lat >= -90.0 && lat <= 90.0)) {
    throw Error("latitude " + fmt_num(lat) + " outside [-90, 90] degrees");
  }
}

void check_geographic(const Frame& frame) {
  if (frame.kind == FrameKind::kLocal) {
    throw Error("frame 'local' has no geodetic meaning: no conversion to or from ECEF");
  }
}

std::string hemisphere_label(const Frame& f) {
  return f.zone == 0 ? std::string("UPS ") + (f.north ? "N" : "S")
                     : "UTM zone " + std::to_string(f.zone) + (f.north ? "N" : "S");
}

struct Grid {
  double x, y, gamma, k;
};

void check_grid_range(const Frame& f, double x, double y, const std::string& context) {
  double emin, emax, nmin, nmax;
  if (f.zone == 0) {
    emin = nmin = f.north ? kUpsNorthMin : kUpsSouthMin;
    emax = nmax = f.north ? kUpsNorthMax : kUpsSouthMax;
  } else {
    emin = kUtmMinEasting;
    emax = kUtmMaxEasting;
    nmin = f.north ? kUtmNorthMinNorthing : kUtmSouthMinNorthing;
    nmax = f.north ? kUtmNorthMaxNorthing : kUtmSouthMaxNorthing;
  }
  auto range = [](double lo, double hi) { return "[" + fmt_num(lo) + ", " + fmt_num(hi) + "] m"; };
  if (!(x >= emin && x <= emax)) {
    throw Error(context + "easting " + fmt_num(x) + " m outside " + range(emin, emax) + " of " +
                hemisphere_label(f));
  }
  if (!(y >= nmin && y <= nmax)) {
    throw Error(context + "northing " + fmt_num(y) + " m outside " + range(nmin, nmax) + " of " +
                hemisphere_label(f));
  }
}

// Geodetic -> grid of a kUtmUps frame, with the range checks.
Grid grid_forward(const Frame& f, double lat, double lon) {
  check_latitude(lat);
  if (!std::isfinite(lon)) throw Error("longitude " + fmt_num(lon) + " is not finite");
  Grid g{};
  const std::string context =
      "point (lat " + fmt_num(lat) + ", lon " + fmt_num(lon) + ") too far from the zone: ";
  if (f.zone == 0) {
    ups_projection(f.ellipsoid).Forward(f.north, lat, lon, g.x, g.y, g.gamma, g.k);
    g.x += kUpsFalseEastingNorthing;
    g.y += kUpsFalseEastingNorthing;
  } else {
    const double lon0 = 6.0 * f.zone - 183.0;
    // Beyond 90 degrees from the central meridian transverse Mercator folds back onto the map;
    // such a point must not come back as a plausible in-range easting.
    if (std::abs(gl::Math::AngDiff(lon0, lon)) > 90.0) {
      throw Error(context + "longitude more than 90 degrees from the central meridian " +
                  fmt_num(lon0) + " of " + hemisphere_label(f));
    }
    utm_projection(f.ellipsoid).Forward(lon0, lat, lon, g.x, g.y, g.gamma, g.k);
    g.x += kUtmFalseEasting;
    g.y += f.north ? 0.0 : kUtmFalseNorthingSouth;
  }
  check_grid_range(f, g.x, g.y, context);
  return g;
}

// Grid of a kUtmUps frame -> geodetic (lat, lon, gamma, k), with the range checks.
Grid grid_reverse(const Frame& f, double x, double y, double& lat, double& lon) {
  if (!std::isfinite(x) || !std::isfinite(y)) {
    throw Error("grid coordinates (" + fmt_num(x) + ", " + fmt_num(y) + ") not finite");
  }
  check_grid_range(f, x, y, "");
  Grid g{x, y, 0.0, 1.0};
  if (f.zone == 0) {
    ups_projection(f.ellipsoid)
        .Reverse(f.north, x - kUpsFalseEastingNorthing, y - kUpsFalseEastingNorthing, lat, lon,
                 g.gamma, g.k);
  } else {
    const double lon0 = 6.0 * f.zone - 183.0;
    utm_projection(f.ellipsoid)
        .Reverse(lon0, x - kUtmFalseEasting, y - (f.north ? 0.0 : kUtmFalseNorthingSouth), lat, lon,
                 g.gamma, g.k);
  }
  return g;
}

}  // namespace

EllipsoidParameters ellipsoid_parameters(Ellipsoid ellipsoid) {
  switch (ellipsoid) {
    case Ellipsoid::kWgs84:
      return {6378137.0, 1.0 / 298.257223563};
    case Ellipsoid::kGrs80:
      return {6378137.0, 1.0 / 298.257222101};
  }
  throw Error("unknown ellipsoid");
}

namespace {
constexpr NameEntry<Ellipsoid> kEllipsoidNames[] = {
    {Ellipsoid::kWgs84, "wgs84"},
    {Ellipsoid::kGrs80, "grs80"},
};
}  // namespace

EnumNames<Ellipsoid> ellipsoid_names() { return names(kEllipsoidNames); }
std::string_view ellipsoid_name(Ellipsoid ellipsoid) { return ellipsoid_names().name(ellipsoid); }
std::optional<Ellipsoid> ellipsoid_from_name(std::string_view name) {
  return ellipsoid_names().from_name(name);
}

Frame Frame::local() { return Frame{}; }

Frame Frame::ecef(Ellipsoid ellipsoid) {
  Frame f;
  f.kind = FrameKind::kEcef;
  f.ellipsoid = ellipsoid;
  return f;
}

Frame Frame::geodetic(Ellipsoid ellipsoid) {
  Frame f;
  f.kind = FrameKind::kGeodetic;
  f.ellipsoid = ellipsoid;
  return f;
}

Frame Frame::utm(int zone, bool north, Ellipsoid ellipsoid) {
  if (zone < 1 || zone > 60) {
    throw Error("UTM zone " + std::to_string(zone) + " outside 1..60");
  }
  Frame f;
  f.kind = FrameKind::kUtmUps;
  f.zone = zone;
  f.north = north;
  f.ellipsoid = ellipsoid;
  return f;
}

Frame Frame::ups(bool north, Ellipsoid ellipsoid) {
  Frame f;
  f.kind = FrameKind::kUtmUps;
  f.zone = 0;
  f.north = north;
  f.ellipsoid = ellipsoid;
  return f;
}

Frame Frame::enu(double lat0_deg, double lon0_deg, double h0_m, Ellipsoid ellipsoid) {
  const Eigen::Vector3d origin(lat0_deg, lon0_deg, h0_m);
  check_finite(origin, "ENU origin");
  check_latitude(lat0_deg);
  Frame f;
  f.kind = FrameKind::kEnu;
  f.origin = origin;
  f.ellipsoid = ellipsoid;
  return f;
}

Frame Frame::from_crs(std::string_view definition) {
  const std::string quoted = "frame '" + std::string(text::trim(definition)) + "': ";
  Frame f;
  f.kind = FrameKind::kCrs;
  f.crs = crs_detail::canonical_definition(definition, quoted);
  return f;
}

bool Frame::operator==(const Frame& other) const {
  if (kind != other.kind || crs != other.crs) return false;
  switch (kind) {
    case FrameKind::kLocal:
      return true;
    case FrameKind::kEcef:
    case FrameKind::kGeodetic:
      return ellipsoid == other.ellipsoid || !crs.empty();
    case FrameKind::kUtmUps:
      return ellipsoid == other.ellipsoid && zone == other.zone && north == other.north;
    case FrameKind::kEnu:
      return (ellipsoid == other.ellipsoid || !crs.empty()) && origin == other.origin;
    case FrameKind::kCrs:
      return true;  // crs compared above
  }
  return false;
}

bool is_geographic(const Frame& frame) { return frame.kind != FrameKind::kLocal; }

Eigen::Vector3d to_ecef(const Frame& frame, const Eigen::Vector3d& c) {
  check_geographic(frame);
  check_finite(c, "coordinates");
  Eigen::Vector3d x;
  switch (frame.kind) {
    case FrameKind::kEcef:
      return c;
    case FrameKind::kGeodetic:
      check_latitude(c.x());
      geocentric(frame).Forward(c.x(), c.y(), c.z(), x.x(), x.y(), x.z());
      return x;
    case FrameKind::kCrs:
      return crs_detail::to_ecef(frame.crs, c).col(0);
    case FrameKind::kUtmUps: {
      double lat = 0.0, lon = 0.0;
      grid_reverse(frame, c.x(), c.y(), lat, lon);
      geocentric(frame.ellipsoid).Forward(lat, lon, c.z(), x.x(), x.y(), x.z());
      return x;
    }
    case FrameKind::kEnu:
      return LocalTangentFrame(frame).ecef_from_enu(c);
    case FrameKind::kLocal:
      break;
  }
  throw Error("to_ecef: unsupported frame");
}

Eigen::Vector3d from_ecef(const Frame& frame, const Eigen::Vector3d& ecef) {
  check_geographic(frame);
  check_finite(ecef, "ECEF coordinates");
  Eigen::Vector3d g;
  switch (frame.kind) {
    case FrameKind::kEcef:
      return ecef;
    case FrameKind::kGeodetic:
      geocentric(frame).Reverse(ecef.x(), ecef.y(), ecef.z(), g.x(), g.y(), g.z());
      return g;
    case FrameKind::kCrs:
      return crs_detail::from_ecef(frame.crs, ecef).col(0);
    case FrameKind::kUtmUps: {
      geocentric(frame.ellipsoid).Reverse(ecef.x(), ecef.y(), ecef.z(), g.x(), g.y(), g.z());
      const Grid grid = grid_forward(frame, g.x(), g.y());
      return Eigen::Vector3d(grid.x, grid.y, g.z());
    }
    case FrameKind::kEnu:
      return LocalTangentFrame(frame).enu_from_ecef(ecef);
    case FrameKind::kLocal:
      break;
  }
  throw Error("from_ecef: unsupported frame");
}

Eigen::Matrix3Xd to_ecef_columns(const Frame& frame, const Eigen::Matrix3Xd& coords) {
  Eigen::Matrix3Xd out(3, coords.cols());
  if (frame.kind == FrameKind::kCrs) {  // one PROJ call for all points
    for (Eigen::Index i = 0; i < coords.cols(); ++i) {
      if (!coords.col(i).allFinite()) {
        throw Error("point " + std::to_string(i) + ": coordinates are not finite");
      }
    }
    return crs_detail::to_ecef(frame.crs, coords);
  }
  if (frame.kind == FrameKind::kEnu) {  // one tangent frame for all points
    check_finite(frame.origin, "ENU origin");
    return LocalTangentFrame(frame).ecef_from_enu_columns(coords);
  }
  for (Eigen::Index i = 0; i < coords.cols(); ++i) {
    try {
      out.col(i) = to_ecef(frame, Eigen::Vector3d(coords.col(i)));
    } catch (const Error& e) {
      throw Error("point " + std::to_string(i) + ": " + e.what());
    }
  }
  return out;
}

Eigen::Matrix3Xd from_ecef_columns(const Frame& frame, const Eigen::Matrix3Xd& ecef) {
  Eigen::Matrix3Xd out(3, ecef.cols());
  if (frame.kind == FrameKind::kEnu) return LocalTangentFrame(frame).enu_from_ecef_columns(ecef);
  if (frame.kind == FrameKind::kCrs) {
    if (!ecef.allFinite()) throw Error("ECEF coordinates are not finite");
    return crs_detail::from_ecef(frame.crs, ecef);
  }
  for (Eigen::Index i = 0; i < ecef.cols(); ++i) {
    try {
      out.col(i) = from_ecef(frame, Eigen::Vector3d(ecef.col(i)));
    } catch (const Error& e) {
      throw Error("point " + std::to_string(i) + ": " + e.what());
    }
  }
  return out;
}

Eigen::Vector3d convert(const Frame& from, const Frame& to, const Eigen::Vector3d& coords) {
  if (from == to) return coords;
  if (needs_datum_change(from, to)) return convert_columns(from, to, coords).col(0);
  return from_ecef(to, to_ecef(from, coords));
}

bool needs_datum_change(const Frame& from, const Frame& to) {
  check_geographic(from);
  check_geographic(to);
  if (from.crs.empty() && to.crs.empty()) return false;
  return !crs_detail::same_datum(datum_key(from), datum_key(to));
}

CoordinateOperation datum_operation(const Frame& from, const Frame& to,
                                    const Eigen::Vector3d& near_ecef) {
  return crs_detail::datum_operation(datum_key(from), datum_key(to), near_ecef);
}

Eigen::Matrix3Xd convert_columns(const Frame& from, const Frame& to,
                                 const Eigen::Matrix3Xd& coords) {
  if (from == to) return coords;
  Eigen::Matrix3Xd ecef = to_ecef_columns(from, coords);
  if (needs_datum_change(from, to)) {
    ecef = crs_detail::change_datum(datum_key(from), datum_key(to), ecef);
  }
  return from_ecef_columns(to, ecef);
}

FrameDescription describe_frame(const Frame& frame) {
  if (frame.kind == FrameKind::kCrs) return crs_detail::describe(frame.crs);
  FrameDescription d;
  d.name = frame_label(frame);
  const std::string ell = frame.crs.empty()
                              ? (frame.ellipsoid == Ellipsoid::kWgs84 ? "WGS 84" : "GRS 1980")
                              : crs_detail::describe(frame.crs).datum;
  auto axes = [&](std::initializer_list<AxisDescription> a) { d.axes.assign(a); };
  switch (frame.kind) {
    case FrameKind::kLocal:
      axes({{"x", "x", "model unit"}, {"y", "y", "model unit"}, {"z", "z", "model unit"}});
      d.height_system = "none (local frame)";
      return d;
    case FrameKind::kEcef:
      axes({{"Geocentric X", "X", "metre"},
            {"Geocentric Y", "Y", "metre"},
            {"Geocentric Z", "Z", "metre"}});
      d.height_system = "none (geocentric X, Y, Z)";
      break;
    case FrameKind::kGeodetic:
      axes({{"Latitude", "lat", "degree"},
            {"Longitude", "lon", "degree"},
            {"Ellipsoidal height", "h", "metre"}});
      break;
    case FrameKind::kUtmUps:
      axes({{"Easting", "E", "metre"},
            {"Northing", "N", "metre"},
            {"Ellipsoidal height", "h", "metre"}});
      break;
    case FrameKind::kEnu:
      axes({{"East", "e", "metre"}, {"North", "n", "metre"}, {"Up", "u", "metre"}});
      d.height_system = "up along the ellipsoid normal at the origin (" + ell + ")";
      break;
    case FrameKind::kCrs:
      break;
  }
  d.datum = ell;
  if (d.height_system.empty()) {
    d.height_system = "ellipsoidal (" + ell +
                      "), assumed: the frame has no vertical CRS (orthometric heights cannot be "
                      "detected; use a compound CRS such as EPSG:32632+5773)";
    d.ellipsoidal_height_assumed = true;
  }
  return d;
}

CoordinateOperation crs_operation(const Frame& crs_frame) {
  if (crs_frame.kind != FrameKind::kCrs) {
    throw Error("crs_operation: frame '" + to_string(crs_frame) + "' is not a CRS frame");
  }
  return crs_detail::operation(crs_frame.crs);
}

std::string crs_from_ecef_steps(const Frame& crs_frame) {
  if (crs_frame.kind != FrameKind::kCrs) {
    throw Error("crs_from_ecef_steps: frame '" + to_string(crs_frame) + "' is not a CRS frame");
  }
  return crs_detail::inverse_steps(crs_frame.crs);
}

Frame ecef_frame_of(const Frame& frame) {
  check_geographic(frame);
  Frame f = Frame::ecef(frame.crs.empty() ? frame.ellipsoid : Ellipsoid::kWgs84);
  f.crs = frame.crs;
  return f;
}

Frame geodetic_frame_of(const Frame& frame) {
  check_geographic(frame);
  Frame f = Frame::geodetic(frame.crs.empty() ? frame.ellipsoid : Ellipsoid::kWgs84);
  f.crs = frame.crs;
  return f;
}

Frame enu_frame_of(const Frame& frame, double lat0_deg, double lon0_deg, double h0_m) {
  check_geographic(frame);
  Frame f =
      Frame::enu(lat0_deg, lon0_deg, h0_m, frame.crs.empty() ? frame.ellipsoid : Ellipsoid::kWgs84);
  f.crs = frame.crs;
  return f;
}

Eigen::Matrix3d enu_from_ecef_rotation(double lat_deg, double lon_deg) {
  if (!std::isfinite(lon_deg)) throw Error("longitude " + fmt_num(lon_deg) + " is not finite");
  check_latitude(lat_deg);
  // sincosd reduces the angle in degrees exactly, so 90 degrees gives cos = 0 exactly.
  double sphi, cphi, slam, clam;
  gl::Math::sincosd(lat_deg, sphi, cphi);
  gl::Math::sincosd(lon_deg, slam, clam);
  Eigen::Matrix3d r;
  r << -slam, clam, 0.0,                 // east
      -sphi * clam, -sphi * slam, cphi,  // north
      cphi * clam, cphi * slam, sphi;    // up
  return r;
}

LocalTangentFrame::LocalTangentFrame(double lat0_deg, double lon0_deg, double h0_m,
                                     Ellipsoid ellipsoid)
    : origin_geodetic_(lat0_deg, lon0_deg, h0_m), ellipsoid_(ellipsoid) {
  check_finite(origin_geodetic_, "tangent frame origin");
  check_latitude(lat0_deg);
  geocentric(ellipsoid).Forward(lat0_deg, lon0_deg, h0_m, origin_ecef_.x(), origin_ecef_.y(),
                                origin_ecef_.z());
  rotation_ = enu_from_ecef_rotation(lat0_deg, lon0_deg);
}

LocalTangentFrame::LocalTangentFrame(const Frame& enu_frame)
    : LocalTangentFrame(enu_frame.kind == FrameKind::kEnu
                            ? enu_frame.origin.x()
                            : throw Error("LocalTangentFrame: frame '" + to_string(enu_frame) +
                                          "' is not an enu frame"),
                        enu_frame.origin.y(), enu_frame.origin.z(), enu_frame.ellipsoid) {
  if (!enu_frame.crs.empty()) {  // the origin on the CRS datum's ellipsoid
    crs_ = enu_frame.crs;
    geocentric(enu_frame).Forward(origin_geodetic_.x(), origin_geodetic_.y(), origin_geodetic_.z(),
                                  origin_ecef_.x(), origin_ecef_.y(), origin_ecef_.z());
  }
}

Frame LocalTangentFrame::frame() const {
  Frame f =
      Frame::enu(origin_geodetic_.x(), origin_geodetic_.y(), origin_geodetic_.z(), ellipsoid_);
  f.crs = crs_;
  return f;
}

Eigen::Vector3d LocalTangentFrame::enu_from_ecef(const Eigen::Vector3d& ecef) const {
  return rotation_ * (ecef - origin_ecef_);  // subtract first: block-sized numbers are rotated
}

Eigen::Vector3d LocalTangentFrame::ecef_from_enu(const Eigen::Vector3d& enu) const {
  return origin_ecef_ + rotation_.transpose() * enu;
}

Eigen::Matrix3Xd LocalTangentFrame::enu_from_ecef_columns(const Eigen::Matrix3Xd& ecef) const {
  return rotation_ * (ecef.colwise() - origin_ecef_);
}

Eigen::Matrix3Xd LocalTangentFrame::ecef_from_enu_columns(const Eigen::Matrix3Xd& enu) const {
  return (rotation_.transpose() * enu).colwise() + origin_ecef_;
}

Eigen::Vector3d geodetic_centroid(const Eigen::Matrix3Xd& ecef, Ellipsoid ellipsoid) {
  if (ecef.cols() == 0) throw Error("geodetic_centroid: no points");
  if (!ecef.allFinite()) throw Error("geodetic_centroid: non-finite ECEF coordinates");
  // Shift by the first point so the sum is of block-sized numbers, not 6.4e6 m ones.
  const Eigen::Vector3d ref = ecef.col(0);
  const Eigen::Vector3d mean = ref + (ecef.colwise() - ref).rowwise().mean();
  Eigen::Vector3d g;
  geocentric(ellipsoid).Reverse(mean.x(), mean.y(), mean.z(), g.x(), g.y(), g.z());
  return g;
}

Eigen::Vector3d geodetic_centroid(const Eigen::Matrix3Xd& ecef, const Frame& frame) {
  check_geographic(frame);
  if (frame.crs.empty()) return geodetic_centroid(ecef, frame.ellipsoid);
  if (ecef.cols() == 0) throw Error("geodetic_centroid: no points");
  if (!ecef.allFinite()) throw Error("geodetic_centroid: non-finite ECEF coordinates");
  const Eigen::Vector3d ref = ecef.col(0);
  const Eigen::Vector3d mean = ref + (ecef.colwise() - ref).rowwise().mean();
  Eigen::Vector3d g;
  geocentric(frame).Reverse(mean.x(), mean.y(), mean.z(), g.x(), g.y(), g.z());
  return g;
}

GridScale grid_scale(const Frame& frame, double lat_deg, double lon_deg) {
  if (frame.kind != FrameKind::kUtmUps) {
    throw Error("grid_scale: frame '" + to_string(frame) + "' is not a UTM/UPS frame");
  }
  const Grid g = grid_forward(frame, lat_deg, lon_deg);
  return GridScale{g.gamma, g.k};
}

Eigen::Matrix3d ecef_jacobian(const Frame& frame, const Eigen::Vector3d& c) {
  check_geographic(frame);
  check_finite(c, "coordinates");
  switch (frame.kind) {
    case FrameKind::kEcef:
      return Eigen::Matrix3d::Identity();
    case FrameKind::kCrs:
      return crs_detail::jacobian(frame.crs, c);
    case FrameKind::kEnu:
      return LocalTangentFrame(frame).rotation().transpose();
    case FrameKind::kGeodetic: {
      Eigen::Matrix3d ne_to_en;  // (north, east, up) -> (east, north, up)
      ne_to_en << 0, 1, 0, 1, 0, 0, 0, 0, 1;
      return enu_from_ecef_rotation(c.x(), c.y()).transpose() * ne_to_en;
    }
    case FrameKind::kUtmUps: {
      double lat = 0.0, lon = 0.0;
      const Grid g = grid_reverse(frame, c.x(), c.y(), lat, lon);
      double sg, cg;
      gl::Math::sincosd(g.gamma, sg, cg);
      // Grid north has bearing gamma from true north: grid (dE, dN) -> true (de, dn) on the
      // ellipsoid, divided by the point scale k; at height h a horizontal step is longer by
      // (N + h) / N east and (M + h) / M north (N, M the prime-vertical and meridian radii).
      const EllipsoidParameters p = ellipsoid_parameters(frame.ellipsoid);
      const double e2 = p.f * (2.0 - p.f);
      double sphi, cphi;
      gl::Math::sincosd(lat, sphi, cphi);
      const double w2 = 1.0 - e2 * sphi * sphi;
      const double n_radius = p.a / std::sqrt(w2);
      const double m_radius = n_radius * (1.0 - e2) / w2;
      const double east_factor = (n_radius + c.z()) / n_radius / g.k;
      const double north_factor = (m_radius + c.z()) / m_radius / g.k;
      Eigen::Matrix3d m;
      m << east_factor * cg, east_factor * sg, 0,    // de
          -north_factor * sg, north_factor * cg, 0,  // dn
          0, 0, 1;                                   // du = dh
      return enu_from_ecef_rotation(lat, lon).transpose() * m;
    }
    case FrameKind::kLocal:
      break;
  }
  throw Error("ecef_jacobian: unsupported frame");
}

}  // namespace georient
