#include "georient/point_cloud.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "georient/atomic_file.hpp"
#include "georient/error.hpp"

namespace georient {
namespace {

using Index = Eigen::Index;

// ---------------------------------------------------------------------------------------------
// Numbers

// Locale-independent, exact (correctly rounded) parse of a whole token; accepts a leading '+'.
template <typename T>
bool parse_number(std::string_view token, T& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  return result.ec == std::errc() && result.ptr == token.data() + token.size();
}

// Shortest decimal that round-trips (to_chars without precision).
template <typename T>
void append_number(std::string& out, T value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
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

// ---------------------------------------------------------------------------------------------
// PLY scalar types

enum class Scalar { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

std::optional<Scalar> scalar_from_name(const std::string& s) {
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
    case Scalar::kFloat64:
      return 8;
  }
  return 0;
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

// Every PLY scalar is exactly representable as a double.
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
    case Scalar::kFloat32:
      return load<float>(p, swap);
    case Scalar::kFloat64:
      return load<double>(p, swap);
  }
  return 0.0;
}

// Binary scalar -> PLY ascii token (integers as integers, float in float's shortest form).
void append_scalar_text(const char* p, Scalar t, bool swap, std::string& out) {
  if (t == Scalar::kFloat32) {
    append_number(out, load<float>(p, swap));
  } else if (t == Scalar::kFloat64) {
    append_number(out, load<double>(p, swap));
  } else {
    append_number(out, static_cast<long long>(decode_scalar(p, t, swap)));
  }
}

template <typename T>
bool store_integer_token(std::string_view token, bool swap, std::string& out) {
  double v;
  if (!parse_number(token, v) || v != std::floor(v) ||
      v < static_cast<double>(std::numeric_limits<T>::min()) ||
      v > static_cast<double>(std::numeric_limits<T>::max())) {
    return false;
  }
  store(static_cast<T>(v), swap, out);
  return true;
}

// PLY ascii token -> binary scalar; false when the token is not a value of that type.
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
// Files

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

bool is_ply(PointCloudFormat f) {
  return f == PointCloudFormat::kPlyAscii || f == PointCloudFormat::kPlyBinaryLittleEndian ||
         f == PointCloudFormat::kPlyBinaryBigEndian;
}

bool is_binary(PointCloudFormat f) {
  return f == PointCloudFormat::kPlyBinaryLittleEndian ||
         f == PointCloudFormat::kPlyBinaryBigEndian;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void strip_cr(std::string& line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
}

// ---------------------------------------------------------------------------------------------
// PLY header

struct PlyProperty {
  std::string name;
  Scalar type = Scalar::kFloat32;
  bool is_list = false;
  std::size_t offset = 0;  // byte offset in a binary vertex record
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PointCloudFormat format = PointCloudFormat::kPlyAscii;
  std::vector<std::string> lines;  // every header line between "format" and "end_header"
  std::vector<PlyElement> elements;
  std::array<int, 3> xyz{{-1, -1, -1}};       // vertex property indices of x, y, z
  std::array<int, 3> xyz_line{{-1, -1, -1}};  // their indices in `lines`
  std::size_t record_size = 0;
  std::int64_t data_offset = 0;
  bool has_trailing_data() const {
    for (std::size_t i = 1; i < elements.size(); ++i) {
      if (elements[i].count > 0) return true;
    }
    return false;
  }
  const PlyElement& vertex() const { return elements.front(); }
};

PlyHeader read_ply_header(InputFile& f) {
  PlyHeader h;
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
      h.lines.push_back(line);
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
        throw bad("unknown format \"" + std::string(kind) + "\"");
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
      h.lines.push_back(line);
      continue;
    }
    if (keyword == "property") {
      if (h.elements.empty()) throw bad("property before any element");
      PlyElement& e = h.elements.back();
      PlyProperty p;
      if (fields.size() >= 2 && field(line, fields[1]) == "list") {
        if (fields.size() != 5) throw bad("expected \"property list <count type> <type> <name>\"");
        p.is_list = true;
        p.name = std::string(field(line, fields[4]));
      } else {
        if (fields.size() != 3) throw bad("expected \"property <type> <name>\"");
        p.name = std::string(field(line, fields[2]));
        const std::string type(field(line, fields[1]));
        const auto t = scalar_from_name(type);
        if (!t) {
          throw Error(f.path + ": property \"" + p.name + "\" has unsupported type \"" + type +
                      "\" (header line " + std::to_string(line_number) + ")");
        }
        p.type = *t;
      }
      if (e.name == "vertex" && h.elements.size() == 1) {
        if (p.is_list) {
          throw Error(f.path + ": list property \"" + p.name +
                      "\" in element vertex is not supported");
        }
        p.offset = h.record_size;
        h.record_size += scalar_size(p.type);
        const int index = static_cast<int>(e.properties.size());
        for (int k = 0; k < 3; ++k) {
          if (p.name == std::string(1, static_cast<char>('x' + k))) {
            if (h.xyz[k] >= 0) throw bad("duplicate property \"" + p.name + "\"");
            h.xyz[k] = index;
            h.xyz_line[k] = static_cast<int>(h.lines.size());
          }
        }
      }
      e.properties.push_back(p);
      h.lines.push_back(line);
      continue;
    }
    throw bad("unknown keyword \"" + keyword + "\"");
  }
  if (!have_end) throw Error(f.path + ": bad PLY header: no end_header line");
  if (!have_format) throw Error(f.path + ": bad PLY header: no format line");
  if (h.elements.empty() || h.elements.front().name != "vertex") {
    throw Error(f.path + ": unsupported PLY layout: element vertex must be the first element");
  }
  for (int k = 0; k < 3; ++k) {
    if (h.xyz[k] < 0) {
      throw Error(f.path + ": bad PLY header: element vertex has no property " +
                  std::string(1, static_cast<char>('x' + k)));
    }
  }
  h.data_offset = static_cast<std::int64_t>(f.in.tellg());
  return h;
}

// ---------------------------------------------------------------------------------------------
// Chunks and readers

struct Chunk {
  Eigen::Matrix3Xd xyz;
  Index size = 0;
  std::vector<std::string> lines;          // text, PLY ascii: the record lines
  std::vector<std::int64_t> line_numbers;  // text, PLY ascii
  std::vector<Span> spans;                 // text: 3 per point; PLY ascii: one per property
  std::vector<std::pair<Index, std::string>> passthrough;  // text: copy before point k
  std::string raw;                                         // PLY binary: size * record_size bytes
  std::int64_t first_index = 0;                            // index of the first point in the file
};

class Reader {
 public:
  virtual ~Reader() = default;
  /// Reads up to `max_points` points; returns false when none were left.
  virtual bool read_chunk(Chunk& chunk, Index max_points) = 0;
  /// Lines after the last point (text: trailing comments).
  std::vector<std::string> trailing;
};

class TextReader : public Reader {
 public:
  explicit TextReader(InputFile& f) : f_(f) {}
  bool read_chunk(Chunk& c, Index max_points) override {
    c.size = 0;
    c.passthrough.clear();
    c.spans.clear();
    c.first_index = points_;
    c.xyz.resize(3, max_points);
    if (static_cast<Index>(c.lines.size()) < max_points) {
      c.lines.resize(static_cast<std::size_t>(max_points));
    }
    c.line_numbers.resize(static_cast<std::size_t>(max_points));
    while (c.size < max_points) {
      std::string& line = c.lines[static_cast<std::size_t>(c.size)];
      if (!std::getline(f_.in, line)) break;
      ++line_number_;
      if (!parse_line(line, c)) {
        c.passthrough.emplace_back(c.size, line);
      }
    }
    if (f_.in.bad()) throw Error(f_.path + ": read error");
    if (c.size < max_points) c.xyz.conservativeResize(3, c.size);
    if (c.size == 0 && !c.passthrough.empty()) {
      for (auto& p : c.passthrough) trailing.push_back(std::move(p.second));
      c.passthrough.clear();
    }
    return c.size > 0;
  }

