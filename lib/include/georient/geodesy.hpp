// georient: coordinate frames of survey files and the conversions between them (GeographicLib).
//
// A Frame says how the three numbers of a coordinate file are to be read. Every geodetic frame is
// converted through Earth-centred, Earth-fixed (ECEF) Cartesian coordinates:
//
//   geodetic  (lat, lon, h)  latitude and longitude in degrees, h ellipsoidal height in metres;
//                            X = (N + h) cos(lat) cos(lon), Y = (N + h) cos(lat) sin(lon),
//                            Z = (N (1 - e^2) + h) sin(lat), N = a / sqrt(1 - e^2 sin^2(lat))
//                            (GeographicLib::Geocentric; the reverse is its closed-form solution).
//   ecef      (X, Y, Z)      metres; Z through the north pole, X through lat = 0, lon = 0.
//   utm       (E, N, h)      Universal Transverse Mercator, zone 1..60, hemisphere N or S: scale
//                            k0 = 0.9996, false easting 500 km, false northing 0 (N) or 10000 km
//                            (S); transverse Mercator by Krueger's series to 6th order
//                            (GeographicLib::TransverseMercator). h is the ellipsoidal height.
//   ups       (E, N, h)      Universal Polar Stereographic (zone 0), k0 = 0.994, false easting and
//                            northing 2000 km (GeographicLib::PolarStereographic).
//   enu       (e, n, u)      local east-north-up tangent frame at a geodetic origin (lat0, lon0,
//                            h0): enu = R(lat0, lon0) * (ecef - ecef(origin)), see
//                            enu_from_ecef_rotation (GeographicLib::LocalCartesian's convention).
//   local     (x, y, z)      plain Cartesian coordinates (a photogrammetric model); no geodesy,
//                            to_ecef/from_ecef throw.
//
// Ellipsoids: WGS84 (a = 6378137 m, f = 1/298.257223563) and GRS80 (a = 6378137 m,
// f = 1/298.257222101). The ellipsoid only affects the geodetic <-> Cartesian formulas; no datum
// shift is ever applied (WGS84 and GRS80 ECEF coordinates are taken as the same Cartesian frame,
// which is what a realisation such as ETRS89 vs. WGS84 is NOT: transform datums before).
// GeographicLib's UTMUPS class is tied to WGS84, so UTM/UPS are built here from
// TransverseMercator/PolarStereographic with the UTMUPS constants and the same allowed ranges.
//
// Valid ranges (outside them the conversion throws georient::Error naming the cause):
//   latitude in [-90, 90] degrees; longitude any finite value; all values finite.
//   UTM easting in [0, 1000] km; northing in [-9100, 9600] km for N and [900, 19600] km for S
//   (GeographicLib UTMUPS::Reverse's ranges: a zone's hemisphere fixes the false northing, and a
//   frame may run across the equator). UPS easting/northing in [1200, 2800] km (N) or [700, 3300]
//   km (S). A point whose UTM coordinates in the frame's zone fall outside the range is "too far
//   from the zone" and is an error, not an extrapolation.
//
// Accuracy (GeographicLib documentation, confirmed by the round trips of geodesy_test):
//   Geocentric forward and reverse: a few nanometres for points near the Earth's surface.
//   TransverseMercator (and so UTM): 5 nm within 3900 km of the central meridian, which covers
//   the whole allowed UTM range. PolarStereographic: exact formulas, rounding-level errors.
//   ENU: a subtraction of ECEF coordinates and an exact rotation; error ~1e-9 m at ECEF magnitude.
// Layer: geodesy (target georient_geodesy, sources in lib/src/geodesy/; docs/ARCHITECTURE.md).
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Core>

namespace georient {

/// Reference ellipsoid of a geodetic frame.
enum class Ellipsoid {
  kWgs84,  ///< a = 6378137 m, f = 1/298.257223563
  kGrs80,  ///< a = 6378137 m, f = 1/298.257222101
};

/// Semi-major axis a (metres) and flattening f of an ellipsoid.
struct EllipsoidParameters {
  double a = 0.0;
  double f = 0.0;
};

/// The defining constants of `ellipsoid`.
EllipsoidParameters ellipsoid_parameters(Ellipsoid ellipsoid);

/// "wgs84" or "grs80".
std::string_view ellipsoid_name(Ellipsoid ellipsoid);

/// Which way the three coordinates of a frame are to be read; see the file comment.
enum class FrameKind {
  kLocal,     ///< plain Cartesian x, y, z (no geodesy)
  kEcef,      ///< X, Y, Z in metres
  kGeodetic,  ///< latitude (deg), longitude (deg), ellipsoidal height (m)
  kUtmUps,    ///< easting, northing (m), ellipsoidal height (m); zone 1..60 UTM, zone 0 UPS
  kEnu,       ///< east, north, up (m) at a geodetic origin
};

/// A coordinate frame. Build it with the factory functions or parse_frame.
struct Frame {
  FrameKind kind = FrameKind::kLocal;
  Ellipsoid ellipsoid = Ellipsoid::kWgs84;  ///< unused for kLocal
  int zone = 0;                             ///< kUtmUps: 1..60 UTM, 0 UPS
  bool north = true;                        ///< kUtmUps: hemisphere
  /// kEnu: the origin's latitude (deg), longitude (deg) and ellipsoidal height (m).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();

