// georient: reading surveyed (control) and model coordinate files, and matching them by point id.
//
// Format: delimited text, one point per line.
//   - Delimiter: ',', ';', tab or whitespace, detected once per file from the first non-comment
//     line (header or data): ';' if that line has one outside quotes, else ',', else tab, else
//     runs of blanks. A later line using another delimiter (a ';' or a tab inside a field of a
//     ','-file, a ',' or ';' in a tab- or whitespace-file, or a line without the file's delimiter)
//     is an error naming the line. Blanks around fields are ignored.
//   - '#' starts a comment (whole-line or trailing) outside quoted fields; blank lines are skipped;
//     CRLF line ends and a UTF-8 byte-order mark are accepted.
//   - A field starting with '"' is quoted: it may contain delimiters, '#' and blanks, and "" stands
//     for one '"'. A '"' inside an unquoted field is literal (the DMS seconds mark 14.5").
//   - Columns without a header:  id c1 c2 c3 [s | s1 s2 s3 [r12 r13 r23]]  (4, 5, 7 or 10 fields;
//     the first data line fixes the count for the whole file).
//   - An optional header line names the columns. It is recognised when none of the first line's
//     fields 2..4 reads as a number (or, in a geodetic frame, as an angle). Names are matched
//     case-insensitively, in any order; an unknown name is an error naming the column.
//
// Header names (per frame kind; c1 c2 c3 are the frame's canonical coordinates):
//   id                  id, name, point, pt, point_id, pointid
//   ecef                c1 x, c2 y, c3 z
//   local               c1 x|e|east|easting, c2 y|n|north|northing,
//                       c3 z|h|height|u|up|alt|altitude|ellh
//   utm/ups, enu        c1 e|east|easting|x, c2 n|north|northing|y,
//                       c3 h|height|u|up|z|alt|altitude|ellh
//   geodetic            c1 lat|latitude|phi, c2 lon|long|longitude|lambda,
//                       c3 h|height|u|up|z|alt|altitude|ellh
//   isotropic sigma     sigma, s, sd, std
//   per-axis sigmas     PREFIX + AXIS with PREFIX one of s, sd, sigma, sigma_, sd_, std_ and AXIS
//   an
//                       axis letter of the coordinate: ecef x y z; local x|e y|n z|u|h; utm/enu
//                       e|x n|y u|h|z; geodetic lat|n lon|e h|u  (sx, sigma_x, se, sn, su, slat,
//                       slon, sh, ...)
//   correlations        PREFIX + AXIS + AXIS (either order, optionally with '_' between) with
//                       PREFIX r, rho, r_, rho_ (rxy rxz ryz, ren reu rnu, rho_x_y, ...)
//   A header must have the id and the three coordinates, and then no sigma, the isotropic sigma,
//   the three per-axis sigmas, or the three sigmas and the three correlations.
//
// Values:
//   - Numbers are C-locale decimals (std::from_chars: no locale, no decimal comma, no hex).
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
// a line longer than 1 MiB. No record is ever skipped silently.
#pragma once

#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "georient/geodesy.hpp"

namespace georient {

/// One point of a coordinate file.
struct CoordinateRecord {
  std::string id;          ///< point id, non-empty, valid UTF-8, unique in its file
  Eigen::Vector3d coords;  ///< in the frame's canonical order (see file comment)
  /// Covariance of coords (file comment: units and axis order); empty when the file has no sigmas.
  std::optional<Eigen::Matrix3d> covariance;
  int line = 0;  ///< 1-based line number in the file
};

/// Which standard deviations the file carries.
enum class SigmaLayout {
  kNone,       ///< no sigma columns
  kIsotropic,  ///< one sigma for all three axes
  kPerAxis,    ///< s1 s2 s3
  kFull,       ///< s1 s2 s3 r12 r13 r23
};

/// A parsed coordinate file.
struct CoordinateFile {
  std::string path;  ///< path or display name, as used in error messages
  Frame frame;
  std::vector<CoordinateRecord> records;  ///< in file order
  bool has_header = false;
  char delimiter = ' ';  ///< ',', ';', '\t', or ' ' for runs of blanks
  SigmaLayout sigma_layout = SigmaLayout::kNone;

  /// The coordinates as a 3xN array, columns in record order.
  Eigen::Matrix3Xd coordinates() const;
  /// The record with this id, or nullptr.
  const CoordinateRecord* find(std::string_view id) const;
};

/// Longest accepted line, in bytes (without the line end).
inline constexpr std::size_t kMaxCoordinateLineBytes = 1 << 20;

/// Reads a coordinate file. Throws georient::Error (see file comment).
CoordinateFile read_coordinate_file(const std::string& path, const Frame& frame);

/// Reads coordinates from a stream; `display_name` stands for the file name in messages.
CoordinateFile read_coordinates(std::istream& in, const std::string& display_name,
                                const Frame& frame);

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

}  // namespace georient