 private:
  // Returns false for a line to copy through (blank, comment, header).
  bool parse_line(const std::string& line, Chunk& c) {
    std::size_t first = 0;
    while (first < line.size() && is_space(line[first])) ++first;
    if (first == line.size() || line[first] == '#') return false;
    split_fields(line, true, fields_);
    const auto loc = [&] { return f_.path + ":" + std::to_string(line_number_) + ": "; };
    double v[3];
    for (int k = 0; k < 3; ++k) {
      const bool ok =
          k < static_cast<int>(fields_.size()) && parse_number(field(line, fields_[k]), v[k]);
      if (!ok) {
        if (points_ == 0 && !header_seen_ && !all_numeric(line)) {  // the optional header line
          header_seen_ = true;
          return false;
        }
        if (k >= static_cast<int>(fields_.size())) {
          throw Error(loc() + std::to_string(fields_.size()) +
                      " columns, expected at least 3 (x y z)");
        }
        throw Error(loc() + "column " + std::to_string(k + 1) + " (\"" +
                    std::string(field(line, fields_[k])) + "\"): not a number");
      }
    }
    if (points_ == 0) {
      columns_ = fields_.size();
      columns_line_ = line_number_;
    } else if (fields_.size() != columns_) {
      throw Error(loc() + std::to_string(fields_.size()) + " columns, expected " +
                  std::to_string(columns_) + " as on line " + std::to_string(columns_line_));
    }
    c.xyz.col(c.size) << v[0], v[1], v[2];
    c.spans.insert(c.spans.end(), fields_.begin(), fields_.begin() + 3);
    c.line_numbers[static_cast<std::size_t>(c.size)] = line_number_;
    ++c.size;
    ++points_;
    return true;
  }