  static Frame local();
  static Frame ecef(Ellipsoid ellipsoid = Ellipsoid::kWgs84);
  static Frame geodetic(Ellipsoid ellipsoid = Ellipsoid::kWgs84);
  /// Throws georient::Error unless 1 <= zone <= 60.
  static Frame utm(int zone, bool north, Ellipsoid ellipsoid = Ellipsoid::kWgs84);
  static Frame ups(bool north, Ellipsoid ellipsoid = Ellipsoid::kWgs84);
  /// Throws georient::Error for a latitude outside [-90, 90] or non-finite values.
  static Frame enu(double lat0_deg, double lon0_deg, double h0_m,
                   Ellipsoid ellipsoid = Ellipsoid::kWgs84);

  bool operator==(const Frame& other) const;
  bool operator!=(const Frame& other) const { return !(*this == other); }
};

/// Parses a frame specification. Grammar (keywords case-insensitive, surrounding blanks ignored):
///
///     frame     := "local"
///                | "ecef"     [":" ellipsoid]
///                | "geodetic" [":" ellipsoid]
///                | "utm:" zone hemisphere [":" ellipsoid]     zone 1..60, e.g. utm:32N
///                | "ups:" hemisphere [":" ellipsoid]          e.g. ups:S
///                | "enu:" lat "," lon "," h [":" ellipsoid]   origin, decimal degrees and metres
///     hemisphere:= "N" | "S"
///     ellipsoid := "wgs84" | "grs80"                          default wgs84
///
/// Examples: `ecef:grs80`, `utm:33S:grs80`, `enu:47.1,8.5,420`. Throws georient::Error with the
/// offending part for anything else (unknown kind, zone 0 or 61, hemisphere X, latitude 91, ...).
Frame parse_frame(std::string_view spec);

/// The canonical specification of `frame`; parse_frame(to_string(f)) == f exactly (origin values
/// are printed with the shortest decimal representation that reads back to the same double).
std::string to_string(const Frame& frame);

/// True for every frame tied to the Earth (all but kLocal).
bool is_geographic(const Frame& frame);

/// The frame's coordinates of a point to ECEF (metres) on the frame's ellipsoid.
/// Throws georient::Error for kLocal and for inputs outside the valid ranges (see file comment).
Eigen::Vector3d to_ecef(const Frame& frame, const Eigen::Vector3d& coords);

/// ECEF (metres) to the frame's coordinates. Geodetic longitudes are returned in [-180, 180].
/// Throws georient::Error for kLocal, non-finite input and points outside the valid ranges of a
/// UTM/UPS frame (e.g. a point too far from the zone).
Eigen::Vector3d from_ecef(const Frame& frame, const Eigen::Vector3d& ecef);

/// Column-wise batch versions of to_ecef / from_ecef (own names: an overload on Matrix3Xd would
/// make calls with Eigen expressions ambiguous); the error names the 0-based column index.
Eigen::Matrix3Xd to_ecef_columns(const Frame& frame, const Eigen::Matrix3Xd& coords);
Eigen::Matrix3Xd from_ecef_columns(const Frame& frame, const Eigen::Matrix3Xd& ecef);

/// Converts coordinates from one geographic frame to another through ECEF (no datum shift).
Eigen::Vector3d convert(const Frame& from, const Frame& to, const Eigen::Vector3d& coords);

/// Rotation ECEF -> ENU at geodetic latitude/longitude (degrees): its rows are the east, north and
/// up unit vectors expressed in ECEF,
///     E = (-sin lon, cos lon, 0)
///     N = (-sin lat cos lon, -sin lat sin lon, cos lat)
///     U = ( cos lat cos lon,  cos lat sin lon, sin lat)
/// so d_enu = R * d_ecef for any difference vector. "Up" is the ellipsoid normal (geodetic
/// latitude), so R does not depend on the ellipsoid. Throws for latitude outside [-90, 90].
Eigen::Matrix3d enu_from_ecef_rotation(double lat_deg, double lon_deg);

/// A local east-north-up tangent frame at a geodetic origin.
///     enu = R * (ecef - origin_ecef),  ecef = origin_ecef + R^T * enu,
/// R = enu_from_ecef_rotation(lat0, lon0). Used to fit in ENU at the control centroid and to
/// express residual vectors of any fit as dE, dN, dU (rotate_to_enu).
class LocalTangentFrame {
 public:
  /// Origin in geodetic coordinates (lat, lon in degrees, h in metres). Throws georient::Error
  /// for a latitude outside [-90, 90] or non-finite values.
  LocalTangentFrame(double lat0_deg, double lon0_deg, double h0_m,
                    Ellipsoid ellipsoid = Ellipsoid::kWgs84);
  /// The tangent frame of an enu Frame (throws unless frame.kind == kEnu).
  explicit LocalTangentFrame(const Frame& enu_frame);

