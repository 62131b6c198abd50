// georient: reading surveyed (control) and model coordinate files, and matching them by point id.
//
// Format: delimited text, one point per line.
//   - Delimiter: ',', ';', tab or whitespace, detected once per file from the first non-comment
//     line (header or data): ';' if that line has one outside quotes, else ',', else tab, else
//     runs of blanks (with ReadOptions::decimal_comma: ';', then tab or blanks between fields,
//     then ','). A later line using another delimiter (a ';' or a tab inside a field of a
//     ','-file, a ',' or ';' in a tab- or whitespace-file, or a line without the file's delimiter)
//     is an error naming the line. Blanks around fields are ignored.
//   - '#' starts a comment (whole-line or trailing) outside quoted fields; blank lines are skipped;
//     CRLF line ends and a UTF-8 byte-order mark are accepted.
//   - A field starting with '"' is quoted: it may contain delimiters, '#' and blanks, and "" stands
//     for one '"'. A '"' inside an unquoted field is literal (the DMS seconds mark 14.5").
//   - Columns without a header: exactly  id c1 c2 c3  (4 fields). A headerless file with more
//     fields is an error that asks for a header or ReadOptions::columns (`--columns`): numbers
//     after the coordinates (sigmas, omega phi kappa, codes) are never guessed.
//   - ReadOptions::columns maps the fields of a file without a header: letters P (point id),
//     N (north), E (east), Z (height), D (description: carried, not read), as total stations
//     export them ("PNEZD", "PENZ", "PNEZ"), or comma-separated names from the header vocabulary
//     below plus `skip` ("id,n,e,h,skip", "id,x,y,z,sigma [mm]"). N and E are the frame's
//     northing and easting (local: y and x; geodetic: lat and lon); an ecef frame takes names only.
//     With columns given, a header line is an error.
//   - A last column that is a description or `skip` (from a header or from columns) may be
//     missing on a line, as total stations write them; a last description column of a
//     whitespace-delimited file takes the rest of the line ("TREE OAK").
//   - An optional header line names the columns. It is recognised when none of the first line's
//     fields 2..4 reads as a number (or, in a geodetic frame, as an angle). Names are matched
//     case-insensitively, in any order, blanks and '-' read as '_' (`Feature Code` =
//     `feature_code`); an unknown name is an error naming the column, unless it is listed in
//     ReadOptions::ignore_columns (`--ignore-columns`), which reads it as ignored.
//   - A name may carry a unit: `Easting [m]`, `Height (ft)`, `sigma [mm]`, `sx_mm`, `lat [deg]`.
//     Length units: mm, cm, m, ft (international foot, 0.3048 m), usft (US survey foot,
//     1200/3937 m). Coordinates are never converted: a coordinate unit must agree with the frame
//     (metres for ecef/utm/ups/enu and geodetic heights, degrees for latitude and longitude; an
//     error otherwise); in a local frame it states the unit of the file (all coordinate columns
//     and ReadOptions::coordinate_unit must agree). Sigma columns with a unit (or
//     ReadOptions::sigma_unit) are converted into the coordinate unit, which must then be known.
//
// Header names (per frame kind; c1 c2 c3 are the frame's canonical coordinates):
//   id                  id, name, label, point, pt, point_id, pointid, station
//   ecef                c1 x, c2 y, c3 z
//   local               c1 x|e|east|easting, c2 y|n|north|northing,
//                       c3 z|h|height|u|up|alt|altitude|ellh|elevation|elev
//   utm/ups, enu        c1 e|east|easting|x, c2 n|north|northing|y,
//                       c3 h|height|u|up|z|alt|altitude|ellh|elevation|elev
//   geodetic            c1 lat|latitude|phi, c2 lon|long|longitude|lambda,
//                       c3 h|height|u|up|z|alt|altitude|ellh|elevation|elev
//   descriptive         code, desc, descr, description, feature, feature_code, featurecode,
//                       remark, remarks, comment, comments, note, notes, layer: text, carried
//                       (CoordinateRecord::descriptions when ReadOptions::keep_descriptions),
//                       never read as numbers
//   skip                skip: ignored (not carried)
//   point type          type, point_type, use: per point `control` (alias gcp), `check` (alias
//                       chk) or `ignore`, case-insensitive (CoordinateRecord::use); an empty or
//                       other value is an error naming the line (never a silent default). solve
//                       reads it from the control file: check points are left out of the fit
//                       (as --check), ignored points are listed and not used.
//                       Partial control (CoordinateRecord::known): `horizontal` (aliases
//                       control_h, 2d, hz) is a control point known only in its two horizontal
//                       coordinates, `height` (aliases control_v, vertical, 1d) one known only in
//                       height. The coordinates it does not know may be empty (or hold any
//                       number, which is read but not kept: a GNSS export's height of a
//                       horizontal-only point); they come back as NaN. Their sigma and
//                       correlation fields may be empty too. An empty coordinate of a point not
//                       so typed is an error naming the line. Not in an ecef frame (X, Y, Z each
//                       mix horizontal and height: an error); there, and in the model file, every
//                       point is 3-D (solve refuses a partial model point).
//   isotropic sigma     sigma, s, sd, std
//   per-axis sigmas     PREFIX + AXIS with PREFIX one of s, sd, sigma, sigma_, sd_, std_ and AXIS
//                       an axis letter of the coordinate: ecef x y z; local x|e y|n z|u|h;
//                       utm/enu e|x n|y u|h|z; geodetic lat|n lon|e h|u  (sx, sigma_x, se, sn,
//                       su, slat, slon, sh, ...)
//   correlations        PREFIX + AXIS + AXIS (either order, optionally with '_' between) with
//                       PREFIX r, rho, r_, rho_ (rxy rxz ryz, ren reu rnu, rho_x_y, ...)
//   A header must have the id and the three coordinates, and then no sigma, the isotropic sigma,
//   the three per-axis sigmas, or the three sigmas and the three correlations.
//
// Values:
//   - Numbers are C-locale decimals (std::from_chars: no locale, no hex, no thousands separator)
//     with '.' as the decimal point; or with a decimal comma (European exports): detected in a
//     ';'-delimited file from its numbers (the first number with a ',' or a '.' fixes the
//     separator for the whole file; the other one later is an error naming both lines), or
//     forced by ReadOptions::decimal_comma (`--decimal-comma`) for ';', tab or blank delimiters.
//     In a ','-delimited file a decimal comma cannot be told from a field separator: the errors
//     it causes (wrong column count, a quoted "461594,3437") ask "decimal comma?".
//   - In a geodetic frame the latitude and longitude fields may be decimal degrees or
//     degrees-minutes-seconds as read by GeographicLib::DMS::Decode: 47°22'14.5"N, 47:22:14.5,
//     47d22'14.5"S, -8:32:10.2, 8.5W. Also d/m/s letters, 8d32m10.2sE: after a 'd' and an 'm'
//     designator, an 's' that ends the number is the seconds mark (so 47d22m10s is north; write
//     the hemisphere explicitly, 47d22m10sS, for south). A hemisphere letter must suit the column
//     (N/S for latitude, E/W for longitude). Latitude must be in [-90, 90], longitude in
//     [-360, 360].
//   - Coordinates are returned in the frame's canonical order (lat, lon, h / E, N, h / X, Y, Z /
//     e, n, u / x, y, z) whatever the column order.
//   - Standard deviations are in the unit of the coordinates (metres for ecef/utm/ups/enu), except
//     in a geodetic frame, where all three sigmas are in METRES along (north, east, up), i.e. the
//     metric directions of (lat, lon, h), in that order. The covariance is
//     C = D R D with D = diag(s1, s2, s3) and R the correlation matrix [1 r12 r13; r12 1 r23;
//     r13 r23 1] (isotropic: s^2 I), in the same axis order as the coordinates.
//     geodesy.hpp's ecef_jacobian(frame, coords) carries it to ECEF: J C J^T.
//
// Errors: every problem throws georient::Error "NAME:LINE: cause" (NAME the path or the display
// name), with 'column K ("text")' for a bad field: cannot open, empty file or no data records,
// header only, wrong column count, not a number, NaN/infinity, a value overflowing a double
// (1e400), empty or duplicate id (both lines named), non-positive sigma, a correlation outside (-1,
// 1), a covariance that is not positive definite (a Cholesky pivot of the correlation matrix below
// 1e-8), NUL bytes, an id that is not valid UTF-8, a latitude out of range, an unterminated quote,
// a line longer than 1 MiB, a unit that disagrees with the frame. No record is ever skipped
// silently.
//
// Memory: read_coordinate_file keeps every record. CoordinateReader streams: constant memory plus
// the duplicate-id check, which for a regular file keeps only a 64-bit hash per id (an open-
// addressing table at most 70 % full: 11-23 bytes per point) and confirms a hash match exactly by
// re-reading the file up to that line; for a stream or a FIFO it keeps the ids themselves.
// Layer: geodesy (target georient_geodesy, sources in lib/src/geodesy/; docs/ARCHITECTURE.md).
#pragma once