  bool all_numeric(const std::string& line) const {
    double v;
    for (const Span s : fields_) {
      if (!parse_number(field(line, s), v)) return false;
    }
    return true;
  }

  InputFile& f_;
  std::vector<Span> fields_;
  std::int64_t line_number_ = 0;
  std::int64_t points_ = 0;
  bool header_seen_ = false;
  std::size_t columns_ = 0;
  std::int64_t columns_line_ = 0;
};

class PlyReader : public Reader {
 public:
  PlyReader(InputFile& f, const PlyHeader& h)
      : f_(f),
        h_(h),
        swap_(is_binary(h.format) &&
              (h.format == PointCloudFormat::kPlyBinaryLittleEndian) != host_is_little_endian()) {
    line_number_ = 0;  // header lines are counted below for ascii error messages
    f_.in.clear();
    f_.in.seekg(0);
    std::string line;
    while (std::getline(f_.in, line)) {
      ++line_number_;
      strip_cr(line);
      if (line.rfind("end_header", 0) == 0) break;
    }
  }

  bool read_chunk(Chunk& c, Index max_points) override {
    const std::int64_t total = h_.vertex().count;
    const Index n = static_cast<Index>(std::min<std::int64_t>(max_points, total - read_));
    c.first_index = read_;
    c.size = 0;
    if (n <= 0) {
      c.xyz.resize(3, 0);
      return false;
    }
    c.xyz.resize(3, n);
    if (is_binary(h_.format)) {
      read_binary(c, n);
    } else {
      read_ascii(c, n);
    }
    c.size = n;
    read_ += n;
    return true;
  }

  bool swap() const { return swap_; }

