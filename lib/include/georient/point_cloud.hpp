// georient: point-cloud files, streamed in constant memory.
//
// transform_point_cloud() reads a cloud in chunks (65536 points by default), hands each chunk's
// coordinates to a caller-supplied map (the similarity transform, composed with any frame
// conversion) and writes the result through AtomicOutputFile: memory use is O(chunk), not O(file),
// so clouds of 1e8 points and more work, and a failure at any point (bad record, truncated file,
// full disk) leaves no output file and any previous one intact.
//
// Formats
//  - kText: one point per line, x y z first, separated by whitespace or by commas (decided per
//    line: a line containing ',' is comma separated). Further columns are kept verbatim: on output
//    only the three coordinate fields of a line are replaced, every other byte (separators, extra
//    columns, '\r' of CRLF files) is copied. Blank lines and lines starting with '#' are copied
//    through. One header line is allowed before the first point (a first non-comment line whose
//    first three fields are not all numbers); later, such a line is an error. Every point line
//    must have the same number of columns as the first.
//  - kPlyAscii, kPlyBinaryLittleEndian, kPlyBinaryBigEndian: PLY 1.0. The `vertex` element must
//    be the first element and must have scalar properties x, y, z of any PLY type (char/int8,
//    uchar/uint8, short/int16, ushort/uint16, int/int32, uint/uint32, float/float32,
//    double/float64); list properties in `vertex` are rejected. Other vertex properties (normals,
//    colours, ...) keep their type and order; within the same encoding they are copied byte for
//    byte (ascii: the token text), across encodings they are converted exactly (every PLY scalar
//    is exactly representable as a double). Elements after the vertices (faces, edges, ...) are
//    copied through unchanged when the output encoding equals the input encoding; converting a
//    file with such elements to another encoding is rejected with an error naming the element.
//    Comments and obj_info lines are kept.
//  - kPcdAscii (PCL's PCD v0.7 / v.5 with DATA ascii): read by read_point_cloud_xyz() only (x, y, z
//    fields; NaN points, PCL's marker for "no return", are skipped). DATA binary is rejected.
//
// Output coordinates are always written as double (PLY `property double x`; text in the shortest
// decimal form that round-trips): the mapped coordinates may be UTM- or ECEF-sized (1e6-6.4e6 m),
// where a float's 24-bit mantissa resolves only 0.06-0.5 m. An input with float x,y,z thus grows
// by 12 bytes per vertex in binary PLY. Conversions: text -> PLY writes x, y, z only (extra text
// columns have no PLY type and are dropped); PLY -> text writes "x y z <other properties>" as the
// PLY ascii record would.
//
// Errors (georient::Error) name the file and the place: `f.xyz:17: column 3 ("12.5x"): not a
// number`, `f.xyz:9: 2 columns, expected 4 as on line 3`, `f.ply: bad header line 5: ...`,
// `f.ply: truncated: vertex 1234 of 5000 (byte offset 37290)`, `f.ply: property "x" has
// unsupported type "int64"`.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <Eigen/Core>

namespace georient {

/// Point-cloud file formats; see the file comment.
enum class PointCloudFormat {
  kAuto,  ///< input: detect (PLY magic, PCD header or .pcd, else text); output: same as input
  kText,
  kPlyAscii,
  kPlyBinaryLittleEndian,
  kPlyBinaryBigEndian,
  kPcdAscii,  ///< reading only
};

/// "auto", "text", "ply_ascii", "ply_binary_little_endian", "ply_binary_big_endian", "pcd_ascii".
const char* point_cloud_format_name(PointCloudFormat format);

/// Options of transform_point_cloud().
struct PointCloudOptions {
  /// Input format; kAuto detects it from the file's content (and a .pcd extension).
  PointCloudFormat input_format = PointCloudFormat::kAuto;
  /// Output format; kAuto writes the input's format. kPcdAscii is not supported for output.
  PointCloudFormat output_format = PointCloudFormat::kAuto;
  /// Points per chunk handed to the map; memory use is a few hundred bytes times this. >= 1.
  Eigen::Index chunk_size = 65536;
};

/// Detects the format of `path` from its first bytes (and a `.pcd` extension). Throws
/// georient::Error when the file cannot be opened or a PLY header names an unknown format.
PointCloudFormat detect_point_cloud_format(const std::string& path);

/// Streams `input_path` to `output_path`, replacing every point's x, y, z by the result of
/// `map_chunk`, which receives the coordinates of one chunk (3 x n, n <= chunk_size, columns in
/// file order) and must transform them in place without changing their number. Everything else
/// is copied as described in the file comment. The output is written atomically; on any error
/// (bad input, map_chunk throwing, write failure) no output file is left. `input_path` and
/// `output_path` must differ. Returns the number of points written.
std::int64_t transform_point_cloud(const std::string& input_path, const std::string& output_path,
                                   const std::function<void(Eigen::Matrix3Xd& xyz)>& map_chunk,
                                   const PointCloudOptions& options = {});

/// Reads all points of a (small) cloud into memory: text (first three columns), PLY (any
/// encoding) or PCD ascii. For clouds that fit in memory (ICP inputs); use
/// transform_point_cloud() for large ones. Throws georient::Error as described above.
Eigen::Matrix3Xd read_point_cloud_xyz(const std::string& path,
                                      PointCloudFormat format = PointCloudFormat::kAuto);

}  // namespace georient
