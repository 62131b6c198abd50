// georient: the coordinate-file reader; see coordinate_file.hpp for the format.
#include "georient/coordinate_file.hpp"

#include <GeographicLib/DMS.hpp>

#include <Eigen/Cholesky>

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <unordered_map>

#include "georient/error.hpp"

namespace georient {
namespace {

struct Field {
  std::string text;
  int column = 0;  // 1-based
};

// Thrown inside line processing, turned into "NAME:LINE: ..." by the caller.
struct LineError {
  std::string message;
};

std::string quote_field(const Field& f) {
  std::string shown = f.text.size() > 60 ? f.text.substr(0, 57) + "..." : f.text;
  return "column " + std::to_string(f.column) + " (\"" + shown + "\")";
}

[[noreturn]] void field_error(const Field& f, const std::string& cause) {
  throw LineError{quote_field(f) + ": " + cause};
}

std::string delimiter_name(char d) {
  switch (d) {
    case ',':
      return "','";
    case ';':
      return "';'";
    case '\t':
      return "tab";
    default:
      return "whitespace";
  }
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Chooses the delimiter from the first content line: ';' over ',' over tab over blanks, looking
// only outside quoted fields (a '"' opens a quote only at the start of a field).
char detect_delimiter(const std::string& line) {
  bool semicolon = false, comma = false, tab = false, in_quote = false, field_start = true;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (in_quote) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          ++i;
        } else {
          in_quote = false;
        }
      }
      continue;
    }
    if (c == '#') break;
    if (c == '"' && field_start) {
      in_quote = true;
      continue;
    }
    semicolon |= c == ';';
    comma |= c == ',';
    tab |= c == '\t';
    field_start = c == ',' || c == ';' || is_blank(c);
  }
  return semicolon ? ';' : comma ? ',' : tab ? '\t' : ' ';
}

// Splits one line (comment included, line end removed) into fields with delimiter `delim`
// (' ' = runs of blanks). Returns no fields for a blank or comment-only line.
std::vector<Field> tokenize(const std::string& line, char delim, int detected_line) {
  const bool ws = delim == ' ';
  auto pad = [&](char c) { return ws ? is_blank(c) : (is_blank(c) && c != delim); };
  auto is_delim = [&](char c) { return ws ? is_blank(c) : c == delim; };
  const std::string mixed_suffix = " (the file is " + delimiter_name(delim) +
                                   "-delimited, detected on line " + std::to_string(detected_line) +
                                   ")";
  std::vector<Field> fields;
  size_t i = 0;
  const size_t n = line.size();
  bool after_delim = false;  // a delimiter was consumed: an empty field may follow
  for (;;) {
    while (i < n && pad(line[i])) ++i;
    if (i >= n || line[i] == '#') {
      if (after_delim && !ws) fields.push_back({"", static_cast<int>(fields.size()) + 1});
      break;
    }
    Field f;
    f.column = static_cast<int>(fields.size()) + 1;
    if (line[i] == '"') {
      size_t j = i + 1;
      for (;;) {
        if (j >= n) {
          throw LineError{"column " + std::to_string(f.column) + ": unterminated quoted field"};
        }
        if (line[j] == '"') {
          if (j + 1 < n && line[j + 1] == '"') {  // "" is an escaped quote
            f.text += '"';
            j += 2;
            continue;
          }
          ++j;
          break;
        }
        f.text += line[j++];
      }
      const size_t after_quote = j;
      while (j < n && pad(line[j])) ++j;
      fields.push_back(f);
      if (j >= n || line[j] == '#') break;
      if (ws ? j == after_quote : line[j] != delim) {
        throw LineError{quote_field(f) + ": text after the closing quote"};
      }
      i = ws ? j : j + 1;
      after_delim = !ws;
      continue;
    }
    size_t j = i;
    while (j < n && line[j] != '#' && !is_delim(line[j])) ++j;
    size_t end = j;
    while (end > i && is_blank(line[end - 1])) --end;
    f.text = line.substr(i, end - i);
    // A delimiter of another kind inside a field means the file mixes delimiters. (A ',' in a
    // ';'-file is left to the number parser: it is most likely a decimal comma.)
    for (char c : f.text) {
      const bool other = (c == ';' && delim != ';') || (c == ',' && delim != ',' && delim != ';') ||
                         (c == '\t' && !ws && delim != '\t');
      if (other) {
        throw LineError{"mixed delimiters: " + delimiter_name(c) + " in " + quote_field(f) +
                        mixed_suffix};
      }
    }
    fields.push_back(f);
    if (j >= n || line[j] == '#') break;
    i = j + 1;
    after_delim = !ws;
  }
  if (fields.size() == 1 && !ws) {
    for (char c : fields[0].text) {
      if (is_blank(c)) {
        throw LineError{"mixed delimiters: no " + delimiter_name(delim) + " on this line" +
                        mixed_suffix};
      }
    }
  }
  return fields;
}

