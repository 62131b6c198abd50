// Point clouds: numbers and messages, formats, field roles, record locations (shared by the
// readers and writers of every format).
#include "point_cloud_internal.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>

#include "georient/error.hpp"

namespace georient::point_cloud_internal {

const char* finite_number(std::string_view token, double& value) {
  const NumberError e = text::parse_finite(token, value);
  if (e == NumberError::kNone) return nullptr;
  return text::number_error_name(e == NumberError::kEmpty ? NumberError::kNotANumber : e);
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
      while (b < e && is_blank(line[b])) ++b;
      while (e > b && is_blank(line[e - 1])) --e;
      fields.push_back({static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(e)});
      if (stop == n) break;
      start = stop + 1;
    }
    return;
  }
  std::size_t i = 0;
  while (i < n) {
    while (i < n && is_blank(line[i])) ++i;
    if (i == n) break;
    const std::size_t b = i;
    while (i < n && !is_blank(line[i])) ++i;
    fields.push_back({static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(i)});
  }
}

Family family(PointCloudFormat f) {
  switch (f) {
    case PointCloudFormat::kPlyAscii:
    case PointCloudFormat::kPlyBinaryLittleEndian:
    case PointCloudFormat::kPlyBinaryBigEndian:
      return Family::kPly;
    case PointCloudFormat::kPcdAscii:
    case PointCloudFormat::kPcdBinary:
      return Family::kPcd;
    case PointCloudFormat::kLas:
      return Family::kLas;
    default:
      return Family::kText;
  }
}

bool is_binary(PointCloudFormat f) {
  return f == PointCloudFormat::kPlyBinaryLittleEndian ||
         f == PointCloudFormat::kPlyBinaryBigEndian || f == PointCloudFormat::kPcdBinary ||
         f == PointCloudFormat::kLas;
}

// Binary data in the other byte order than the host's (PCD binary and LAS are little-endian).
bool needs_swap(PointCloudFormat f) {
  if (!is_binary(f)) return false;
  return (f == PointCloudFormat::kPlyBinaryBigEndian) == host_is_little_endian();
}

const char* family_name(Family f) {
  return f == Family::kPly ? "PLY" : f == Family::kPcd ? "PCD" : f == Family::kLas ? "LAS" : "text";
}

FileMagic magic_of(std::string_view head) {
  if (head.rfind("LASF", 0) == 0) return FileMagic::kLas;
  if (head == "ply" || head.rfind("ply\n", 0) == 0 || head.rfind("ply\r\n", 0) == 0) {
    return FileMagic::kPly;
  }
  if (head.rfind("# .PCD", 0) == 0 || head.rfind("VERSION", 0) == 0) return FileMagic::kPcd;
  return FileMagic::kNone;
}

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
    if (r >= 3 && f.scaled) {  // a mapped normal could not be stored back through the scale
      throw Error(path + ": normal field \"" + f.name +
                  "\" has a scale or offset in its LAS extra-bytes descriptor, which cannot hold "
                  "a mapped normal");
    }
    if (r >= 3 && !is_float(f.type)) {
      throw Error(path + ": normal field \"" + f.name +
                  "\" has an integer type, which cannot hold a mapped normal");
    }
  }
}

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

}  // namespace georient::point_cloud_internal