 private:
  void read_binary(Chunk& c, Index n) {
    const std::size_t rs = h_.record_size;
    c.raw.resize(static_cast<std::size_t>(n) * rs);
    f_.in.read(c.raw.data(), static_cast<std::streamsize>(c.raw.size()));
    const auto got = static_cast<std::size_t>(f_.in.gcount());
    if (got != c.raw.size()) {
      const std::int64_t vertex = read_ + static_cast<std::int64_t>(got / rs);
      throw Error(f_.path + ": truncated: vertex " + std::to_string(vertex) + " of " +
                  std::to_string(h_.vertex().count) + " (byte offset " +
                  std::to_string(h_.data_offset + static_cast<std::int64_t>(vertex * rs)) +
                  ", file ends at " +
                  std::to_string(h_.data_offset + read_ * static_cast<std::int64_t>(rs) +
                                 static_cast<std::int64_t>(got)) +
                  ")");
    }
    const auto& props = h_.vertex().properties;
    for (Index i = 0; i < n; ++i) {
      const char* record = c.raw.data() + static_cast<std::size_t>(i) * rs;
      for (int k = 0; k < 3; ++k) {
        const PlyProperty& p = props[static_cast<std::size_t>(h_.xyz[k])];
        c.xyz(k, i) = decode_scalar(record + p.offset, p.type, swap_);
      }
    }
  }

  void read_ascii(Chunk& c, Index n) {
    const std::size_t np = h_.vertex().properties.size();
    if (static_cast<Index>(c.lines.size()) < n) c.lines.resize(static_cast<std::size_t>(n));
    c.line_numbers.resize(static_cast<std::size_t>(n));
    c.spans.clear();
    for (Index i = 0; i < n; ++i) {
      std::string& line = c.lines[static_cast<std::size_t>(i)];
      if (!std::getline(f_.in, line)) {
        throw Error(f_.path + ": truncated: vertex " + std::to_string(read_ + i) + " of " +
                    std::to_string(h_.vertex().count) + " (end of file after line " +
                    std::to_string(line_number_) + ")");
      }
      ++line_number_;
      split_fields(line, false, fields_);
      const auto loc = [&] { return f_.path + ":" + std::to_string(line_number_) + ": "; };
      if (fields_.size() != np) {
        throw Error(loc() + "vertex " + std::to_string(read_ + i) + ": " +
                    std::to_string(fields_.size()) + " values, expected " + std::to_string(np));
      }
      for (int k = 0; k < 3; ++k) {
        const Span s = fields_[static_cast<std::size_t>(h_.xyz[k])];
        double v;
        if (!parse_number(field(line, s), v)) {
          throw Error(loc() + "column " + std::to_string(h_.xyz[k] + 1) + " (\"" +
                      std::string(field(line, s)) + "\"): not a number");
        }
        c.xyz(k, i) = v;
      }
      c.spans.insert(c.spans.end(), fields_.begin(), fields_.end());
      c.line_numbers[static_cast<std::size_t>(i)] = line_number_;
    }
  }

  InputFile& f_;
  const PlyHeader& h_;
  bool swap_;
  std::vector<Span> fields_;
  std::int64_t read_ = 0;
  std::int64_t line_number_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Writer

class Writer {
 public:
  Writer(const std::string& input_path, PointCloudFormat in_format, const PlyHeader* header,
         PointCloudFormat out_format, std::ostream& out)
      : input_path_(input_path), in_(in_format), h_(header), out_format_(out_format), out_(out) {
    const bool host_le = host_is_little_endian();
    in_swap_ = is_binary(in_) && (in_ == PointCloudFormat::kPlyBinaryLittleEndian) != host_le;
    out_swap_ = is_binary(out_format_) &&
                (out_format_ == PointCloudFormat::kPlyBinaryLittleEndian) != host_le;
    if (h_ != nullptr) {
      const auto& props = h_->vertex().properties;
      is_xyz_.assign(props.size(), -1);
      for (int k = 0; k < 3; ++k) is_xyz_[static_cast<std::size_t>(h_->xyz[k])] = k;
    }
  }