// Strict C-locale number: the whole field. Returns an empty string or the cause of failure.
std::string parse_number(std::string_view s, double& out) {
  if (s.empty()) return "empty field";
  std::string_view t = s;
  if (t.front() == '+') t.remove_prefix(1);  // from_chars rejects a leading '+'
  auto res = std::from_chars(t.data(), t.data() + t.size(), out);
  if (res.ptr != t.data() + t.size() || (res.ec != std::errc() && res.ptr == t.data())) {
    return "not a number";
  }
  if (res.ec == std::errc::result_out_of_range) return "out of the range of a double";
  if (res.ec != std::errc()) return "not a number";
  if (!std::isfinite(out)) return "not a finite number";
  return "";
}

bool looks_numeric(std::string_view s) {
  double v;
  const std::string cause = parse_number(s, v);
  return cause.empty() || cause == "out of the range of a double" || cause == "not a finite number";
}

// GeographicLib's DMS reader does not know the letters m and s as designators; map
// 8d32m10.2sE to 8d32'10.2"E. Only after a 'd' and an 'm' is a final 's' the seconds mark.
std::string normalise_dms(std::string s) {
  const size_t d = s.find_first_of("dD");
  if (d == std::string::npos) return s;
  const size_t m = s.find_first_of("mM", d + 1);
  if (m == std::string::npos || m == d + 1 || !std::isdigit(static_cast<unsigned char>(s[m - 1]))) {
    return s;
  }
  s[m] = '\'';
  const size_t sec = s.find('s', m + 1);
  if (sec != std::string::npos && sec > m + 1 &&
      std::isdigit(static_cast<unsigned char>(s[sec - 1])) &&
      (sec + 1 == s.size() || std::strchr("NSEWnsew", s[sec + 1]) != nullptr)) {
    s[sec] = '"';
  }
  return s;
}

// GeographicLib::DMS::Decode of the normalised text. GeographicLib 2.1.2 crashes (SEGV) on a unit
// mark followed by ':'-separated components such as 1"2:3:4 (found by fuzz/), so that mixture is
// refused here, before the call, with an exception like the ones Decode throws.
double decode_dms(const std::string& text, GeographicLib::DMS::flag& ind) {
  const std::string dms = normalise_dms(text);
  const bool colons = dms.find(':') != std::string::npos;
  const bool marks = dms.find_first_of("\"'dD") != std::string::npos ||
                     dms.find("\xc2\xb0") != std::string::npos;  // the degree sign in UTF-8
  if (colons && marks) throw std::invalid_argument("':' separators mixed with unit marks");
  return GeographicLib::DMS::Decode(dms, ind);
}

// Latitude (slot 0) or longitude (slot 1) in degrees, decimal or DMS.
double parse_angle(const Field& f, int slot) {
  double v = 0.0;
  const std::string cause = parse_number(f.text, v);
  if (cause.empty()) {
    // fall through to the range checks
  } else if (cause != "not a number") {
    field_error(f, cause);
  } else {
    GeographicLib::DMS::flag ind = GeographicLib::DMS::NONE;
    try {
      v = decode_dms(f.text, ind);
    } catch (const std::exception& e) {
      field_error(f, std::string("not a number or DMS angle (") + e.what() + ")");
    }
    if (!std::isfinite(v)) field_error(f, "not a finite angle");
    if (slot == 0 && ind == GeographicLib::DMS::LONGITUDE) {
      field_error(f, "hemisphere E/W in the latitude column");
    }
    if (slot == 1 && ind == GeographicLib::DMS::LATITUDE) {
      field_error(f, "hemisphere N/S in the longitude column");
    }
  }
  if (slot == 0 && !(v >= -90.0 && v <= 90.0)) field_error(f, "latitude outside [-90, 90]");
  if (slot == 1 && !(v >= -360.0 && v <= 360.0)) field_error(f, "longitude outside [-360, 360]");
  return v;
}