#include <istream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "georient/geodesy.hpp"
#include "georient/names.hpp"

namespace georient {

/// Length units that a file or an option can state (coordinate_file.hpp file comment), and the
/// unit of a frame's coordinates in reports: Earth-tied frames are in metres; a local frame's
/// unit is whatever its file was measured in, kUnknown unless stated (`solve --units`, a header
/// unit such as `x [ft]`).
enum class LengthUnit {
  kUnknown,       ///< not stated: reports say "units"; never a conversion factor
  kMillimetre,    ///< mm
  kCentimetre,    ///< cm
  kMetre,         ///< m
  kFoot,          ///< international foot, 0.3048 m exactly
  kUsSurveyFoot,  ///< US survey foot, 1200/3937 m
};
/// The name table (names.hpp): "mm", "cm", "m", "ft", "usft", then the aliases (metre/meter(s),
/// foot/feet, intl_ft, us_ft, survey_ft, us_survey_foot/feet, sft). kUnknown is not in it.
EnumNames<LengthUnit> length_unit_names();
/// A name or alias of the table, case-insensitive; std::nullopt when unknown. Never kUnknown.
std::optional<LengthUnit> length_unit_from_name(std::string_view name);
/// "units" (kUnknown), "mm", "cm", "m", "ft", "usft".
const char* length_unit_name(LengthUnit unit);
/// Metres per unit: 0.001, 0.01, 1, 0.3048, 1200/3937. Throws georient::Error for kUnknown.
double metres_per(LengthUnit unit);

/// How to read a coordinate file beyond what it says itself; all off by default.
struct ReadOptions {
  /// Column mapping for a file without a header ("PNEZD", "id,n,e,h,skip"); empty: a header
  /// line, or exactly id c1 c2 c3.
  std::string columns;
  /// Header names read as ignored columns instead of an "unknown column name" error
  /// (case-insensitive, blanks and '-' as '_').
  std::vector<std::string> ignore_columns;
  /// ',' is the decimal separator (else detected in ';'-delimited files). Not for ','-files.
  bool decimal_comma = false;
  /// Unit of the sigma columns whose name states none; std::nullopt: the coordinate unit.
  std::optional<LengthUnit> sigma_unit;
  /// Unit of a local frame's coordinates when known from elsewhere (a header unit must agree).
  std::optional<LengthUnit> coordinate_unit;
  /// Keep the text of descriptive columns in CoordinateRecord::descriptions.
  bool keep_descriptions = false;
};

/// Checks a ReadOptions::columns value for `frame` without reading a file (for usage errors
/// before any input is read). Throws georient::Error with the cause.
void check_column_spec(const std::string& columns, const Frame& frame);

/// What a point is for, from a point-type column (file comment).
enum class PointUse {
  kUnspecified,  ///< the file has no type column
  kControl,      ///< in the fit
  kCheck,        ///< left out of the fit, reported as a check point
  kIgnore,       ///< not used at all (listed in the report)
};
/// The name table (names.hpp): "control", "check", "ignore", aliases "gcp", "chk". kUnspecified
/// is not in it. Lookup is exact: the reader lower-cases first.
EnumNames<PointUse> point_use_names();
const char* point_use_name(PointUse use);  ///< "unspecified" for kUnspecified
std::optional<PointUse> point_use_from_name(std::string_view name);

/// Which coordinates of a point are known (a partial control point: the type column, file
/// comment). Horizontal: the frame's first two canonical coordinates (lat lon / E N / e n / x y),
/// height: the third.
enum class KnownComponents {
  kAll,         ///< a 3-D point
  kHorizontal,  ///< known only horizontally (2-D)
  kHeight,      ///< known only in height (1-D)
};
/// "3-D", "horizontal", "height".
const char* known_components_name(KnownComponents known);
/// Bit k set: canonical coordinate k is known (7, 3 or 4).
inline unsigned known_mask(KnownComponents known) {
  return known == KnownComponents::kAll ? 7u : known == KnownComponents::kHorizontal ? 3u : 4u;
}

/// One point of a coordinate file.
struct CoordinateRecord {
  std::string id;  ///< point id, non-empty, valid UTF-8, unique in its file
  /// In the frame's canonical order (see file comment); NaN for a coordinate `known` says is
  /// not known.
  Eigen::Vector3d coords;
  /// Covariance of coords (file comment: units and axis order); empty when the file has no sigmas.
  /// For a partial point only the block of the known coordinates is data: an unknown axis holds
  /// a placeholder variance (the largest known one) and no correlation with the known ones.
  std::optional<Eigen::Matrix3d> covariance;
  KnownComponents known = KnownComponents::kAll;  ///< a partial control point (type column)
  int line = 0;                                   ///< 1-based line number in the file
  PointUse use = PointUse::kUnspecified;          ///< from a point-type column, if the file has one
  /// Descriptive columns' text, in file order (ReadOptions::keep_descriptions only).
  std::vector<std::string> descriptions;
};

/// Which standard deviations the file carries.
enum class SigmaLayout {
  kNone,       ///< no sigma columns
  kIsotropic,  ///< one sigma for all three axes
  kPerAxis,    ///< s1 s2 s3
  kFull,       ///< s1 s2 s3 r12 r13 r23
};

/// What a file said about itself (known once its first record is read).
struct CoordinateFormat {
  bool has_header = false;
  char delimiter = ' ';        ///< ',', ';', '\t', or ' ' for runs of blanks
  bool decimal_comma = false;  ///< numbers use ',' as the decimal separator
  SigmaLayout sigma_layout = SigmaLayout::kNone;
  /// The coordinate unit when stated (header or ReadOptions), or implied by the frame (metres).
  std::optional<LengthUnit> coordinate_unit;
  /// Names of the descriptive columns (header text, or "description" for --columns D).
  std::vector<std::string> description_names;
};

/// A parsed coordinate file.
struct CoordinateFile {
  std::string path;  ///< path or display name, as used in error messages
  Frame frame;
  std::vector<CoordinateRecord> records;  ///< in file order
  bool has_header = false;
  char delimiter = ' ';  ///< ',', ';', '\t', or ' ' for runs of blanks
  SigmaLayout sigma_layout = SigmaLayout::kNone;
  CoordinateFormat format;  ///< everything the file said about itself (repeats the above)