  void write_header(std::int64_t num_points) {
    std::string s;
    if (!is_ply(out_format_)) {
      if (h_ != nullptr) {  // PLY -> text: name the columns
        s += "# x y z";
        for (std::size_t i = 0; i < is_xyz_.size(); ++i) {
          if (is_xyz_[i] < 0) s += " " + h_->vertex().properties[i].name;
        }
        s += "\n";
      }
      write(s);
      return;
    }
    s += "ply\nformat ";
    s += out_format_ == PointCloudFormat::kPlyAscii                ? "ascii"
         : out_format_ == PointCloudFormat::kPlyBinaryLittleEndian ? "binary_little_endian"
                                                                   : "binary_big_endian";
    s += " 1.0\n";
    if (h_ != nullptr) {
      for (std::size_t i = 0; i < h_->lines.size(); ++i) {
        const int line = static_cast<int>(i);
        if (line == h_->xyz_line[0] || line == h_->xyz_line[1] || line == h_->xyz_line[2]) {
          const int k = line == h_->xyz_line[0] ? 0 : line == h_->xyz_line[1] ? 1 : 2;
          s += std::string("property double ") + static_cast<char>('x' + k) + "\n";
        } else {
          s += h_->lines[i] + "\n";
        }
      }
    } else {
      s += "comment written by georient\nelement vertex " + std::to_string(num_points) +
           "\nproperty double x\nproperty double y\nproperty double z\n";
    }
    s += "end_header\n";
    write(s);
  }

  void write_chunk(const Chunk& c) {
    buffer_.clear();
    std::size_t pass = 0;
    for (Index i = 0; i < c.size; ++i) {
      while (pass < c.passthrough.size() && c.passthrough[pass].first == i) {
        if (!is_ply(out_format_)) buffer_ += c.passthrough[pass].second + "\n";
        ++pass;
      }
      write_point(c, i);
    }
    for (; pass < c.passthrough.size(); ++pass) {
      if (!is_ply(out_format_)) buffer_ += c.passthrough[pass].second + "\n";
    }
    write(buffer_);
  }

  void write_lines(const std::vector<std::string>& lines) {
    if (is_ply(out_format_)) return;
    std::string s;
    for (const auto& l : lines) s += l + "\n";
    write(s);
  }

 private:
  void write(const std::string& s) { out_.write(s.data(), static_cast<std::streamsize>(s.size())); }

  // Replaces the coordinate fields of a line, copying every other byte. `which` are span indices
  // in increasing position, `coord` the coordinate (0-2) written into each.
  void splice(const std::string& line, const Span* spans, const int* which, const int* coord,
              const Chunk& c, Index i) {
    std::size_t pos = 0;
    for (int j = 0; j < 3; ++j) {
      const Span s = spans[which[j]];
      buffer_.append(line, pos, s.begin - pos);
      append_number(buffer_, c.xyz(coord[j], i));
      pos = s.end;
    }
    buffer_.append(line, pos, std::string::npos);
    buffer_ += '\n';
  }

  [[noreturn]] void bad_value(const Chunk& c, Index i, std::size_t property) {
    throw Error(
        input_path_ + ":" + std::to_string(c.line_numbers[static_cast<std::size_t>(i)]) +
        ": property \"" + h_->vertex().properties[property].name + "\" (\"" +
        std::string(field(c.lines[static_cast<std::size_t>(i)],
                          c.spans[static_cast<std::size_t>(i) * is_xyz_.size() + property])) +
        "\"): not a value of its type");
  }