double parse_value(const Field& f) {
  double v = 0.0;
  const std::string cause = parse_number(f.text, v);
  if (!cause.empty()) field_error(f, cause);
  return v;
}

// Byte offset of the first invalid UTF-8 sequence, or npos. Rejects overlong forms, surrogates
// and code points above U+10FFFF (RFC 3629).
size_t invalid_utf8_at(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int len = 0;
    unsigned cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
      cp = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      cp = c & 0x0F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      cp = c & 0x07;
    } else {
      return i;
    }
    if (i + len > s.size()) return i;
    for (int k = 1; k < len; ++k) {
      const unsigned char cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (cc & 0x3F);
    }
    if ((len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000) || cp > 0x10FFFF ||
        (cp >= 0xD800 && cp <= 0xDFFF)) {
      return i;
    }
    i += len;
  }
  return std::string::npos;
}

// Column roles.
enum class Role { kId, kCoord, kSigma, kSigmaAxis, kCorrelation };
struct ColumnRole {
  Role role = Role::kId;
  int a = 0, b = 0;  // slot(s)
};

struct FrameNames {
  std::vector<std::string> coord[3];    // names of the coordinate columns, canonical first
  std::vector<std::string> letters[3];  // axis letters for sigma/correlation names
};

FrameNames frame_names(const Frame& frame) {
  const std::vector<std::string> height = {"h", "height", "u",        "up",
                                           "z", "alt",    "altitude", "ellh"};
  switch (frame.kind) {
    case FrameKind::kEcef:
      return {{{"x"}, {"y"}, {"z"}}, {{"x"}, {"y"}, {"z"}}};
    case FrameKind::kLocal:
      return {{{"x", "e", "east", "easting"},
               {"y", "n", "north", "northing"},
               {"z", "h", "height", "u", "up", "alt", "altitude", "ellh"}},
              {{"x", "e"}, {"y", "n"}, {"z", "u", "h"}}};
    case FrameKind::kUtmUps:
    case FrameKind::kEnu:
      return {{{"e", "east", "easting", "x"}, {"n", "north", "northing", "y"}, height},
              {{"e", "x"}, {"n", "y"}, {"u", "h", "z"}}};
    case FrameKind::kGeodetic:
      return {{{"lat", "latitude", "phi"}, {"lon", "long", "longitude", "lambda"}, height},
              {{"lat", "n"}, {"lon", "e"}, {"h", "u"}}};
  }
  return {};
}

std::map<std::string, ColumnRole> header_vocabulary(const Frame& frame) {
  std::map<std::string, ColumnRole> v;
  for (const char* id : {"id", "name", "point", "pt", "point_id", "pointid"}) {
    v[id] = {Role::kId, 0, 0};
  }
  for (const char* s : {"sigma", "s", "sd", "std"}) v[s] = {Role::kSigma, 0, 0};
  const FrameNames names = frame_names(frame);
  for (int k = 0; k < 3; ++k) {
    for (const std::string& n : names.coord[k]) v[n] = {Role::kCoord, k, k};
    for (const std::string& l : names.letters[k]) {
      for (const char* p : {"s", "sd", "sigma", "sigma_", "sd_", "std_"}) {
        v[p + l] = {Role::kSigmaAxis, k, k};
      }
    }
  }
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == b) continue;
      for (const std::string& la : names.letters[a]) {
        for (const std::string& lb : names.letters[b]) {
          for (const char* p : {"r", "rho", "r_", "rho_"}) {
            v[p + la + lb] = {Role::kCorrelation, std::min(a, b), std::max(a, b)};
            v[p + la + "_" + lb] = {Role::kCorrelation, std::min(a, b), std::max(a, b)};
          }
        }
      }
    }
  }
  return v;
}