  /// The coordinates as a 3xN array, columns in record order.
  Eigen::Matrix3Xd coordinates() const;
  /// The record with this id, or nullptr.
  const CoordinateRecord* find(std::string_view id) const;
};

/// Longest accepted line, in bytes (without the line end).
inline constexpr std::size_t kMaxCoordinateLineBytes = 1 << 20;

/// Reads a coordinate file. Throws georient::Error (see file comment).
CoordinateFile read_coordinate_file(const std::string& path, const Frame& frame,
                                    const ReadOptions& options = {});

/// Reads coordinates from a stream; `display_name` stands for the file name in messages.
CoordinateFile read_coordinates(std::istream& in, const std::string& display_name,
                                const Frame& frame, const ReadOptions& options = {});

/// Reads a coordinate file record by record in constant memory (see "Memory" above), with every
/// check of read_coordinate_file; at the end, the same "no data records" errors.
class CoordinateReader {
 public:
  /// Opens `path`. Throws georient::Error when it cannot be opened.
  CoordinateReader(const std::string& path, const Frame& frame, const ReadOptions& options = {});
  /// Reads `in` (which must outlive the reader); ids are kept exactly for the duplicate check.
  CoordinateReader(std::istream& in, const std::string& display_name, const Frame& frame,
                   const ReadOptions& options = {});
  ~CoordinateReader();
  CoordinateReader(const CoordinateReader&) = delete;
  CoordinateReader& operator=(const CoordinateReader&) = delete;