  /// (lat0, lon0, h0).
  const Eigen::Vector3d& origin_geodetic() const { return origin_geodetic_; }
  const Eigen::Vector3d& origin_ecef() const { return origin_ecef_; }
  /// R: rows are the E, N, U unit vectors in ECEF.
  const Eigen::Matrix3d& rotation() const { return rotation_; }
  Ellipsoid ellipsoid() const { return ellipsoid_; }
  /// The kEnu Frame of this origin.
  Frame frame() const;

  Eigen::Vector3d enu_from_ecef(const Eigen::Vector3d& ecef) const;
  Eigen::Vector3d ecef_from_enu(const Eigen::Vector3d& enu) const;
  /// Column-wise enu_from_ecef / ecef_from_enu.
  Eigen::Matrix3Xd enu_from_ecef_columns(const Eigen::Matrix3Xd& ecef) const;
  Eigen::Matrix3Xd ecef_from_enu_columns(const Eigen::Matrix3Xd& enu) const;
  /// A difference vector (a residual) ECEF -> (dE, dN, dU): R * v, no translation.
  Eigen::Vector3d rotate_to_enu(const Eigen::Vector3d& ecef_vector) const {
    return rotation_ * ecef_vector;
  }
  /// Column-wise rotate_to_enu.
  Eigen::Matrix3Xd rotate_to_enu_columns(const Eigen::Matrix3Xd& ecef_vectors) const {
    return rotation_ * ecef_vectors;
  }

 private:
  Eigen::Vector3d origin_geodetic_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d rotation_;
  Ellipsoid ellipsoid_;
};

/// Geodetic (lat, lon, h) of the mean of ECEF points (the columns of `ecef`), the natural origin
/// of a tangent frame for a block. The mean is taken of coordinates shifted by the first point
/// (exact sums of block-sized numbers). The mean lies below the surface by about d^2 / (2 R) for a
/// block of extent d (~0.8 m for 100 km), which is harmless for a tangent-plane origin.
/// Throws georient::Error for an empty or non-finite input.
Eigen::Vector3d geodetic_centroid(const Eigen::Matrix3Xd& ecef,
                                  Ellipsoid ellipsoid = Ellipsoid::kWgs84);

/// Grid convergence and point scale of a UTM/UPS projection at a point.
struct GridScale {
  /// gamma, as in GeographicLib: the bearing of grid north (the northing axis) measured
  /// clockwise from true north, degrees.
  double convergence_deg = 0.0;
  /// k: grid distance / ellipsoidal distance (point scale), 0.9996 on the UTM central meridian.
  double scale = 1.0;
};

/// Meridian convergence and scale of the frame's projection at geodetic (lat, lon) in degrees.
/// Throws georient::Error unless frame.kind == kUtmUps, or when the point is outside the range.
GridScale grid_scale(const Frame& frame, double lat_deg, double lon_deg);

/// Jacobian d(ecef)/d(coords) of to_ecef at `coords`, for propagating covariances:
/// cov_ecef = J * cov * J^T. For kGeodetic the coordinate increments are taken in metres along
/// (north, east, up) — the units and order of the reader's geodetic sigmas (coordinate_file.hpp).
/// Closed form: J = R^T * M with R = enu_from_ecef_rotation at the point (at the origin for enu)
/// and M the map from the frame's increments to (dE, dN, dU) in metres: identity (ecef uses
/// J = I), the (n, e, u) -> (e, n, u) permutation for geodetic, and for UTM/UPS the grid rotated
/// by the convergence g,
/// divided by the point scale k and lengthened for the height h above the ellipsoid:
/// de = (N+h)/(N k) (cos g dE + sin g dN), dn = (M+h)/(M k) (-sin g dE + cos g dN), du = dh,
/// with N, M the prime-vertical and meridian radii of curvature.
Eigen::Matrix3d ecef_jacobian(const Frame& frame, const Eigen::Vector3d& coords);

}  // namespace georient