std::string lower_ascii(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Index of the correlation between slots a < b in (r12, r13, r23).
int correlation_index(int a, int b) { return a == 0 ? b - 1 : 2; }

// Where each value sits on a line: field indices (0-based), -1 when absent.
struct Layout {
  int id = 0;
  int coord[3] = {1, 2, 3};
  int sigma = -1;
  int sigma_axis[3] = {-1, -1, -1};
  int corr[3] = {-1, -1, -1};  // r12 r13 r23
  size_t num_fields = 4;
  SigmaLayout sigma_layout = SigmaLayout::kNone;
};

Layout positional_layout(const std::vector<Field>& fields) {
  Layout l;
  l.num_fields = fields.size();
  switch (fields.size()) {
    case 4:
      break;
    case 5:
      l.sigma = 4;
      l.sigma_layout = SigmaLayout::kIsotropic;
      break;
    case 7:
      for (int k = 0; k < 3; ++k) l.sigma_axis[k] = 4 + k;
      l.sigma_layout = SigmaLayout::kPerAxis;
      break;
    case 10:
      for (int k = 0; k < 3; ++k) l.sigma_axis[k] = 4 + k;
      for (int k = 0; k < 3; ++k) l.corr[k] = 7 + k;
      l.sigma_layout = SigmaLayout::kFull;
      break;
    default:
      throw LineError{std::to_string(fields.size()) +
                      " columns, expected 4, 5, 7 or 10 (id c1 c2 c3 [s | s1 s2 s3 [r12 r13 "
                      "r23]])"};
  }
  return l;
}

Layout header_layout(const std::vector<Field>& fields, const Frame& frame) {
  const std::map<std::string, ColumnRole> vocabulary = header_vocabulary(frame);
  const FrameNames names = frame_names(frame);
  Layout l;
  l.id = -1;
  for (int& c : l.coord) c = -1;
  l.num_fields = fields.size();
  std::map<std::string, int> seen;  // canonical role key -> field index
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string name = lower_ascii(fields[i].text);
    auto it = vocabulary.find(name);
    if (it == vocabulary.end()) {
      std::string expected = "id, " + names.coord[0][0] + ", " + names.coord[1][0] + ", " +
                             names.coord[2][0] + ", sigma, s" + names.letters[0][0] + ", s" +
                             names.letters[1][0] + ", s" + names.letters[2][0] + ", r" +
                             names.letters[0][0] + names.letters[1][0] + ", ...";
      field_error(fields[i],
                  "unknown column name for a " +
                      std::string(to_string(frame).substr(0, to_string(frame).find(':'))) +
                      " frame (expected " + expected +
                      "); the line was read as a header since its fields 2-4 are not numbers");
    }
    const ColumnRole r = it->second;
    const std::string key =
        std::to_string(static_cast<int>(r.role)) + ":" + std::to_string(r.a) + std::to_string(r.b);
    auto dup = seen.find(key);
    if (dup != seen.end()) {
      field_error(fields[i], "same meaning as column " + std::to_string(dup->second + 1) + " (\"" +
                                 fields[dup->second].text + "\")");
    }
    seen[key] = static_cast<int>(i);
    const int idx = static_cast<int>(i);
    switch (r.role) {
      case Role::kId:
        l.id = idx;
        break;
      case Role::kCoord:
        l.coord[r.a] = idx;
        break;
      case Role::kSigma:
        l.sigma = idx;
        break;
      case Role::kSigmaAxis:
        l.sigma_axis[r.a] = idx;
        break;
      case Role::kCorrelation:
        l.corr[correlation_index(r.a, r.b)] = idx;
        break;
    }
  }
  if (l.id < 0) throw LineError{"header has no id column (id, name, point or pt)"};
  for (int k = 0; k < 3; ++k) {
    if (l.coord[k] < 0) {
      std::string alts;
      for (const std::string& n : names.coord[k]) alts += (alts.empty() ? "" : "|") + n;
      throw LineError{"header has no column for coordinate " + std::to_string(k + 1) + " (" + alts +
                      ")"};
    }
  }
  const int num_axis = (l.sigma_axis[0] >= 0) + (l.sigma_axis[1] >= 0) + (l.sigma_axis[2] >= 0);
  const int num_corr = (l.corr[0] >= 0) + (l.corr[1] >= 0) + (l.corr[2] >= 0);
  if (l.sigma >= 0 && (num_axis > 0 || num_corr > 0)) {
    throw LineError{"header has both an isotropic sigma and per-axis sigmas or correlations"};
  }
  if (num_axis != 0 && num_axis != 3) {
    throw LineError{"header has " + std::to_string(num_axis) +
                    " of the 3 per-axis sigmas; give all three"};
  }
  if (num_corr != 0 && (num_corr != 3 || num_axis != 3)) {
    throw LineError{"header has " + std::to_string(num_corr) +
                    " correlations; correlations need all 3 per-axis sigmas and all 3 of r12 r13 "
                    "r23"};
  }
  l.sigma_layout = l.sigma >= 0    ? SigmaLayout::kIsotropic
                   : num_corr == 3 ? SigmaLayout::kFull
                   : num_axis == 3 ? SigmaLayout::kPerAxis
                                   : SigmaLayout::kNone;
  return l;
}

