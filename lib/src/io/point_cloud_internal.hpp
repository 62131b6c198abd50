// Private to the point cloud reader and writers (not installed): the types the formats share.
// point_cloud.cpp opens a file, reads its layout by format (read_layout) and streams it through a
// Reader, the map and a Writer. Per format family:
//   text (xyz, csv, pts)   point_cloud_text.cpp  header scan, TextReader, text column header
//   PLY                    point_cloud_ply.cpp   header, PLY header of an output
//   PCD                    point_cloud_pcd.cpp   header, PCD header of an output
//   LAS                    point_cloud_las.cpp   header, LasReader, LasWriter (ASPRS LAS 1.0-1.4)
// PLY and PCD records (fixed Scalar fields, ascii or binary) are read by the RecordReader
// (point_cloud_record.cpp) and written by the FieldWriter (point_cloud_writer.cpp).
// A new format (LAS) is one more file: a Family, its magic in magic_of(), a read_<fmt>_header()
// that fills a Layout, a Reader subclass (make_reader) and, when its records are not Scalar
// fields, a Writer subclass (make_writer).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "georient/point_cloud.hpp"
#include "text/text.hpp"

namespace georient::point_cloud_internal {

using Index = Eigen::Index;

// ---------------------------------------------------------------------------------------------
// Numbers and messages (point_cloud_common.cpp)

// The text toolkit's numbers (whole tokens, exact, C syntax), blanks, case and line ends.
using text::append_shortest;
using text::is_blank;
using text::lower;
using text::NumberError;
using text::parse_number;
using text::strip_bom;
using text::strip_cr;

// A coordinate or normal: the cause when the token is not a finite double (worded as the point
// cloud messages word it: an empty field is "not a number"), else nullptr.
const char* finite_number(std::string_view token, double& value);

// A token for a message: quoted, control bytes (NUL, ...) escaped as \xHH, long ones shortened,
// so that a binary file never cuts or garbles the message.
std::string quoted(std::string_view s);

struct Span {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
};

// Splits at whitespace, or at commas when the line has one (fields then trimmed).
void split_fields(const std::string& line, bool allow_commas, std::vector<Span>& fields);

inline std::string_view field(const std::string& line, Span s) {
  return std::string_view(line).substr(s.begin, s.end - s.begin);
}

// ---------------------------------------------------------------------------------------------
// Scalar types (PLY's and PCD's; point_cloud_scalar.cpp)

enum class Scalar {
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat32,
  kFloat64
};

std::optional<Scalar> ply_scalar_from_name(const std::string& s);
const char* ply_scalar_name(Scalar t);  // nullptr for the 64-bit integers (not in PLY)
std::size_t scalar_size(Scalar t);
inline bool is_float(Scalar t) { return t == Scalar::kFloat32 || t == Scalar::kFloat64; }
char pcd_type_letter(Scalar t);
bool host_is_little_endian();

template <typename T>
T load(const char* p, bool swap) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T v;
  std::memcpy(&v, bytes, sizeof(T));
  return v;
}

template <typename T>
void store(T v, bool swap, std::string& out) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  out.append(bytes, sizeof(T));
}

// Exact for every type but the 64-bit integers (used for coordinates and normals only, which
// must not be 64-bit integers).
double decode_scalar(const char* p, Scalar t, bool swap);
// Binary scalar -> ascii token (integers as integers, float in float's shortest form).
void append_scalar_text(const char* p, Scalar t, bool swap, std::string& out);
// Ascii token -> binary scalar; false when the token is not a value of that type.
bool store_token(std::string_view token, Scalar t, bool swap, std::string& out);

// ---------------------------------------------------------------------------------------------
// Formats and files (point_cloud_common.cpp)

enum class Family { kText, kPly, kPcd, kLas };

Family family(PointCloudFormat f);
bool is_binary(PointCloudFormat f);
// Binary data in the other byte order than the host's (PCD binary is little-endian).
bool needs_swap(PointCloudFormat f);
const char* family_name(Family f);

struct InputFile {
  std::string path;
  std::ifstream in;
  std::vector<char> buffer = std::vector<char>(1 << 20);