  void write_point(const Chunk& c, Index i) {
    const auto ui = static_cast<std::size_t>(i);
    if (in_ == PointCloudFormat::kText) {
      if (!is_ply(out_format_)) {
        const int which[3] = {0, 1, 2};
        splice(c.lines[ui], &c.spans[3 * ui], which, which, c, i);
      } else if (out_format_ == PointCloudFormat::kPlyAscii) {
        for (int k = 0; k < 3; ++k) {
          if (k > 0) buffer_ += ' ';
          append_number(buffer_, c.xyz(k, i));
        }
        buffer_ += '\n';
      } else {
        for (int k = 0; k < 3; ++k) store(c.xyz(k, i), out_swap_, buffer_);
      }
      return;
    }
    const auto& props = h_->vertex().properties;
    const std::size_t np = props.size();
    if (in_ == PointCloudFormat::kPlyAscii && out_format_ == PointCloudFormat::kPlyAscii) {
      // The x, y, z fields in the order they appear on the line.
      int which[3] = {};
      int coord[3] = {};
      int n = 0;
      for (std::size_t p = 0; p < np; ++p) {
        if (is_xyz_[p] >= 0) {
          which[n] = static_cast<int>(p);
          coord[n] = is_xyz_[p];
          ++n;
        }
      }
      splice(c.lines[ui], &c.spans[np * ui], which, coord, c, i);
      return;
    }
    const char* record = is_binary(in_) ? c.raw.data() + ui * h_->record_size : nullptr;
    if (!is_binary(out_format_)) {
      // PLY ascii record, or text: x y z first, then the other properties.
      bool first = true;
      auto sep = [&] {
        if (!first) buffer_ += ' ';
        first = false;
      };
      const bool text = !is_ply(out_format_);
      if (text) {
        for (int k = 0; k < 3; ++k) {
          sep();
          append_number(buffer_, c.xyz(k, i));
        }
      }
      for (std::size_t p = 0; p < np; ++p) {
        if (is_xyz_[p] >= 0) {
          if (!text) {
            sep();
            append_number(buffer_, c.xyz(is_xyz_[p], i));
          }
          continue;
        }
        sep();
        if (record != nullptr) {
          append_scalar_text(record + props[p].offset, props[p].type, in_swap_, buffer_);
        } else {
          buffer_ += field(c.lines[ui], c.spans[np * ui + p]);
        }
      }
      buffer_ += '\n';
      return;
    }
    for (std::size_t p = 0; p < np; ++p) {
      if (is_xyz_[p] >= 0) {
        store(c.xyz(is_xyz_[p], i), out_swap_, buffer_);
      } else if (record != nullptr) {
        const std::size_t size = scalar_size(props[p].type);
        const char* src = record + props[p].offset;
        if (in_swap_ == out_swap_ || size == 1) {
          buffer_.append(src, size);  // same byte order: byte for byte
        } else {
          char bytes[8];
          std::memcpy(bytes, src, size);
          std::reverse(bytes, bytes + size);
          buffer_.append(bytes, size);
        }
      } else if (!store_token(field(c.lines[ui], c.spans[np * ui + p]), props[p].type, out_swap_,
                              buffer_)) {
        bad_value(c, i, p);
      }
    }
  }