double parse_sigma(const Field& f) {
  const double s = parse_value(f);
  if (!(s > 0.0)) field_error(f, "standard deviation must be positive");
  return s;
}

CoordinateRecord parse_record(const std::vector<Field>& fields, const Layout& l, const Frame& frame,
                              int line_no) {
  CoordinateRecord rec;
  rec.line = line_no;
  const Field& idf = fields[l.id];
  rec.id = idf.text;
  if (rec.id.empty()) field_error(idf, "empty point id");
  const size_t bad = invalid_utf8_at(rec.id);
  if (bad != std::string::npos) {
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%02X", static_cast<unsigned char>(rec.id[bad]));
    throw LineError{"column " + std::to_string(idf.column) +
                    ": point id is not valid UTF-8 (byte " + hex + " at offset " +
                    std::to_string(bad) + ")"};
  }
  for (int k = 0; k < 3; ++k) {
    const Field& f = fields[l.coord[k]];
    rec.coords[k] =
        (frame.kind == FrameKind::kGeodetic && k < 2) ? parse_angle(f, k) : parse_value(f);
  }
  Eigen::Vector3d sig;
  switch (l.sigma_layout) {
    case SigmaLayout::kNone:
      return rec;
    case SigmaLayout::kIsotropic: {
      const double s = parse_sigma(fields[l.sigma]);
      rec.covariance = Eigen::Matrix3d::Identity() * (s * s);
      return rec;
    }
    case SigmaLayout::kPerAxis:
    case SigmaLayout::kFull:
      for (int k = 0; k < 3; ++k) sig[k] = parse_sigma(fields[l.sigma_axis[k]]);
      break;
  }
  Eigen::Matrix3d corr = Eigen::Matrix3d::Identity();
  if (l.sigma_layout == SigmaLayout::kFull) {
    const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (int k = 0; k < 3; ++k) {
      const Field& f = fields[l.corr[k]];
      const double r = parse_value(f);
      if (!(r > -1.0 && r < 1.0)) field_error(f, "correlation outside (-1, 1)");
      corr(pairs[k][0], pairs[k][1]) = corr(pairs[k][1], pairs[k][0]) = r;
    }
    // Pairwise |r| < 1 does not make the 3x3 matrix positive definite; Cholesky decides.
    Eigen::LLT<Eigen::Matrix3d> llt(corr);
    if (llt.info() != Eigen::Success ||
        !(llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 1e-8)) {
      throw LineError{"correlations (r12 r13 r23) = (" + fields[l.corr[0]].text + ", " +
                      fields[l.corr[1]].text + ", " + fields[l.corr[2]].text +
                      ") do not form a positive-definite covariance"};
    }
  }
  rec.covariance = sig.asDiagonal() * corr * sig.asDiagonal();
  return rec;
}

// Reads one line (without '\n') into `line`; false at end of input with nothing read.
bool read_line(std::streambuf& sb, std::string& line, bool& too_long) {
  line.clear();
  too_long = false;
  using traits = std::streambuf::traits_type;
  traits::int_type c = sb.sbumpc();
  if (traits::eq_int_type(c, traits::eof())) return false;
  while (!traits::eq_int_type(c, traits::eof())) {
    const char ch = traits::to_char_type(c);
    if (ch == '\n') break;
    if (line.size() >= kMaxCoordinateLineBytes) {
      too_long = true;
      return true;
    }
    line.push_back(ch);
    c = sb.sbumpc();
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF
  return true;
}

}  // namespace

Eigen::Matrix3Xd CoordinateFile::coordinates() const {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(records.size()));
  for (size_t i = 0; i < records.size(); ++i)
    m.col(static_cast<Eigen::Index>(i)) = records[i].coords;
  return m;
}