  explicit InputFile(const std::string& p) : path(p) {
    in.rdbuf()->pubsetbuf(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    in.open(p, std::ios::binary);
    if (!in) throw Error(p + ": cannot open: " + std::strerror(errno));
  }
};

FileMagic magic_of(std::string_view head);

// ---------------------------------------------------------------------------------------------
// Layout: the fields of one point record, whatever the format

struct PlyProperty {
  std::string name;
  Scalar type = Scalar::kFloat32;
  bool is_list = false;
  Scalar count_type = Scalar::kUInt8;  // list properties: the type of the item count
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> properties;
};

// Roles of a field: coordinate 0-2, normal component 3-5, or none.
constexpr int kNoRole = -1;

struct Field {
  std::string name;
  Scalar type = Scalar::kFloat64;
  std::size_t offset = 0;  // byte offset in a binary record
  int role = kNoRole;
  // A LAS extra-bytes field whose descriptor states a scale and/or offset: its value is
  // raw * scale + add. Formats other than LAS get that value, as a double; LAS keeps the raw bytes
  // and the descriptor.
  bool scaled = false;
  double scale = 1.0, add = 0.0;
};

// What a LAS header states beyond the fields (point_cloud_las.cpp).
struct LasInfo;

struct Layout {
  PointCloudFormat format = PointCloudFormat::kText;
  std::vector<Field> fields;
  std::size_t record_size = 0;
  std::array<int, 6> role{{-1, -1, -1, -1, -1, -1}};  // field index of x y z nx ny nz
  std::int64_t count = -1;                            // declared point count (PLY, PCD)
  std::int64_t data_offset = 0;                       // byte offset of the first record
  std::int64_t header_lines = 0;                      // lines before the first record
  // PLY
  std::vector<std::string> ply_lines;  // header lines between "format" and "end_header"
  std::vector<int> ply_field_line;     // per vertex field: its index in ply_lines
  std::vector<PlyElement> elements;
  // PCD
  std::int64_t width = 0;
  std::int64_t height = 1;
  // text
  std::int64_t text_header_line = 0;  // line number of the header line, 0 when none
  std::int64_t pts_count_line = 0;    // line number of a Leica PTS point-count line, 0 when none
  std::int64_t pts_count = -1;        // the count it states
  int unnamed_columns = 0;
  // LAS
  std::shared_ptr<const LasInfo> las;

  bool has_normals() const { return role[3] >= 0; }
  std::string normal_names() const {
    if (!has_normals()) return {};
    return fields[static_cast<std::size_t>(role[3])].name + " " +
           fields[static_cast<std::size_t>(role[4])].name + " " +
           fields[static_cast<std::size_t>(role[5])].name;
  }
  const PlyElement* trailing_element() const {  // the first element with data after the vertices
    for (std::size_t i = 1; i < elements.size(); ++i) {
      if (elements[i].count > 0) return &elements[i];
    }
    return nullptr;
  }
};

// Finds x y z and the normals among the field names (`any_case` for text headers).
void assign_roles(Layout& l, const std::string& path);

// The layouts, one reader per format family: the header consumed, `f` at the first record.
Layout read_ply_header(InputFile& f);
Layout read_pcd_header(InputFile& f);
Layout read_las_header(InputFile& f);
// Text: scans the start of the file at `path` (its own stream) for a header and the columns.
Layout scan_text_layout(const std::string& path);

// ---------------------------------------------------------------------------------------------
// Chunks and readers

struct Pass {
  Index before = 0;  // copy before point `before` of the chunk
  std::string line;
  bool header = false;
};

struct Chunk {
  PointCloudChunk pub;
  Index size = 0;
  std::int64_t first_index = 0;            // index of the first point in the file
  std::vector<std::string> lines;          // ascii: the record lines
  std::vector<std::int64_t> line_numbers;  // ascii
  std::vector<Span> spans;                 // ascii: one per field and point
  std::vector<Pass> passthrough;           // text
  std::string raw;                         // binary: size * record_size bytes
  std::vector<unsigned char> no_return;    // PCD: 1 for an all-NaN ("no return") point
  Index no_return_count = 0;

