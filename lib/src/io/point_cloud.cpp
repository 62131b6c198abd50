#include "georient/point_cloud.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/LU>

#include "georient/atomic_file.hpp"
#include "georient/error.hpp"

namespace georient {
namespace {

using Index = Eigen::Index;

// ---------------------------------------------------------------------------------------------
// Numbers and messages

// Locale-independent, exact (correctly rounded) parse of a whole token; accepts a leading '+'.
template <typename T>
bool parse_number(std::string_view token, T& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  return result.ec == std::errc() && result.ptr == token.data() + token.size();
}

// A coordinate or normal: the cause when the token is not a finite double, else empty.
const char* finite_number(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return "not a number";
  const auto r = std::from_chars(token.data(), token.data() + token.size(), value);
  if (r.ptr != token.data() + token.size() ||
      (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
    return "not a number";
  }
  if (r.ec == std::errc::result_out_of_range) return "out of the range of a double";
  if (!std::isfinite(value)) return "not a finite number";
  return nullptr;
}

// Shortest decimal that round-trips (to_chars without precision): never truncated.
template <typename T>
void append_number(std::string& out, T value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

std::string number_text(double v) {
  std::string s;
  append_number(s, v);
  return s;
}

// A token for a message: quoted, control bytes (NUL, ...) escaped as \xHH, long ones shortened,
// so that a binary file never cuts or garbles the message.
std::string quoted(std::string_view s) {
  std::string r = "\"";
  const std::size_t limit = 60;
  for (std::size_t i = 0; i < s.size() && i < limit; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == '"' || c == '\\') {
      r += '\\';
      r += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      r += b;
    } else {
      r += static_cast<char>(c);
    }
  }
  if (s.size() > limit) r += "...";
  return r + "\"";
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

struct Span {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
};

// Splits at whitespace, or at commas when the line has one (fields then trimmed).
void split_fields(const std::string& line, bool allow_commas, std::vector<Span>& fields) {
  fields.clear();
  const std::size_t n = line.size();
  if (allow_commas && line.find(',') != std::string::npos) {
    std::size_t start = 0;
    while (true) {
      std::size_t stop = line.find(',', start);
      if (stop == std::string::npos) stop = n;
      std::size_t b = start, e = stop;
      while (b < e && is_space(line[b])) ++b;
      while (e > b && is_space(line[e - 1])) --e;
      fields.push_back({static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(e)});
      if (stop == n) break;
      start = stop + 1;
    }
    return;
  }
  std::size_t i = 0;
  while (i < n) {
    while (i < n && is_space(line[i])) ++i;
    if (i == n) break;
    const std::size_t b = i;
    while (i < n && !is_space(line[i])) ++i;
    fields.push_back({static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(i)});
  }
}

std::string_view field(const std::string& line, Span s) {
  return std::string_view(line).substr(s.begin, s.end - s.begin);
}

std::string lower(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

// A UTF-8 byte order mark before the first line of a text cloud (as some Windows tools write).
void strip_bom(std::string& line) {
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
}

bool is_blank_line(const std::string& line) {
  return std::all_of(line.begin(), line.end(), [](char c) { return is_space(c); });
}

// ---------------------------------------------------------------------------------------------
// Scalar types (PLY's and PCD's)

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

std::optional<Scalar> ply_scalar_from_name(const std::string& s) {
  if (s == "char" || s == "int8") return Scalar::kInt8;
  if (s == "uchar" || s == "uint8") return Scalar::kUInt8;
  if (s == "short" || s == "int16") return Scalar::kInt16;
  if (s == "ushort" || s == "uint16") return Scalar::kUInt16;
  if (s == "int" || s == "int32") return Scalar::kInt32;
  if (s == "uint" || s == "uint32") return Scalar::kUInt32;
  if (s == "float" || s == "float32") return Scalar::kFloat32;
  if (s == "double" || s == "float64") return Scalar::kFloat64;
  return std::nullopt;
}

const char* ply_scalar_name(Scalar t) {
  switch (t) {
    case Scalar::kInt8:
      return "char";
    case Scalar::kUInt8:
      return "uchar";
    case Scalar::kInt16:
      return "short";
    case Scalar::kUInt16:
      return "ushort";
    case Scalar::kInt32:
      return "int";
    case Scalar::kUInt32:
      return "uint";
    case Scalar::kFloat32:
      return "float";
    case Scalar::kFloat64:
      return "double";
    case Scalar::kInt64:
    case Scalar::kUInt64:
      break;
  }
  return nullptr;  // PLY has no 64-bit integers
}

std::size_t scalar_size(Scalar t) {
  switch (t) {
    case Scalar::kInt8:
    case Scalar::kUInt8:
      return 1;
    case Scalar::kInt16:
    case Scalar::kUInt16:
      return 2;
    case Scalar::kInt32:
    case Scalar::kUInt32:
    case Scalar::kFloat32:
      return 4;
    case Scalar::kInt64:
    case Scalar::kUInt64:
    case Scalar::kFloat64:
      return 8;
  }
  return 0;
}

bool is_float(Scalar t) { return t == Scalar::kFloat32 || t == Scalar::kFloat64; }

char pcd_type_letter(Scalar t) {
  if (is_float(t)) return 'F';
  return (t == Scalar::kInt8 || t == Scalar::kInt16 || t == Scalar::kInt32 || t == Scalar::kInt64)
             ? 'I'
             : 'U';
}

bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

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
double decode_scalar(const char* p, Scalar t, bool swap) {
  switch (t) {
    case Scalar::kInt8:
      return load<std::int8_t>(p, false);
    case Scalar::kUInt8:
      return load<std::uint8_t>(p, false);
    case Scalar::kInt16:
      return load<std::int16_t>(p, swap);
    case Scalar::kUInt16:
      return load<std::uint16_t>(p, swap);
    case Scalar::kInt32:
      return load<std::int32_t>(p, swap);
    case Scalar::kUInt32:
      return load<std::uint32_t>(p, swap);
    case Scalar::kInt64:
      return static_cast<double>(load<std::int64_t>(p, swap));
    case Scalar::kUInt64:
      return static_cast<double>(load<std::uint64_t>(p, swap));
    case Scalar::kFloat32:
      return load<float>(p, swap);
    case Scalar::kFloat64:
      return load<double>(p, swap);
  }
  return 0.0;
}

// Binary scalar -> ascii token (integers as integers, float in float's shortest form).
void append_scalar_text(const char* p, Scalar t, bool swap, std::string& out) {
  switch (t) {
    case Scalar::kFloat32:
      return append_number(out, load<float>(p, swap));
    case Scalar::kFloat64:
      return append_number(out, load<double>(p, swap));
    case Scalar::kInt64:
      return append_number(out, load<std::int64_t>(p, swap));
    case Scalar::kUInt64:
      return append_number(out, load<std::uint64_t>(p, swap));
    default:
      return append_number(out, static_cast<long long>(decode_scalar(p, t, swap)));
  }
}

template <typename T>
bool store_integer_token(std::string_view token, bool swap, std::string& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  T v{};
  const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
  if (!token.empty() && r.ec == std::errc() && r.ptr == token.data() + token.size()) {
    store(v, swap, out);
    return true;
  }
  double d;  // "3.0", "1e2": integral values written as floats
  if (!parse_number(token, d) || d != std::floor(d) ||
      d < static_cast<double>(std::numeric_limits<T>::min()) ||
      d > static_cast<double>(std::numeric_limits<T>::max()) || std::abs(d) > 9.0e15) {
    return false;
  }
  store(static_cast<T>(d), swap, out);
  return true;
}

// Ascii token -> binary scalar; false when the token is not a value of that type.
bool store_token(std::string_view token, Scalar t, bool swap, std::string& out) {
  switch (t) {
    case Scalar::kInt8:
      return store_integer_token<std::int8_t>(token, false, out);
    case Scalar::kUInt8:
      return store_integer_token<std::uint8_t>(token, false, out);
    case Scalar::kInt16:
      return store_integer_token<std::int16_t>(token, swap, out);
    case Scalar::kUInt16:
      return store_integer_token<std::uint16_t>(token, swap, out);
    case Scalar::kInt32:
      return store_integer_token<std::int32_t>(token, swap, out);
    case Scalar::kUInt32:
      return store_integer_token<std::uint32_t>(token, swap, out);
    case Scalar::kInt64:
      return store_integer_token<std::int64_t>(token, swap, out);
    case Scalar::kUInt64:
      return store_integer_token<std::uint64_t>(token, swap, out);
    case Scalar::kFloat32: {
      float v;
      if (!parse_number(token, v)) return false;
      store(v, swap, out);
      return true;
    }
    case Scalar::kFloat64: {
      double v;
      if (!parse_number(token, v)) return false;
      store(v, swap, out);
      return true;
    }
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Formats and files

enum class Family { kText, kPly, kPcd };

Family family(PointCloudFormat f) {
  switch (f) {
    case PointCloudFormat::kPlyAscii:
    case PointCloudFormat::kPlyBinaryLittleEndian:
    case PointCloudFormat::kPlyBinaryBigEndian:
      return Family::kPly;
    case PointCloudFormat::kPcdAscii:
    case PointCloudFormat::kPcdBinary:
      return Family::kPcd;
    default:
      return Family::kText;
  }
}

bool is_binary(PointCloudFormat f) {
  return f == PointCloudFormat::kPlyBinaryLittleEndian ||
         f == PointCloudFormat::kPlyBinaryBigEndian || f == PointCloudFormat::kPcdBinary;
}

// Binary data in the other byte order than the host's (PCD binary is little-endian).
bool needs_swap(PointCloudFormat f) {
  if (!is_binary(f)) return false;
  return (f == PointCloudFormat::kPlyBinaryBigEndian) == host_is_little_endian();
}

const char* family_name(Family f) {
  return f == Family::kPly ? "PLY" : f == Family::kPcd ? "PCD" : "text";
}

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

FileMagic magic_of(std::string_view head) {
  if (head.rfind("LASF", 0) == 0) return FileMagic::kLas;
  if (head == "ply" || head.rfind("ply\n", 0) == 0 || head.rfind("ply\r\n", 0) == 0) {
    return FileMagic::kPly;
  }
  if (head.rfind("# .PCD", 0) == 0 || head.rfind("VERSION", 0) == 0) return FileMagic::kPcd;
  return FileMagic::kNone;
}

[[noreturn]] void refuse_las(const std::string& path) {
  throw Error(path +
              ": LAS is not supported yet (the file starts with the LAS magic bytes "
              "\"LASF\")");
}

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
};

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

constexpr const char* kNormalNames[2][3] = {{"nx", "ny", "nz"},
                                            {"normal_x", "normal_y", "normal_z"}};

// Finds x y z and the normals among the field names (`any_case` for text headers).
void assign_roles(Layout& l, const std::string& path) {
  const bool any_case = family(l.format) == Family::kText;
  std::array<std::array<int, 3>, 2> normal{{{{-1, -1, -1}}, {{-1, -1, -1}}}};
  for (std::size_t i = 0; i < l.fields.size(); ++i) {
    const std::string n = any_case ? lower(l.fields[i].name) : l.fields[i].name;
    for (int k = 0; k < 3; ++k) {
      if (n == std::string(1, static_cast<char>('x' + k))) {
        if (l.role[k] >= 0) throw Error(path + ": duplicate field \"" + l.fields[i].name + "\"");
        l.role[k] = static_cast<int>(i);
      }
      for (int s = 0; s < 2; ++s) {
        if (n == kNormalNames[s][k]) {
          if (normal[s][k] >= 0) {
            throw Error(path + ": duplicate field \"" + l.fields[i].name + "\"");
          }
          normal[s][k] = static_cast<int>(i);
        }
      }
    }
  }
  for (int s = 0; s < 2 && !l.has_normals(); ++s) {
    if (normal[s][0] >= 0 && normal[s][1] >= 0 && normal[s][2] >= 0) {
      for (int k = 0; k < 3; ++k) l.role[3 + k] = normal[s][k];
    }
  }
  for (int r = 0; r < 6; ++r) {
    if (l.role[r] < 0) continue;
    Field& f = l.fields[static_cast<std::size_t>(l.role[r])];
    f.role = r;
    if (r < 3 && (f.type == Scalar::kInt64 || f.type == Scalar::kUInt64)) {
      throw Error(path + ": coordinate field \"" + f.name + "\" has a 64-bit integer type");
    }
    if (r >= 3 && !is_float(f.type)) {
      throw Error(path + ": normal field \"" + f.name +
                  "\" has an integer type, which cannot hold a mapped normal");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// PLY header

Layout read_ply_header(InputFile& f) {
  Layout h;
  std::string line;
  int line_number = 0;
  auto bad = [&](const std::string& cause) -> Error {
    return Error(f.path + ": bad PLY header line " + std::to_string(line_number) + ": " + cause);
  };
  if (!std::getline(f.in, line)) throw Error(f.path + ": empty file");
  ++line_number;
  strip_cr(line);
  if (line != "ply") throw Error(f.path + ": not a PLY file (first line is not \"ply\")");
  bool have_format = false, have_end = false;
  std::vector<Span> fields;
  while (std::getline(f.in, line)) {
    ++line_number;
    strip_cr(line);
    split_fields(line, false, fields);
    if (fields.empty()) continue;
    const std::string keyword(field(line, fields[0]));
    if (keyword == "end_header") {
      have_end = true;
      break;
    }
    if (keyword == "comment" || keyword == "obj_info") {
      h.ply_lines.push_back(line);
      continue;
    }
    if (keyword == "format") {
      if (fields.size() != 3 || field(line, fields[2]) != "1.0") {
        throw bad("expected \"format <ascii|binary_little_endian|binary_big_endian> 1.0\"");
      }
      const auto kind = field(line, fields[1]);
      if (kind == "ascii") {
        h.format = PointCloudFormat::kPlyAscii;
      } else if (kind == "binary_little_endian") {
        h.format = PointCloudFormat::kPlyBinaryLittleEndian;
      } else if (kind == "binary_big_endian") {
        h.format = PointCloudFormat::kPlyBinaryBigEndian;
      } else {
        throw bad("unknown format " + quoted(kind));
      }
      have_format = true;
      continue;
    }
    if (keyword == "element") {
      std::int64_t count = -1;
      if (fields.size() != 3 || !parse_number(field(line, fields[2]), count) || count < 0) {
        throw bad("expected \"element <name> <count>\"");
      }
      h.elements.push_back({std::string(field(line, fields[1])), count, {}});
      h.ply_lines.push_back(line);
      continue;
    }
    if (keyword == "property") {
      if (h.elements.empty()) throw bad("property before any element");
      PlyElement& e = h.elements.back();
      PlyProperty p;
      const auto type_of = [&](std::size_t i) {
        const std::string type(field(line, fields[i]));
        const auto t = ply_scalar_from_name(type);
        if (!t) {
          throw Error(f.path + ": property \"" + std::string(field(line, fields.back())) +
                      "\" has unsupported type \"" + type + "\" (header line " +
                      std::to_string(line_number) + ")");
        }
        return *t;
      };
      if (fields.size() >= 2 && field(line, fields[1]) == "list") {
        if (fields.size() != 5) throw bad("expected \"property list <count type> <type> <name>\"");
        p.is_list = true;
        p.name = std::string(field(line, fields[4]));
        if (h.elements.size() == 1 && e.name == "vertex") {
          throw Error(f.path + ": list property \"" + p.name +
                      "\" in element vertex is not supported");
        }
        p.count_type = type_of(2);
        p.type = type_of(3);
        if (is_float(p.count_type)) throw bad("a list count must have an integer type");
      } else {
        if (fields.size() != 3) throw bad("expected \"property <type> <name>\"");
        p.name = std::string(field(line, fields[2]));
        p.type = type_of(1);
      }
      if (e.name == "vertex" && h.elements.size() == 1) {
        Field fd;
        fd.name = p.name;
        fd.type = p.type;
        fd.offset = h.record_size;
        h.record_size += scalar_size(p.type);
        h.fields.push_back(fd);
        h.ply_field_line.push_back(static_cast<int>(h.ply_lines.size()));
      }
      e.properties.push_back(p);
      h.ply_lines.push_back(line);
      continue;
    }
    throw bad("unknown keyword " + quoted(keyword));
  }
  if (!have_end) throw Error(f.path + ": bad PLY header: no end_header line");
  if (!have_format) throw Error(f.path + ": bad PLY header: no format line");
  if (h.elements.empty() || h.elements.front().name != "vertex") {
    throw Error(f.path + ": unsupported PLY layout: element vertex must be the first element");
  }
  assign_roles(h, f.path);
  for (int k = 0; k < 3; ++k) {
    if (h.role[k] < 0) {
      throw Error(f.path + ": bad PLY header: element vertex has no property " +
                  std::string(1, static_cast<char>('x' + k)));
    }
  }
  h.count = h.elements.front().count;
  h.header_lines = line_number;
  h.data_offset = static_cast<std::int64_t>(f.in.tellg());
  return h;
}

// ---------------------------------------------------------------------------------------------
// PCD header

std::optional<Scalar> pcd_scalar(char type, int size) {
  switch (type) {
    case 'F':
      if (size == 4) return Scalar::kFloat32;
      if (size == 8) return Scalar::kFloat64;
      break;
    case 'I':
      if (size == 1) return Scalar::kInt8;
      if (size == 2) return Scalar::kInt16;
      if (size == 4) return Scalar::kInt32;
      if (size == 8) return Scalar::kInt64;
      break;
    case 'U':
      if (size == 1) return Scalar::kUInt8;
      if (size == 2) return Scalar::kUInt16;
      if (size == 4) return Scalar::kUInt32;
      if (size == 8) return Scalar::kUInt64;
      break;
    default:
      break;
  }
  return std::nullopt;
}

Layout read_pcd_header(InputFile& f) {
  Layout h;
  std::string line;
  std::int64_t line_number = 0;
  std::vector<Span> fs;
  std::vector<std::string> names, types;
  std::vector<int> sizes, counts;
  std::int64_t points = -1, width = -1, height = -1;
  bool data = false;
  const auto bad = [&](const std::string& cause) {
    return Error(f.path + ":" + std::to_string(line_number) + ": bad PCD header: " + cause);
  };
  while (std::getline(f.in, line)) {
    ++line_number;
    strip_cr(line);
    split_fields(line, false, fs);
    if (fs.empty() || line[fs[0].begin] == '#') continue;
    const std::string key(field(line, fs[0]));
    const auto ints = [&](std::vector<int>& out, const char* what) {
      for (std::size_t i = 1; i < fs.size(); ++i) {
        int n = 0;
        if (!parse_number(field(line, fs[i]), n) || n < 1) {
          throw bad(std::string(what) + " " + quoted(field(line, fs[i])));
        }
        out.push_back(n);
      }
    };
    const auto count = [&](std::int64_t& out) {
      if (fs.size() != 2 || !parse_number(field(line, fs[1]), out) || out < 0) {
        throw bad(key + " must be one non-negative integer");
      }
    };
    if (key == "FIELDS") {
      for (std::size_t i = 1; i < fs.size(); ++i) names.emplace_back(field(line, fs[i]));
    } else if (key == "SIZE") {
      ints(sizes, "SIZE");
    } else if (key == "TYPE") {
      for (std::size_t i = 1; i < fs.size(); ++i) types.emplace_back(field(line, fs[i]));
    } else if (key == "COUNT") {
      ints(counts, "COUNT");
    } else if (key == "WIDTH") {
      count(width);
    } else if (key == "HEIGHT") {
      count(height);
    } else if (key == "POINTS") {
      count(points);
    } else if (key == "VIEWPOINT") {
      std::vector<double> v;
      for (std::size_t i = 1; i < fs.size(); ++i) {
        double x;
        if (!parse_number(field(line, fs[i]), x))
          throw bad("VIEWPOINT " + quoted(field(line, fs[i])));
        v.push_back(x);
      }
      if (v.size() != 7) throw bad("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
      if (v != std::vector<double>{0, 0, 0, 1, 0, 0, 0}) {
        throw Error(f.path + ":" + std::to_string(line_number) +
                    ": VIEWPOINT is not the identity 0 0 0 1 0 0 0: georient does not transform "
                    "sensor viewpoints (it would be left stale)");
      }
    } else if (key == "VERSION") {
    } else if (key == "DATA") {
      const std::string kind = fs.size() > 1 ? std::string(field(line, fs[1])) : "";
      if (kind == "ascii") {
        h.format = PointCloudFormat::kPcdAscii;
      } else if (kind == "binary") {
        h.format = PointCloudFormat::kPcdBinary;
      } else if (kind == "binary_compressed") {
        throw Error(f.path + ":" + std::to_string(line_number) +
                    ": PCD DATA binary_compressed is not supported (only ascii and binary)");
      } else {
        throw bad("unknown DATA " + quoted(kind));
      }
      data = true;
      break;
    } else {
      throw bad("unknown keyword " + quoted(key));
    }
  }
  if (!data) throw Error(f.path + ": bad PCD header: no DATA line");
  if (names.empty()) throw Error(f.path + ": bad PCD header: no FIELDS");
  if (counts.empty()) counts.assign(names.size(), 1);
  if (sizes.size() != names.size() || types.size() != names.size() ||
      counts.size() != names.size()) {
    throw Error(f.path + ": bad PCD header: " + std::to_string(names.size()) + " FIELDS but " +
                std::to_string(sizes.size()) + " SIZE, " + std::to_string(types.size()) +
                " TYPE and " + std::to_string(counts.size()) + " COUNT values");
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (counts[i] != 1) {
      throw Error(f.path + ": PCD field \"" + names[i] + "\" has COUNT " +
                  std::to_string(counts[i]) + "; only COUNT 1 is supported");
    }
    const auto t = types[i].size() == 1 ? pcd_scalar(types[i][0], sizes[i]) : std::nullopt;
    if (!t) {
      throw Error(f.path + ": PCD field \"" + names[i] + "\": TYPE " + types[i] + " SIZE " +
                  std::to_string(sizes[i]) + " is not supported (F 4/8, I or U 1/2/4/8)");
    }
    Field fd;
    fd.name = names[i];
    fd.type = *t;
    fd.offset = h.record_size;
    h.record_size += scalar_size(*t);
    h.fields.push_back(fd);
  }
  if (width < 0) throw Error(f.path + ": bad PCD header: no WIDTH");
  if (height < 0) height = 1;
  if (width > 0 && height > std::numeric_limits<std::int64_t>::max() / width) {
    throw Error(f.path + ": bad PCD header: WIDTH x HEIGHT overflows");
  }
  if (points < 0) points = width * height;
  if (width * height != points) {
    throw Error(f.path + ": bad PCD header: WIDTH " + std::to_string(width) + " x HEIGHT " +
                std::to_string(height) + " is not POINTS " + std::to_string(points));
  }
  assign_roles(h, f.path);
  for (int k = 0; k < 3; ++k) {
    if (h.role[k] < 0) {
      throw Error(f.path + ": bad PCD header: no field " +
                  std::string(1, static_cast<char>('x' + k)));
    }
  }
  h.width = width;
  h.height = height;
  h.count = points;
  h.header_lines = line_number;
  h.data_offset = static_cast<std::int64_t>(f.in.tellg());
  return h;
}

// ---------------------------------------------------------------------------------------------
// Text layout: the optional header line and the number of columns

bool is_name(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

// A header names x y z first (any case, "//X" as CloudCompare writes it), then only names.
bool is_header(const std::string& line, const std::vector<Span>& fields) {
  if (fields.size() < 3) return false;
  std::string_view first = field(line, fields[0]);
  if (first.rfind("//", 0) == 0) first.remove_prefix(2);
  if (lower(first) != "x" || lower(field(line, fields[1])) != "y" ||
      lower(field(line, fields[2])) != "z") {
    return false;
  }
  for (std::size_t i = 3; i < fields.size(); ++i) {
    if (!is_name(field(line, fields[i]))) return false;
  }
  return true;
}

Layout scan_text_layout(const std::string& path) {
  InputFile f(path);
  Layout l;
  l.format = PointCloudFormat::kText;
  std::string line;
  std::int64_t line_number = 0;
  std::vector<Span> fields;
  std::size_t columns = 3;
  while (std::getline(f.in, line)) {
    ++line_number;
    if (line_number == 1) strip_bom(line);
    if (line.find('\0') != std::string::npos) break;  // the reader reports it, with the line
    std::size_t first = 0;
    while (first < line.size() && is_space(line[first])) ++first;
    if (first == line.size() || line[first] == '#') continue;
    split_fields(line, true, fields);
    std::int64_t count = -1;
    if (l.pts_count_line == 0 && fields.size() == 1 &&
        parse_number(field(line, fields[0]), count) && count >= 0) {
      l.pts_count_line = line_number;  // Leica PTS: the first line is the number of points
      l.pts_count = count;
      continue;
    }
    if (is_header(line, fields)) {
      l.text_header_line = line_number;
      for (std::size_t i = 0; i < fields.size(); ++i) {
        std::string_view name = field(line, fields[i]);
        if (i == 0 && name.rfind("//", 0) == 0) name.remove_prefix(2);
        Field fd;
        fd.name = std::string(name);
        l.fields.push_back(fd);
      }
      assign_roles(l, path);
      return l;
    }
    columns = std::max<std::size_t>(3, fields.size());
    break;
  }
  for (std::size_t i = 0; i < columns; ++i) {
    Field fd;
    fd.name =
        i < 3 ? std::string(1, static_cast<char>('x' + i)) : "column_" + std::to_string(i + 1);
    l.fields.push_back(fd);
  }
  l.unnamed_columns = static_cast<int>(columns) - 3;
  assign_roles(l, path);
  return l;
}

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
std::string where(const Layout& l, const std::string& path, const Chunk& c, Index i) {
  const std::int64_t k = c.first_index + i;
  const std::string record =
      std::string(family(l.format) == Family::kPly ? "vertex " : "point ") + std::to_string(k);
  if (!is_binary(l.format)) {
    std::string s = path + ":" + std::to_string(c.line_numbers[static_cast<std::size_t>(i)]);
    if (family(l.format) != Family::kText) s += ": " + record;
    return s;
  }
  return path + ": " + record + " (byte offset " +
         std::to_string(l.data_offset + k * static_cast<std::int64_t>(l.record_size)) + ")";
}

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

class TextReader : public Reader {
 public:
  TextReader(InputFile& f, const Layout& l) : Reader(f, l) {
    if (l.text_header_line > 0) {
      columns_ = l.fields.size();
      columns_line_ = l.text_header_line;
    }
  }
  bool read_chunk(Chunk& c, Index max_points) override {
    c.start(l_, max_points, read_);
    bool at_end = false;
    // Comments count towards the chunk too: memory stays O(chunk) for any number of them.
    while (c.size < max_points && static_cast<Index>(c.passthrough.size()) < max_points) {
      std::string& line = c.lines[static_cast<std::size_t>(c.size)];
      if (!std::getline(f_.in, line)) {
        at_end = true;
        break;
      }
      ++line_number_;
      if (line_number_ == 1) strip_bom(line);
      non_empty_ = true;
      if (!parse_line(line, c)) {
        c.passthrough.push_back({c.size, line, line_number_ == l_.text_header_line});
      }
    }
    if (f_.in.bad()) throw Error(f_.path + ": read error");
    c.finish_points(l_);
    if (c.size == 0 && at_end) {
      for (auto& p : c.passthrough) trailing.push_back(std::move(p));
      c.passthrough.clear();
      return false;
    }
    return true;  // points, or (many) lines to copy before the next point
  }
  void finish(std::ostream*) override {
    if (l_.pts_count >= 0 && read_ != l_.pts_count) {
      throw Error(f_.path + ":" + std::to_string(l_.pts_count_line) +
                  ": the point count line says " + std::to_string(l_.pts_count) +
                  " points, the file has " + std::to_string(read_));
    }
    if (read_ > 0) return;
    if (!non_empty_) throw Error(f_.path + ": empty file, no points");
    throw Error(f_.path + ": no points (" + std::to_string(line_number_) +
                " lines: only comments, blank lines or a header)");
  }

 private:
  // Returns false for a line to copy through (blank, comment, header).
  bool parse_line(const std::string& line, Chunk& c) {
    const auto loc = [&] { return f_.path + ":" + std::to_string(line_number_) + ": "; };
    const std::size_t nul = line.find('\0');
    if (nul != std::string::npos) {
      throw Error(loc() + "NUL byte at byte " + std::to_string(nul + 1) +
                  " of the line (a binary file?): " + quoted(line));
    }
    std::size_t first = 0;
    while (first < line.size() && is_space(line[first])) ++first;
    if (first == line.size() || line[first] == '#') return false;
    if (line_number_ == l_.text_header_line || line_number_ == l_.pts_count_line) return false;
    split_fields(line, true, fields_);
    if (fields_.size() < 3) {
      throw Error(loc() + std::to_string(fields_.size()) +
                  (fields_.size() == 1 ? " column" : " columns") + ", expected at least 3 (x y z)" +
                  (line.find(';') != std::string::npos
                       ? " (';' is not a separator: use spaces or commas)"
                       : ""));
    }
    const auto number = [&](std::size_t column, double& v) {
      const char* cause = finite_number(field(line, fields_[column]), v);
      if (cause == nullptr) return;
      std::string hint;
      if (read_ == 0 && column == 0 && l_.text_header_line == 0) {
        hint = ", and the line is not a header (a header names the columns x y z first)";
      }
      throw Error(loc() + "column " + std::to_string(column + 1) + " (" +
                  quoted(field(line, fields_[column])) + "): " + cause + hint);
    };
    double v[3];
    for (int k = 0; k < 3; ++k) number(static_cast<std::size_t>(k), v[k]);
    if (columns_ == 0) {
      columns_ = fields_.size();
      columns_line_ = line_number_;
    } else if (fields_.size() != columns_) {
      throw Error(loc() + std::to_string(fields_.size()) + " columns, expected " +
                  std::to_string(columns_) +
                  (columns_line_ == l_.text_header_line ? " as named by the header on line "
                                                        : " as on line ") +
                  std::to_string(columns_line_));
    }
    c.pub.xyz.col(c.size) << v[0], v[1], v[2];
    if (l_.has_normals()) {
      for (int k = 0; k < 3; ++k) {
        number(static_cast<std::size_t>(l_.role[3 + k]), v[k]);
        c.pub.normals(k, c.size) = v[k];
      }
    }
    c.spans.insert(c.spans.end(), fields_.begin(), fields_.end());
    c.line_numbers[static_cast<std::size_t>(c.size)] = line_number_;
    ++c.size;
    ++read_;
    return true;
  }

  std::vector<Span> fields_;
  std::int64_t line_number_ = 0;
  bool non_empty_ = false;
  std::size_t columns_ = 0;
  std::int64_t columns_line_ = 0;
};

// PLY and PCD records (the vertex element of PLY).
class RecordReader : public Reader {
 public:
  RecordReader(InputFile& f, const Layout& l)
      : Reader(f, l), swap_(needs_swap(l.format)), line_number_(l.header_lines) {}

  bool read_chunk(Chunk& c, Index max_points) override {
    const Index n = static_cast<Index>(std::min<std::int64_t>(max_points, l_.count - read_));
    if (n <= 0) {
      c.start(l_, 0, read_);
      return false;
    }
    c.start(l_, n, read_);
    if (is_binary(l_.format)) {
      read_binary(c, n);
    } else {
      read_ascii(c, n);
    }
    c.size = n;
    read_ += n;
    c.finish_points(l_);
    return true;
  }

  void finish(std::ostream* out) override {
    std::int64_t offset =
        l_.data_offset + l_.count * static_cast<std::int64_t>(l_.record_size);  // binary
    for (std::size_t e = 1; e < l_.elements.size(); ++e) {
      if (is_binary(l_.format)) {
        copy_binary_element(l_.elements[e], offset, out);
      } else {
        copy_ascii_element(l_.elements[e], out);
      }
    }
    const std::string declared =
        family(l_.format) == Family::kPly
            ? "the header declares " + std::to_string(l_.count) + " vertices" +
                  (l_.elements.size() > 1 ? " and the elements after them" : "")
            : "the header declares POINTS " + std::to_string(l_.count);
    if (is_binary(l_.format)) {
      if (f_.in.peek() != std::char_traits<char>::eof()) {
        throw Error(f_.path + ": data after the last declared record, at byte offset " +
                    std::to_string(offset) + " (" + declared + "; does it under-count them?)");
      }
    } else {
      std::string line;
      while (std::getline(f_.in, line)) {
        ++line_number_;
        if (!is_blank_line(line)) {
          throw Error(f_.path + ":" + std::to_string(line_number_) +
                      ": data after the last declared record (" + declared +
                      "; does it under-count them?)");
        }
      }
    }
    if (f_.in.bad()) throw Error(f_.path + ": read error");
  }

 private:
  // A point's x, y, z and normals: finite, or (PCD) all three coordinates NaN = "no return".
  void check_point(Chunk& c, Index i) {
    const auto bad = [&](int role, double value) {
      throw Error(where(l_, f_.path, c, i) + ": " +
                  (family(l_.format) == Family::kPly ? "property \"" : "field \"") +
                  l_.fields[static_cast<std::size_t>(l_.role[role])].name + "\" is " +
                  number_text(value) + ", not a finite number");
    };
    const auto x = c.pub.xyz.col(i);
    if (!x.allFinite()) {
      if (family(l_.format) == Family::kPcd && x.array().isNaN().all()) {
        c.no_return[static_cast<std::size_t>(i)] = 1;
        ++c.no_return_count;
        return;
      }
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(x(k))) bad(k, x(k));
      }
    }
    if (l_.has_normals()) {
      const auto nrm = c.pub.normals.col(i);
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(nrm(k))) bad(3 + k, nrm(k));
      }
    }
  }

  void read_binary(Chunk& c, Index n) {
    const std::size_t rs = l_.record_size;
    c.raw.resize(static_cast<std::size_t>(n) * rs);
    f_.in.read(c.raw.data(), static_cast<std::streamsize>(c.raw.size()));
    const auto got = static_cast<std::size_t>(f_.in.gcount());
    if (got != c.raw.size()) {
      const std::int64_t record = read_ + static_cast<std::int64_t>(got / rs);
      throw Error(f_.path +
                  ": truncated: " + (family(l_.format) == Family::kPly ? "vertex " : "point ") +
                  std::to_string(record) + " of " + std::to_string(l_.count) + " (byte offset " +
                  std::to_string(l_.data_offset + static_cast<std::int64_t>(record) *
                                                      static_cast<std::int64_t>(rs)) +
                  ", file ends at " +
                  std::to_string(l_.data_offset + read_ * static_cast<std::int64_t>(rs) +
                                 static_cast<std::int64_t>(got)) +
                  ")");
    }
    const int roles = l_.has_normals() ? 6 : 3;
    const Field* f[6] = {};
    Scalar common = Scalar::kFloat32;  // the one type of all role fields, if they share one
    for (int r = 0; r < roles; ++r) {
      f[r] = &l_.fields[static_cast<std::size_t>(l_.role[r])];
      if (r == 0) common = f[r]->type;
      if (f[r]->type != common || (common != Scalar::kFloat32 && common != Scalar::kFloat64)) {
        common = Scalar::kInt8;  // mixed or integer: the general decoder
      }
    }
    if (!swap_ && common == Scalar::kFloat32) {
      decode_roles<float>(c, n, f, roles);
    } else if (!swap_ && common == Scalar::kFloat64) {
      decode_roles<double>(c, n, f, roles);
    } else {
      for (Index i = 0; i < n; ++i) {
        const char* record = c.raw.data() + static_cast<std::size_t>(i) * rs;
        for (int k = 0; k < 3; ++k) {
          c.pub.xyz(k, i) = decode_scalar(record + f[k]->offset, f[k]->type, swap_);
        }
        for (int k = 3; k < roles; ++k) {
          c.pub.normals(k - 3, i) = decode_scalar(record + f[k]->offset, f[k]->type, swap_);
        }
      }
    }
    for (Index i = 0; i < n; ++i) {
      if (!c.pub.xyz.col(i).allFinite() || (roles == 6 && !c.pub.normals.col(i).allFinite())) {
        check_point(c, i);
      }
    }
  }

  // The common case (every role field float, or every one double, in host byte order) without
  // the per-value type switch.
  template <typename T>
  void decode_roles(Chunk& c, Index n, const Field* const* f, int roles) {
    const std::size_t rs = l_.record_size;
    std::size_t offset[6] = {};
    for (int r = 0; r < roles; ++r) offset[r] = f[r]->offset;
    double* xyz = c.pub.xyz.data();
    double* normals = c.pub.normals.data();
    for (Index i = 0; i < n; ++i) {
      const char* record = c.raw.data() + static_cast<std::size_t>(i) * rs;
      T v[6];
      for (int r = 0; r < roles; ++r) std::memcpy(&v[r], record + offset[r], sizeof(T));
      for (int k = 0; k < 3; ++k) xyz[3 * i + k] = v[k];
      if (roles == 6) {
        for (int k = 0; k < 3; ++k) normals[3 * i + k] = v[3 + k];
      }
    }
  }

  void read_ascii(Chunk& c, Index n) {
    const std::size_t nf = l_.fields.size();
    const bool ply = family(l_.format) == Family::kPly;
    for (Index i = 0; i < n; ++i) {
      std::string& line = c.lines[static_cast<std::size_t>(i)];
      if (!std::getline(f_.in, line)) {
        throw Error(f_.path + ": truncated: " + (ply ? "vertex " : "point ") +
                    std::to_string(read_ + i) + " of " + std::to_string(l_.count) +
                    " (end of file after line " + std::to_string(line_number_) + ")");
      }
      ++line_number_;
      c.line_numbers[static_cast<std::size_t>(i)] = line_number_;
      split_fields(line, false, fields_);
      const auto loc = [&] { return f_.path + ":" + std::to_string(line_number_) + ": "; };
      if (line.find('\0') != std::string::npos) {
        throw Error(loc() + "NUL byte in the line: " + quoted(line));
      }
      if (fields_.size() != nf) {
        throw Error(loc() + (ply ? "vertex " : "point ") + std::to_string(read_ + i) + ": " +
                    std::to_string(fields_.size()) + " values, expected " + std::to_string(nf));
      }
      const int roles = l_.has_normals() ? 6 : 3;
      for (int r = 0; r < roles; ++r) {
        const std::size_t col = static_cast<std::size_t>(l_.role[r]);
        const std::string_view token = field(line, fields_[col]);
        double v;
        if (!parse_number(token, v)) {
          const char* cause = finite_number(token, v);
          throw Error(loc() + "column " + std::to_string(col + 1) + " (" + quoted(token) +
                      "): " + (cause != nullptr ? cause : "not a number"));
        }
        if (r < 3) {
          c.pub.xyz(r, i) = v;
        } else {
          c.pub.normals(r - 3, i) = v;
        }
      }
      if (!c.pub.xyz.col(i).allFinite() || (roles == 6 && !c.pub.normals.col(i).allFinite())) {
        check_point(c, i);
      }
      c.spans.insert(c.spans.end(), fields_.begin(), fields_.end());
    }
  }

  // Reads `n` bytes of an element record (appended to `block`); `offset` counts them.
  void take(std::string& block, std::size_t n, std::int64_t& offset, const PlyElement& e,
            std::int64_t record) {
    const std::size_t at = block.size();
    block.resize(at + n);
    f_.in.read(&block[at], static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(f_.in.gcount()) != n) {
      throw Error(f_.path + ": truncated: element " + e.name + " " + std::to_string(record) +
                  " of " + std::to_string(e.count) + " (file ends at byte offset " +
                  std::to_string(offset + static_cast<std::int64_t>(f_.in.gcount())) + ")");
    }
    offset += static_cast<std::int64_t>(n);
  }

  void copy_binary_element(const PlyElement& e, std::int64_t& offset, std::ostream* out) {
    std::string block;
    const auto flush = [&] {
      if (out != nullptr) out->write(block.data(), static_cast<std::streamsize>(block.size()));
      block.clear();
    };
    for (std::int64_t r = 0; r < e.count; ++r) {
      for (const PlyProperty& p : e.properties) {
        if (!p.is_list) {
          take(block, scalar_size(p.type), offset, e, r);
          continue;
        }
        const std::size_t cs = scalar_size(p.count_type);
        take(block, cs, offset, e, r);
        const double items = decode_scalar(block.data() + block.size() - cs, p.count_type, swap_);
        if (items < 0) {
          throw Error(f_.path + ": element " + e.name + " " + std::to_string(r) +
                      ": negative list length at byte offset " +
                      std::to_string(offset - static_cast<std::int64_t>(cs)));
        }
        // In pieces: a (corrupt) count of 4e9 items must not allocate 16 GB.
        auto bytes = static_cast<std::uint64_t>(items) * scalar_size(p.type);
        while (bytes > 0) {
          const auto piece = static_cast<std::size_t>(std::min<std::uint64_t>(bytes, 1u << 20));
          take(block, piece, offset, e, r);
          bytes -= piece;
          if (block.size() >= (1u << 20)) flush();
        }
      }
      if (block.size() >= (1u << 20)) flush();
    }
    flush();
  }

  void copy_ascii_element(const PlyElement& e, std::ostream* out) {
    std::string line;
    for (std::int64_t r = 0; r < e.count; ++r) {
      if (!std::getline(f_.in, line)) {
        throw Error(f_.path + ": truncated: element " + e.name + " " + std::to_string(r) + " of " +
                    std::to_string(e.count) + " (end of file after line " +
                    std::to_string(line_number_) + ")");
      }
      ++line_number_;
      split_fields(line, false, fields_);
      std::size_t expected = 0;
      for (const PlyProperty& p : e.properties) {
        if (!p.is_list) {
          ++expected;
          continue;
        }
        std::int64_t items = -1;
        if (expected >= fields_.size() || !parse_number(field(line, fields_[expected]), items) ||
            items < 0) {
          throw Error(f_.path + ":" + std::to_string(line_number_) + ": element " + e.name + " " +
                      std::to_string(r) + ": list length of \"" + p.name + "\" is not a count");
        }
        expected += 1 + static_cast<std::size_t>(items);
      }
      if (fields_.size() != expected) {
        throw Error(f_.path + ":" + std::to_string(line_number_) + ": element " + e.name + " " +
                    std::to_string(r) + ": " + std::to_string(fields_.size()) +
                    " values, expected " + std::to_string(expected));
      }
      if (out != nullptr) {
        out->write(line.data(), static_cast<std::streamsize>(line.size()));
        out->put('\n');
      }
    }
  }

  bool swap_;
  std::int64_t line_number_;
  std::vector<Span> fields_;
};

// ---------------------------------------------------------------------------------------------
// Writer

class Writer {
 public:
  Writer(const std::string& input_path, const Layout& in, PointCloudFormat out_format,
         std::ostream& out)
      : path_(input_path),
        in_(in),
        out_format_(out_format),
        out_(out),
        in_family_(family(in.format)),
        out_family_(family(out_format)),
        in_swap_(needs_swap(in.format)),
        out_swap_(needs_swap(out_format)),
        sep_(out_format == PointCloudFormat::kCsv ? ',' : ' ') {
    const std::size_t nf = in.fields.size();
    // Text gets x y z first; PLY and PCD keep the input's field order.
    if (out_family_ == Family::kText && in_family_ != Family::kText) {
      for (int k = 0; k < 3; ++k) order_.push_back(static_cast<std::size_t>(in.role[k]));
      for (std::size_t j = 0; j < nf; ++j) {
        if (in.fields[j].role < 0 || in.fields[j].role >= 3) order_.push_back(j);
      }
    } else {
      for (std::size_t j = 0; j < nf; ++j) order_.push_back(j);
    }
    for (std::size_t j = 0; j < nf; ++j) {
      const Field& f = in.fields[j];
      Scalar t = in_family_ == Family::kText ? Scalar::kFloat64 : f.type;
      if (f.role >= 0 && f.role < 3) t = Scalar::kFloat64;  // see the file comment
      out_type_.push_back(t);
      if (out_family_ == Family::kPly && ply_scalar_name(t) == nullptr) {
        throw Error(path_ + ": field \"" + f.name +
                    "\" has a 64-bit integer type, which PLY cannot hold");
      }
      if (f.role >= 0) role_fields_.push_back(j);
    }
    splice_ = !is_binary(in.format) && !is_binary(out_format) && in_family_ == out_family_;
  }

  void write_header(std::int64_t num_points) {
    std::string s;
    const auto& fields = in_.fields;
    if (out_family_ == Family::kText) {
      if (in_family_ != Family::kText) {  // name the columns
        for (std::size_t j = 0; j < order_.size(); ++j) {
          if (j > 0) s += sep_;
          s += fields[order_[j]].name;
        }
        s += '\n';
      }
    } else if (out_family_ == Family::kPly) {
      s += "ply\nformat ";
      s += out_format_ == PointCloudFormat::kPlyAscii                ? "ascii"
           : out_format_ == PointCloudFormat::kPlyBinaryLittleEndian ? "binary_little_endian"
                                                                     : "binary_big_endian";
      s += " 1.0\n";
      if (in_family_ == Family::kPly) {
        for (std::size_t i = 0; i < in_.ply_lines.size(); ++i) {
          const auto it =
              std::find(in_.ply_field_line.begin(), in_.ply_field_line.end(), static_cast<int>(i));
          const std::size_t j = static_cast<std::size_t>(it - in_.ply_field_line.begin());
          if (it != in_.ply_field_line.end() && fields[j].role >= 0 && fields[j].role < 3) {
            s += "property double " + fields[j].name + "\n";
          } else {
            s += in_.ply_lines[i] + "\n";
          }
        }
      } else {
        s += "comment written by georient\nelement vertex " + std::to_string(num_points) + "\n";
        for (const std::size_t j : order_) {
          s += std::string("property ") + ply_scalar_name(out_type_[j]) + " " + fields[j].name +
               "\n";
        }
      }
      s += "end_header\n";
    } else {
      const bool pcd_in = in_family_ == Family::kPcd;
      s += "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
      for (const std::size_t j : order_) s += " " + fields[j].name;
      s += "\nSIZE";
      for (const std::size_t j : order_) s += " " + std::to_string(scalar_size(out_type_[j]));
      s += "\nTYPE";
      for (const std::size_t j : order_) s += std::string(" ") + pcd_type_letter(out_type_[j]);
      s += "\nCOUNT";
      for (std::size_t j = 0; j < order_.size(); ++j) s += " 1";
      s += "\nWIDTH " + std::to_string(pcd_in ? in_.width : num_points) + "\nHEIGHT " +
           std::to_string(pcd_in ? in_.height : 1) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
           std::to_string(num_points) + "\nDATA " +
           (out_format_ == PointCloudFormat::kPcdAscii ? "ascii" : "binary") + "\n";
    }
    write(s);
  }

  void write_chunk(const Chunk& c) {
    buffer_.clear();
    std::size_t pass = 0;
    for (Index i = 0; i < c.size; ++i) {
      for (; pass < c.passthrough.size() && c.passthrough[pass].before == i; ++pass) {
        write_pass(c.passthrough[pass]);
      }
      write_point(c, i);
    }
    for (; pass < c.passthrough.size(); ++pass) write_pass(c.passthrough[pass]);
    write(buffer_);
  }

  void write_trailing(const std::vector<Pass>& lines) {
    buffer_.clear();
    for (const auto& p : lines) write_pass(p);
    write(buffer_);
  }

 private:
  void write(const std::string& s) { out_.write(s.data(), static_cast<std::streamsize>(s.size())); }

  // Comments, blank lines and the header of a text input: text output only.
  void write_pass(const Pass& p) {
    if (out_family_ != Family::kText) return;
    if (p.header && sep_ == ',' && p.line.find(',') == std::string::npos) {
      split_fields(p.line, false, scratch_fields_);
      for (std::size_t j = 0; j < scratch_fields_.size(); ++j) {
        if (j > 0) buffer_ += ',';
        buffer_ += field(p.line, scratch_fields_[j]);
      }
      buffer_ += '\n';
      return;
    }
    buffer_ += p.line;
    buffer_ += '\n';
  }

  void append_role(const Chunk& c, Index i, std::size_t j) {
    const int r = in_.fields[j].role;
    if (r < 3) return append_number(buffer_, c.pub.xyz(r, i));
    const double v = c.pub.normals(r - 3, i);
    if (out_type_[j] == Scalar::kFloat32) return append_number(buffer_, static_cast<float>(v));
    append_number(buffer_, v);
  }

  [[noreturn]] void bad_value(const Chunk& c, Index i, std::size_t j, std::string_view token) {
    const Field& f = in_.fields[j];
    if (in_family_ == Family::kText) {
      throw Error(where(in_, path_, c, i) + ": column " + std::to_string(j + 1) + " (" +
                  quoted(token) + "): not a number (" + family_name(out_family_) +
                  " output stores the column \"" + f.name + "\" as a double)");
    }
    throw Error(where(in_, path_, c, i) + ": " +
                (in_family_ == Family::kPly ? "property \"" : "field \"") + f.name + "\" (" +
                quoted(token) + "): not a value of its type");
  }

  void write_point(const Chunk& c, Index i) {
    const auto ui = static_cast<std::size_t>(i);
    const bool no_return = c.no_return_count > 0 && c.no_return[ui] != 0;
    if (no_return && out_family_ != Family::kPcd) {
      throw Error(where(in_, path_, c, i) +
                  ": a NaN \"no return\" point (PCL's marker for a missing measurement): only "
                  "PCD output can keep it, not " +
                  point_cloud_format_name(out_format_));
    }
    const std::size_t nf = in_.fields.size();
    if (splice_) {
      const std::string& line = c.lines[ui];
      const Span* spans = &c.spans[nf * ui];
      if (no_return) {
        buffer_ += line;
      } else if (sep_ == ',' && line.find(',') == std::string::npos) {
        for (std::size_t j = 0; j < nf; ++j) {  // whitespace-separated text -> csv
          if (j > 0) buffer_ += ',';
          if (in_.fields[j].role >= 0) {
            append_role(c, i, j);
          } else {
            buffer_ += field(line, spans[j]);
          }
        }
        if (!line.empty() && line.back() == '\r') buffer_ += '\r';
      } else {  // replace the coordinate and normal fields, copy every other byte
        std::size_t pos = 0;
        for (const std::size_t j : role_fields_) {
          buffer_.append(line, pos, spans[j].begin - pos);
          append_role(c, i, j);
          pos = spans[j].end;
        }
        buffer_.append(line, pos, std::string::npos);
      }
      buffer_ += '\n';
      return;
    }
    const char* record = is_binary(in_.format) ? c.raw.data() + ui * in_.record_size : nullptr;
    if (!is_binary(out_format_)) {
      for (std::size_t k = 0; k < order_.size(); ++k) {
        const std::size_t j = order_[k];
        if (k > 0) buffer_ += sep_;
        const int role = in_.fields[j].role;
        if (role >= 0 && !(no_return && role >= 3)) {
          append_role(c, i, j);
        } else if (record != nullptr) {
          append_scalar_text(record + in_.fields[j].offset, in_.fields[j].type, in_swap_, buffer_);
        } else {
          const std::string_view token = field(c.lines[ui], c.spans[nf * ui + j]);
          scratch_.clear();
          if (out_family_ != Family::kText && !store_token(token, out_type_[j], false, scratch_)) {
            bad_value(c, i, j, token);
          }
          buffer_ += token;
        }
      }
      buffer_ += '\n';
      return;
    }
    for (const std::size_t j : order_) {
      const Field& f = in_.fields[j];
      if (f.role >= 0 && f.role < 3) {
        store(c.pub.xyz(f.role, i), out_swap_, buffer_);
      } else if (f.role >= 3 && !no_return) {
        const double v = c.pub.normals(f.role - 3, i);
        if (out_type_[j] == Scalar::kFloat32) {
          store(static_cast<float>(v), out_swap_, buffer_);
        } else {
          store(v, out_swap_, buffer_);
        }
      } else if (record != nullptr) {
        const std::size_t size = scalar_size(f.type);
        const char* src = record + f.offset;
        if (in_swap_ == out_swap_ || size == 1) {
          buffer_.append(src, size);  // same byte order: byte for byte
        } else {
          char bytes[8];
          std::memcpy(bytes, src, size);
          std::reverse(bytes, bytes + size);
          buffer_.append(bytes, size);
        }
      } else {
        const std::string_view token = field(c.lines[ui], c.spans[nf * ui + j]);
        if (!store_token(token, out_type_[j], out_swap_, buffer_)) bad_value(c, i, j, token);
      }
    }
  }

  std::string path_;
  const Layout& in_;
  PointCloudFormat out_format_;
  std::ostream& out_;
  Family in_family_, out_family_;
  bool in_swap_, out_swap_;
  char sep_;
  bool splice_ = false;
  std::vector<std::size_t> order_;        // output field order (input field indices)
  std::vector<Scalar> out_type_;          // per input field: its type in the output
  std::vector<std::size_t> role_fields_;  // fields with a role, in line order
  std::string buffer_, scratch_;
  std::vector<Span> scratch_fields_;
};

// ---------------------------------------------------------------------------------------------
// Opening and mapping

Layout read_layout(InputFile& f, PointCloudFormat requested) {
  char head[8] = {};
  f.in.read(head, sizeof head);
  const FileMagic magic = magic_of(std::string_view(head, static_cast<std::size_t>(f.in.gcount())));
  f.in.clear();
  f.in.seekg(0);
  if (magic == FileMagic::kLas) refuse_las(f.path);
  const Family fam = magic == FileMagic::kPly   ? Family::kPly
                     : magic == FileMagic::kPcd ? Family::kPcd
                                                : Family::kText;
  if (requested != PointCloudFormat::kAuto && family(requested) != fam) {
    throw Error(
        f.path + ": the file is " + family_name(fam) +
        (fam == Family::kText ? " (it has no PLY or PCD magic bytes)" : " (by its first bytes)") +
        ", not " + point_cloud_format_name(requested) + " as asked for");
  }
  Layout l = fam == Family::kPly   ? read_ply_header(f)
             : fam == Family::kPcd ? read_pcd_header(f)
                                   : scan_text_layout(f.path);
  if (requested != PointCloudFormat::kAuto && fam != Family::kText && l.format != requested) {
    throw Error(f.path + ": the file is " + point_cloud_format_name(l.format) + ", not the " +
                point_cloud_format_name(requested) + " asked for");
  }
  return l;
}

std::unique_ptr<Reader> make_reader(InputFile& f, const Layout& l) {
  if (family(l.format) == Family::kText) return std::make_unique<TextReader>(f, l);
  return std::make_unique<RecordReader>(f, l);
}

std::string vector_text(const Eigen::Vector3d& v) {
  return "(" + number_text(v(0)) + ", " + number_text(v(1)) + ", " + number_text(v(2)) + ")";
}

// Hands the chunk's points (no-return points left out) to the map and checks what comes back.
void map_chunk(Chunk& c, const PointCloudMap& map, const Layout& l, const std::string& path) {
  const bool normals = l.has_normals();
  PointCloudChunk compact;
  std::vector<Index> columns;  // compact column -> chunk column
  PointCloudChunk* target = &c.pub;
  if (c.no_return_count > 0) {
    if (c.no_return_count == c.size) return;
    for (Index i = 0; i < c.size; ++i) {
      if (c.no_return[static_cast<std::size_t>(i)] == 0) columns.push_back(i);
    }
    const auto m = static_cast<Index>(columns.size());
    compact.xyz.resize(3, m);
    compact.normals.resize(3, normals ? m : 0);
    for (Index j = 0; j < m; ++j) {
      compact.xyz.col(j) = c.pub.xyz.col(columns[static_cast<std::size_t>(j)]);
      if (normals) compact.normals.col(j) = c.pub.normals.col(columns[static_cast<std::size_t>(j)]);
    }
    target = &compact;
  }
  const auto column = [&](Index j) {
    return columns.empty() ? j : columns[static_cast<std::size_t>(j)];
  };
  const Index m = target->xyz.cols();
  try {
    map(*target);
  } catch (const PointMapError& e) {
    if (e.column < 0 || e.column >= m) throw Error(path + ": " + e.what());
    throw Error(where(l, path, c, column(e.column)) + ": " + e.what());
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  if (target->xyz.cols() != m || target->normals.cols() != (normals ? m : 0)) {
    throw Error("transform_point_cloud: the map changed the number of points from " +
                std::to_string(m) + " to " + std::to_string(target->xyz.cols()));
  }
  for (Index j = 0; j < m; ++j) {
    if (!target->xyz.col(j).allFinite()) {
      throw Error(where(l, path, c, column(j)) +
                  ": the transform maps the point outside the range of a double, to " +
                  vector_text(target->xyz.col(j)));
    }
    if (normals && !target->normals.col(j).allFinite()) {
      throw Error(where(l, path, c, column(j)) + ": the transform maps the normal to " +
                  vector_text(target->normals.col(j)));
    }
  }
  if (target != &c.pub) {
    for (Index j = 0; j < m; ++j) {
      c.pub.xyz.col(column(j)) = compact.xyz.col(j);
      if (normals) c.pub.normals.col(column(j)) = compact.normals.col(j);
    }
  }
}

}  // namespace

const char* point_cloud_format_name(PointCloudFormat format) {
  switch (format) {
    case PointCloudFormat::kAuto:
      return "auto";
    case PointCloudFormat::kText:
      return "text";
    case PointCloudFormat::kCsv:
      return "csv";
    case PointCloudFormat::kPlyAscii:
      return "ply_ascii";
    case PointCloudFormat::kPlyBinaryLittleEndian:
      return "ply_binary_little_endian";
    case PointCloudFormat::kPlyBinaryBigEndian:
      return "ply_binary_big_endian";
    case PointCloudFormat::kPcdAscii:
      return "pcd_ascii";
    case PointCloudFormat::kPcdBinary:
      return "pcd_binary";
  }
  return "unknown";
}

std::optional<PointCloudFormat> point_cloud_format_from_name(std::string_view name) {
  for (const PointCloudFormat f :
       {PointCloudFormat::kText, PointCloudFormat::kCsv, PointCloudFormat::kPlyAscii,
        PointCloudFormat::kPlyBinaryLittleEndian, PointCloudFormat::kPlyBinaryBigEndian,
        PointCloudFormat::kPcdAscii, PointCloudFormat::kPcdBinary}) {
    if (name == point_cloud_format_name(f)) return f;
  }
  return std::nullopt;
}

FileMagic sniff_file_magic(const std::string& path) {
  InputFile f(path);
  char head[8] = {};
  f.in.read(head, sizeof head);
  return magic_of(std::string_view(head, static_cast<std::size_t>(f.in.gcount())));
}

PointCloudFormat detect_point_cloud_format(const std::string& path) {
  InputFile f(path);
  return read_layout(f, PointCloudFormat::kAuto).format;
}

void apply_affine(const Eigen::Matrix3d& a, const Eigen::Vector3d& t, PointCloudChunk& chunk) {
  chunk.xyz = (a * chunk.xyz).colwise() + t;
  if (chunk.normals.cols() == 0) return;
  const Eigen::Matrix3d normal_map = a.inverse().transpose();
  for (Index j = 0; j < chunk.normals.cols(); ++j) {
    const Eigen::Vector3d n = chunk.normals.col(j);
    const Eigen::Vector3d v = normal_map * n;
    const double norm = v.norm();
    // The input's length is kept (unit normals stay unit); zero stays zero.
    chunk.normals.col(j) = norm > 0.0 ? Eigen::Vector3d(v * (n.norm() / norm)) : v;
  }
}

PointCloudResult transform_point_cloud(const std::string& input_path,
                                       const std::string& output_path, const PointCloudMap& map,
                                       const PointCloudOptions& options) {
  if (options.chunk_size < 1) throw Error("transform_point_cloud: chunk_size must be >= 1");
  // The same file under two spellings (d/in.ply, d/./in.ply, a link) must be caught too: the
  // rename would replace the input while it is being read. Compare device and inode.
  struct stat in_stat {
  }, out_stat{};
  const bool same_inode = ::stat(input_path.c_str(), &in_stat) == 0 &&
                          ::stat(output_path.c_str(), &out_stat) == 0 &&
                          in_stat.st_dev == out_stat.st_dev && in_stat.st_ino == out_stat.st_ino;
  if (input_path == output_path || same_inode) {
    throw Error("transform_point_cloud: input and output are the same file: " + input_path);
  }
  InputFile f(input_path);
  const Layout layout = read_layout(f, options.input_format);
  const PointCloudFormat out_format =
      options.output_format == PointCloudFormat::kAuto ? layout.format : options.output_format;
  const PlyElement* trailing = layout.trailing_element();
  if (trailing != nullptr && out_format != layout.format) {
    throw Error(input_path + ": element \"" + trailing->name +
                "\" can be copied only to the same PLY format (" +
                point_cloud_format_name(layout.format) + "), not converted to " +
                point_cloud_format_name(out_format));
  }
  std::int64_t num_points = layout.count;
  if (family(layout.format) == Family::kText && family(out_format) != Family::kText) {
    // A PLY or PCD header states the point count up front: count in a first pass (constant
    // memory), which also checks every line before anything is written.
    InputFile counting(input_path);
    TextReader count_reader(counting, layout);
    Chunk c;
    num_points = 0;
    while (count_reader.read_chunk(c, options.chunk_size)) num_points += c.size;
    count_reader.finish(nullptr);
  }
  std::unique_ptr<Reader> reader = make_reader(f, layout);

  AtomicOutputFile out(output_path);
  Writer writer(input_path, layout, out_format, out.stream());
  writer.write_header(num_points);
  Chunk chunk;
  PointCloudResult result;
  result.input_format = layout.format;
  result.output_format = out_format;
  result.normals = layout.normal_names();
  result.unnamed_columns = layout.unnamed_columns;
  while (reader->read_chunk(chunk, options.chunk_size)) {
    map_chunk(chunk, map, layout, input_path);
    writer.write_chunk(chunk);
    result.points += chunk.size;
    result.no_return += chunk.no_return_count;
    // A failed write (disk full, file size limit) is reported now, by commit(), with its cause:
    // reading on would only find the unread rest of the input and blame the input for it.
    if (!out.stream()) out.commit();
  }
  reader->finish(trailing != nullptr ? &out.stream() : nullptr);
  writer.write_trailing(reader->trailing);
  out.commit();
  return result;
}

Eigen::Matrix3Xd read_point_cloud_xyz(const std::string& path, PointCloudFormat format) {
  InputFile f(path);
  const Layout layout = read_layout(f, format);
  std::unique_ptr<Reader> reader = make_reader(f, layout);
  std::vector<double> xyz;
  Chunk chunk;
  while (reader->read_chunk(chunk, 65536)) {
    for (Index i = 0; i < chunk.size; ++i) {
      if (chunk.no_return_count > 0 && chunk.no_return[static_cast<std::size_t>(i)] != 0) continue;
      xyz.insert(xyz.end(), chunk.pub.xyz.col(i).data(), chunk.pub.xyz.col(i).data() + 3);
    }
  }
  reader->finish(nullptr);
  return Eigen::Map<const Eigen::Matrix3Xd>(xyz.data(), 3, static_cast<Index>(xyz.size() / 3));
}

}  // namespace georient