const CoordinateRecord* CoordinateFile::find(std::string_view id) const {
  for (const CoordinateRecord& r : records) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

CoordinateFile read_coordinates(std::istream& in, const std::string& name, const Frame& frame) {
  CoordinateFile file;
  file.path = name;
  file.frame = frame;
  std::streambuf* sb = in.rdbuf();
  if (sb == nullptr) throw Error(name + ": cannot read");

  std::string line;
  int line_no = 0;
  int first_content_line = 0;  // where the delimiter was detected
  int header_line = 0;
  bool any_line = false;
  bool layout_known = false;
  Layout layout;
  std::unordered_map<std::string, int> id_line;
  bool too_long = false;

  while (read_line(*sb, line, too_long)) {
    ++line_no;
    any_line = true;
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (too_long) {
      throw Error(where + "line longer than " + std::to_string(kMaxCoordinateLineBytes) + " bytes");
    }
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    const size_t nul = line.find('\0');
    if (nul != std::string::npos) {
      throw Error(where + "NUL byte at byte " + std::to_string(nul + 1) + " (binary file?)");
    }
    try {
      if (first_content_line == 0) {
        // Skip blank and comment lines before detecting the delimiter on real content.
        const size_t first = line.find_first_not_of(" \t\r\v\f");
        if (first == std::string::npos || line[first] == '#') continue;
        file.delimiter = detect_delimiter(line);
        first_content_line = line_no;
      }
      const std::vector<Field> fields = tokenize(line, file.delimiter, first_content_line);
      if (fields.empty()) continue;
      if (!layout_known) {
        // Header: none of the fields 2..4 reads as a value.
        bool header = fields.size() >= 2;
        for (size_t k = 1; k < std::min<size_t>(fields.size(), 4); ++k) {
          bool value = looks_numeric(fields[k].text);
          if (!value && frame.kind == FrameKind::kGeodetic && k < 3) {
            try {
              GeographicLib::DMS::flag ind;
              decode_dms(fields[k].text, ind);
              value = true;
            } catch (const std::exception&) {
            }
          }
          if (value) header = false;
        }
        layout_known = true;
        if (header) {
          layout = header_layout(fields, frame);
          file.has_header = true;
          header_line = line_no;
          continue;
        }
        layout = positional_layout(fields);
      }
      if (fields.size() != layout.num_fields) {
        throw LineError{
            std::to_string(fields.size()) + " columns, expected " +
            std::to_string(layout.num_fields) +
            (file.has_header
                 ? " as in the header (line " + std::to_string(header_line) + ")"
                 : " as on the first data line (line " +
                       std::to_string(file.records.empty() ? line_no : file.records[0].line) +
                       ")")};
      }
      CoordinateRecord rec = parse_record(fields, layout, frame, line_no);
      auto [it, inserted] = id_line.emplace(rec.id, line_no);
      if (!inserted) {
        throw LineError{"duplicate point id \"" + rec.id + "\" (first on line " +
                        std::to_string(it->second) + ")"};
      }
      file.records.push_back(std::move(rec));
    } catch (const LineError& e) {
      throw Error(where + e.message);
    }
  }
  if (in.bad()) throw Error(name + ":" + std::to_string(line_no) + ": read error");
  if (file.records.empty()) {
    if (!any_line) throw Error(name + ": empty file, no data records");
    if (file.has_header) {
      throw Error(name + ":" + std::to_string(header_line) + ": header only, no data records");
    }
    throw Error(name + ": no data records (only blank or comment lines)");
  }
  file.sigma_layout = layout.sigma_layout;
  return file;
}

CoordinateFile read_coordinate_file(const std::string& path, const Frame& frame) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": cannot open: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
  return read_coordinates(in, path, frame);
}

Matched match_by_id(const CoordinateFile& source, const CoordinateFile& target) {
  Matched m;
  std::unordered_map<std::string, size_t> target_index;
  for (size_t i = 0; i < target.records.size(); ++i) target_index.emplace(target.records[i].id, i);
  std::vector<bool> target_used(target.records.size(), false);
  std::vector<std::pair<size_t, size_t>> pairs;
  for (size_t i = 0; i < source.records.size(); ++i) {
    auto it = target_index.find(source.records[i].id);
    if (it == target_index.end()) {
      m.only_in_source.push_back(source.records[i].id);
    } else {
      pairs.emplace_back(i, it->second);
      target_used[it->second] = true;
    }
  }
  for (size_t j = 0; j < target.records.size(); ++j) {
    if (!target_used[j]) m.only_in_target.push_back(target.records[j].id);
  }
  const Eigen::Index n = static_cast<Eigen::Index>(pairs.size());
  m.source.resize(3, n);
  m.target.resize(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const CoordinateRecord& s = source.records[pairs[k].first];
    const CoordinateRecord& t = target.records[pairs[k].second];
    m.ids.push_back(s.id);
    m.source.col(k) = s.coords;
    m.target.col(k) = t.coords;
    m.source_covariance.push_back(s.covariance);
    m.target_covariance.push_back(t.covariance);
    m.source_line.push_back(s.line);
    m.target_line.push_back(t.line);
  }
  return m;
}

}  // namespace georient