  std::string input_path_;
  PointCloudFormat in_;
  const PlyHeader* h_;
  PointCloudFormat out_format_;
  std::ostream& out_;
  bool in_swap_ = false;
  bool out_swap_ = false;
  std::vector<int> is_xyz_;  // per vertex property: coordinate 0-2, or -1
  std::string buffer_;
};

PointCloudFormat resolve_input(const std::string& path, PointCloudFormat format) {
  return format == PointCloudFormat::kAuto ? detect_point_cloud_format(path) : format;
}

void read_pcd(InputFile& f, std::vector<double>& xyz);

}  // namespace

const char* point_cloud_format_name(PointCloudFormat format) {
  switch (format) {
    case PointCloudFormat::kAuto:
      return "auto";
    case PointCloudFormat::kText:
      return "text";
    case PointCloudFormat::kPlyAscii:
      return "ply_ascii";
    case PointCloudFormat::kPlyBinaryLittleEndian:
      return "ply_binary_little_endian";
    case PointCloudFormat::kPlyBinaryBigEndian:
      return "ply_binary_big_endian";
    case PointCloudFormat::kPcdAscii:
      return "pcd_ascii";
  }
  return "unknown";
}

PointCloudFormat detect_point_cloud_format(const std::string& path) {
  InputFile f(path);
  std::string line;
  if (std::getline(f.in, line)) {
    strip_cr(line);
    if (line == "ply") {
      f.in.clear();
      f.in.seekg(0);
      return read_ply_header(f).format;
    }
    if (ends_with(lower(path), ".pcd") || line.rfind("# .PCD", 0) == 0 ||
        line.rfind("VERSION", 0) == 0) {
      return PointCloudFormat::kPcdAscii;
    }
  } else if (ends_with(lower(path), ".pcd")) {
    return PointCloudFormat::kPcdAscii;
  }
  return PointCloudFormat::kText;
}

std::int64_t transform_point_cloud(const std::string& input_path, const std::string& output_path,
                                   const std::function<void(Eigen::Matrix3Xd& xyz)>& map_chunk,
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
  const PointCloudFormat in_format = resolve_input(input_path, options.input_format);
  if (in_format == PointCloudFormat::kPcdAscii) {
    throw Error(input_path +
                ": PCD files can be read (read_point_cloud_xyz) but not streamed; convert to PLY");
  }
  const PointCloudFormat out_format =
      options.output_format == PointCloudFormat::kAuto ? in_format : options.output_format;
  if (out_format == PointCloudFormat::kPcdAscii) {
    throw Error("transform_point_cloud: PCD output is not supported");
  }

  InputFile f(input_path);
  std::unique_ptr<PlyHeader> header;
  std::unique_ptr<Reader> reader;
  std::int64_t num_points = 0;
  if (is_ply(in_format)) {
    header = std::make_unique<PlyHeader>(read_ply_header(f));
    if (header->format != in_format) {
      throw Error(input_path + ": PLY format is " + point_cloud_format_name(header->format) +
                  ", not the " + point_cloud_format_name(in_format) + " asked for");
    }
    if (header->has_trailing_data() && out_format != in_format) {
      std::string name;
      for (std::size_t i = 1; i < header->elements.size(); ++i) {
        if (header->elements[i].count > 0) name = header->elements[i].name;
      }
      throw Error(input_path + ": element \"" + name +
                  "\" can be copied only to the same PLY format (" +
                  point_cloud_format_name(in_format) + "), not converted to " +
                  point_cloud_format_name(out_format));
    }
    num_points = header->vertex().count;
    reader = std::make_unique<PlyReader>(f, *header);
  } else {
    if (is_ply(out_format)) {
      // A PLY header states the vertex count up front: count in a first pass (constant memory).
      InputFile counting(input_path);
      TextReader count_reader(counting);
      Chunk c;
      while (count_reader.read_chunk(c, options.chunk_size)) num_points += c.size;
    }
    reader = std::make_unique<TextReader>(f);
  }

  AtomicOutputFile out(output_path);
  Writer writer(input_path, in_format, header.get(), out_format, out.stream());
  writer.write_header(num_points);
  Chunk chunk;
  std::int64_t written = 0;
  while (reader->read_chunk(chunk, options.chunk_size)) {
    const Index n = chunk.size;
    map_chunk(chunk.xyz);
    if (chunk.xyz.cols() != n) {
      throw Error("transform_point_cloud: map_chunk changed the number of points from " +
                  std::to_string(n) + " to " + std::to_string(chunk.xyz.cols()));
    }
    writer.write_chunk(chunk);
    written += n;
    if (!out.stream()) break;  // commit() reports the cause (e.g. disk full)
  }
  writer.write_lines(reader->trailing);
  if (header && header->has_trailing_data()) {
    // Elements after the vertices, same format: byte for byte.
    std::vector<char> block(1 << 20);
    while (f.in) {
      f.in.read(block.data(), static_cast<std::streamsize>(block.size()));
      out.stream().write(block.data(), f.in.gcount());
    }
    if (f.in.bad()) throw Error(input_path + ": read error");
  }
  out.commit();
  return written;
}

namespace {

void read_pcd(InputFile& f, std::vector<double>& xyz) {
  std::string line;
  std::int64_t line_number = 0;
  std::vector<Span> fields;
  std::vector<std::string> names;
  std::vector<int> counts;
  std::int64_t points = -1;
  bool data = false;
  const auto loc = [&] { return f.path + ":" + std::to_string(line_number) + ": "; };
  while (std::getline(f.in, line)) {
    ++line_number;
    split_fields(line, false, fields);
    if (fields.empty() || line[fields[0].begin] == '#') continue;
    const std::string key(field(line, fields[0]));
    if (key == "FIELDS") {
      for (std::size_t i = 1; i < fields.size(); ++i) names.emplace_back(field(line, fields[i]));
    } else if (key == "COUNT") {
      for (std::size_t i = 1; i < fields.size(); ++i) {
        int n = 0;
        if (!parse_number(field(line, fields[i]), n) || n < 1) {
          throw Error(loc() + "bad PCD header: COUNT \"" + std::string(field(line, fields[i])) +
                      "\"");
        }
        counts.push_back(n);
      }
    } else if (key == "POINTS") {
      if (fields.size() != 2 || !parse_number(field(line, fields[1]), points) || points < 0) {
        throw Error(loc() + "bad PCD header: POINTS");
      }
    } else if (key == "DATA") {
      const std::string kind = fields.size() > 1 ? std::string(field(line, fields[1])) : "";
      if (kind != "ascii") {
        throw Error(loc() + "unsupported PCD data \"" + kind + "\" (only DATA ascii is read)");
      }
      data = true;
      break;
    } else if (key != "VERSION" && key != "SIZE" && key != "TYPE" && key != "WIDTH" &&
               key != "HEIGHT" && key != "VIEWPOINT") {
      throw Error(loc() + "bad PCD header: unknown keyword \"" + key + "\"");
    }
  }
  if (!data) throw Error(f.path + ": bad PCD header: no DATA line");
  if (counts.empty()) counts.assign(names.size(), 1);
  if (counts.size() != names.size()) {
    throw Error(f.path + ": bad PCD header: " + std::to_string(names.size()) + " FIELDS but " +
                std::to_string(counts.size()) + " COUNT values");
  }
  int column[3] = {-1, -1, -1};
  int total = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (names[i] == std::string(1, static_cast<char>('x' + k))) column[k] = total;
    }
    total += counts[i];
  }
  for (int k = 0; k < 3; ++k) {
    if (column[k] < 0) {
      throw Error(f.path + ": bad PCD header: no field " +
                  std::string(1, static_cast<char>('x' + k)));
    }
  }
  std::int64_t read = 0;
  while (std::getline(f.in, line)) {
    ++line_number;
    split_fields(line, false, fields);
    if (fields.empty()) continue;
    if (static_cast<int>(fields.size()) != total) {
      throw Error(loc() + std::to_string(fields.size()) + " columns, expected " +
                  std::to_string(total));
    }
    double v[3];
    for (int k = 0; k < 3; ++k) {
      if (!parse_number(field(line, fields[static_cast<std::size_t>(column[k])]), v[k])) {
        throw Error(loc() + "column " + std::to_string(column[k] + 1) + " (\"" +
                    std::string(field(line, fields[static_cast<std::size_t>(column[k])])) +
                    "\"): not a number");
      }
    }
    ++read;
    if (std::isnan(v[0]) || std::isnan(v[1]) || std::isnan(v[2])) continue;  // PCL: no return
    xyz.insert(xyz.end(), v, v + 3);
  }
  if (points >= 0 && read != points) {
    throw Error(f.path + ": truncated: " + std::to_string(read) + " points, header says POINTS " +
                std::to_string(points));
  }
}

}  // namespace

Eigen::Matrix3Xd read_point_cloud_xyz(const std::string& path, PointCloudFormat format) {
  format = resolve_input(path, format);
  InputFile f(path);
  std::vector<double> xyz;
  if (format == PointCloudFormat::kPcdAscii) {
    read_pcd(f, xyz);
  } else {
    std::unique_ptr<PlyHeader> header;
    std::unique_ptr<Reader> reader;
    if (is_ply(format)) {
      header = std::make_unique<PlyHeader>(read_ply_header(f));
      reader = std::make_unique<PlyReader>(f, *header);
    } else {
      reader = std::make_unique<TextReader>(f);
    }
    Chunk chunk;
    while (reader->read_chunk(chunk, 65536)) {
      xyz.insert(xyz.end(), chunk.xyz.data(), chunk.xyz.data() + 3 * chunk.size);
    }
  }
  return Eigen::Map<const Eigen::Matrix3Xd>(xyz.data(), 3, static_cast<Index>(xyz.size() / 3));
}

}  // namespace georient