  void start(const Layout& l, Index max_points, std::int64_t first) {
    size = 0;
    first_index = first;
    passthrough.clear();
    spans.clear();
    pub.xyz.resize(3, max_points);
    pub.normals.resize(3, l.has_normals() ? max_points : 0);
    no_return_count = 0;
    no_return.assign(static_cast<std::size_t>(max_points), 0);
    if (!is_binary(l.format)) {
      if (static_cast<Index>(lines.size()) < max_points) {
        lines.resize(static_cast<std::size_t>(max_points));
      }
      line_numbers.resize(static_cast<std::size_t>(max_points));
    }
  }
  void finish_points(const Layout& l) {
    if (pub.xyz.cols() != size) pub.xyz.conservativeResize(3, size);
    if (l.has_normals() && pub.normals.cols() != size) pub.normals.conservativeResize(3, size);
  }
};

// Where point i of the chunk is: "f.xyz:12", "f.ply:12: vertex 3", "f.pcd: point 3 (byte ...)".
std::string where(const Layout& l, const std::string& path, const Chunk& c, Index i);

class Reader {
 public:
  Reader(InputFile& f, const Layout& l) : f_(f), l_(l) {}
  virtual ~Reader() = default;
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  /// Reads up to `max_points` points; returns false when none were left.
  virtual bool read_chunk(Chunk& chunk, Index max_points) = 0;
  /// After the last point: checks what follows (elements, trailing data) and copies the PLY
  /// elements after the vertices to `out` when it is not null.
  virtual void finish(std::ostream* out) = 0;
  /// Text: lines after the last point (trailing comments).
  std::vector<Pass> trailing;

 protected:
  InputFile& f_;
  const Layout& l_;
  std::int64_t read_ = 0;
};

std::unique_ptr<Reader> make_text_reader(InputFile& f, const Layout& l);
// PLY and PCD records (the vertex element of PLY), ascii or binary.
std::unique_ptr<Reader> make_record_reader(InputFile& f, const Layout& l);
std::unique_ptr<Reader> make_las_reader(InputFile& f, const Layout& l);

// ---------------------------------------------------------------------------------------------
// Writers

// Writes the points of one input layout in an output format: header, chunks, trailing lines.
class Writer {
 public:
  virtual ~Writer() = default;
  virtual void write_header(std::int64_t num_points) = 0;
  virtual void write_chunk(const Chunk& c) = 0;
  /// Text: the lines after the last point of a text input.
  virtual void write_trailing(const std::vector<Pass>& lines) = 0;
  /// After the trailing lines, before the commit (LAS: EVLRs, then the final header).
  virtual void finish() {}
  /// What the caller should tell the user (LAS: a CRS record dropped).
  std::vector<std::string> notes;
};

// Text, PLY and PCD output of any of these inputs (point_cloud_writer.cpp).
std::unique_ptr<Writer> make_field_writer(const std::string& input_path, const Layout& in,
                                          PointCloudFormat out_format, std::ostream& out);

// What an output header states: the input's fields in output order with their output types.
struct HeaderSpec {
  const Layout& in;
  PointCloudFormat out_format;
  const std::vector<std::size_t>& order;  // output field order (input field indices)
  const std::vector<Scalar>& out_type;    // per input field: its type in the output
  char separator;                         // text output: ' ' or ','
  std::int64_t num_points;
};
// LAS output of any input (point_cloud_las.cpp). `map` gives the output extent before
// streaming (the input header's box corners); `options` the output CRS and resolution.
std::unique_ptr<Writer> make_las_writer(const std::string& input_path, const Layout& in,
                                        const PointCloudMap& map, const PointCloudOptions& options,
                                        std::ostream& out);

std::string text_header(const HeaderSpec& h);  // point_cloud_text.cpp
std::string ply_header(const HeaderSpec& h);   // point_cloud_ply.cpp
std::string pcd_header(const HeaderSpec& h);   // point_cloud_pcd.cpp

}  // namespace georient::point_cloud_internal