  /// The next record into `record`; false at the end of the file. Throws georient::Error.
  bool next(CoordinateRecord& record);
  /// What the file said about itself so far (complete after the first record).
  const CoordinateFormat& format() const;
  const std::string& name() const;
  const Frame& frame() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Points of two files paired by identical id (byte-wise, case-sensitive).
struct Matched {
  std::vector<std::string> ids;  ///< common ids, in source-file order
  Eigen::Matrix3Xd source;       ///< column i: the source coordinates of ids[i]
  Eigen::Matrix3Xd target;       ///< column i: the target coordinates of ids[i]
  std::vector<std::optional<Eigen::Matrix3d>> source_covariance;  ///< per column, may be empty
  std::vector<std::optional<Eigen::Matrix3d>> target_covariance;
  std::vector<int> source_line, target_line;  ///< per column, line numbers for messages
  std::vector<std::string> only_in_source;    ///< source ids without a partner, source order
  std::vector<std::string> only_in_target;    ///< target ids without a partner, target order
};

/// Pairs the records of `source` and `target` by id. Ids in only one file are listed, never
/// dropped silently; the caller decides whether to report or fail. Never throws for data.
Matched match_by_id(const CoordinateFile& source, const CoordinateFile& target);

/// Ids of `a` that equal an id of `b` when ASCII case is ignored (the usual cause of "0 common
/// points": gcp01 against GCP01). Pairs (id in a, id in b), in `a`'s order; each id of `b` is
/// used once.
std::vector<std::pair<std::string, std::string>> case_insensitive_pairs(
    const std::vector<std::string>& a, const std::vector<std::string>& b);

}  // namespace georient
