// georient: the coordinate-file reader; see coordinate_file.hpp for the format.
#include "georient/coordinate_file.hpp"

#include <GeographicLib/DMS.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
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

std::string parse_number(std::string_view s, double& out);

// "461594,3437": one ',' between digits and otherwise a number; what a European export writes.
bool is_decimal_comma_number(std::string_view s) {
  const size_t c = s.find(',');
  if (c == std::string_view::npos || c == 0 || c + 1 >= s.size() ||
      s.find_first_of(",.", c + 1) != std::string_view::npos ||
      s.substr(0, c).find('.') != std::string_view::npos ||
      !std::isdigit(static_cast<unsigned char>(s[c - 1])) ||
      !std::isdigit(static_cast<unsigned char>(s[c + 1]))) {
    return false;
  }
  std::string t(s);
  t[c] = '.';
  double v;
  return parse_number(t, v).empty();
}

// Appended to errors that a decimal comma in a ','-delimited file causes.
const char* const kCommaFileHint =
    " (decimal comma? In a ','-delimited file 461594,3437 is two fields: write ';' between the "
    "fields, then decimal commas are read)";

// Chooses the delimiter from the first content line: ';' over ',' over tab over blanks, looking
// only outside quoted fields (a '"' opens a quote only at the start of a field). With decimal
// commas (--decimal-comma) blanks come before ',': a blank between two non-blank characters
// other than ',' separates fields ("P1 1,5 2,5 3,5"), while "P1, 1, 2, 3" stays ','-delimited.
char detect_delimiter(const std::string& line, bool comma_is_decimal) {
  bool semicolon = false, comma = false, tab = false, in_quote = false, field_start = true;
  bool separating_blank = false;
  char before_blank = 0;  // the last non-blank character before the current run of blanks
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
    if (!is_blank(c)) {
      if (i > 0 && is_blank(line[i - 1]) && before_blank != 0 && before_blank != ',' && c != ',') {
        separating_blank = true;
      }
      before_blank = c;
    }
    field_start = c == ',' || c == ';' || is_blank(c);
  }
  if (comma_is_decimal && comma && !semicolon && (tab || separating_blank)) {
    return tab ? '\t' : ' ';
  }
  return semicolon ? ';' : comma ? ',' : tab ? '\t' : ' ';
}

// Splits one line (comment included, line end removed) into fields with delimiter `delim`
// (' ' = runs of blanks). Returns no fields for a blank or comment-only line.
std::vector<Field> tokenize(const std::string& line, char delim, int detected_line,
                            bool comma_is_decimal, bool tab_hint) {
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
      const bool other = (c == ';' && delim != ';') ||
                         (c == ',' && delim != ',' && delim != ';' && !comma_is_decimal) ||
                         (c == '\t' && !ws && delim != '\t');
      if (other) {
        // A tab or blank file with decimal commas is detected as ','-delimited: say so.
        const bool decimal =
            (c == ',' && is_decimal_comma_number(f.text)) || (c == '\t' && tab_hint);
        throw LineError{"mixed delimiters: " + delimiter_name(c) + " in " + quote_field(f) +
                        mixed_suffix +
                        (decimal ? " (decimal comma? --decimal-comma reads them)" : "")};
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

bool looks_numeric(std::string_view s, bool comma_allowed) {
  double v;
  const std::string cause = parse_number(s, v);
  return cause.empty() || cause == "out of the range of a double" ||
         cause == "not a finite number" || (comma_allowed && is_decimal_comma_number(s));
}

// The decimal separator of a file: a decimal comma is possible in a ';'-file or when forced; the
// first number that shows a separator fixes it for the whole file.
struct NumberStyle {
  char delimiter = ',';
  bool comma_allowed = false;
  bool forced = false;
  enum Separator { kUnknown, kPoint, kComma } separator = kUnknown;
  int separator_line = 0;  // where it was fixed (0: by --decimal-comma)
  int line = 0;            // the line being read
};

// "decimal point, but line 3 has a decimal comma (...)".
std::string separator_conflict(const NumberStyle& ns, const char* found, const char* fixed) {
  if (ns.separator_line == 0) {
    return std::string(found) + " in a file read with --decimal-comma";
  }
  return std::string(found) + ", but line " + std::to_string(ns.separator_line) + " has a " +
         fixed + " (a file uses one decimal separator)";
}

// A number with the file's decimal separator; returns "" or the cause of failure.
std::string parse_decimal(std::string_view text, NumberStyle& ns, double& out) {
  const bool has_comma = text.find(',') != std::string_view::npos;
  if (!has_comma) {
    const std::string cause = parse_number(text, out);
    if (cause.empty() && ns.comma_allowed && text.find('.') != std::string_view::npos) {
      if (ns.separator == NumberStyle::kComma) {
        return separator_conflict(ns, "decimal point", "decimal comma");
      }
      if (ns.separator == NumberStyle::kUnknown) {
        ns.separator = NumberStyle::kPoint;
        ns.separator_line = ns.line;
      }
    } else if (cause == "not a number" && ns.delimiter == ',' &&
               text.find_first_of(" \t") != std::string_view::npos) {
      return cause + kCommaFileHint;
    }
    return cause;
  }
  if (!is_decimal_comma_number(text)) return "not a number";
  if (!ns.comma_allowed) return std::string("not a number") + kCommaFileHint;
  if (ns.separator == NumberStyle::kPoint) {
    return separator_conflict(ns, "decimal comma", "decimal point");
  }
  std::string t(text);
  t[t.find(',')] = '.';
  const std::string cause = parse_number(t, out);
  if (cause.empty() && ns.separator == NumberStyle::kUnknown) {
    ns.separator = NumberStyle::kComma;
    ns.separator_line = ns.line;
  }
  return cause;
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
double parse_angle(const Field& f, int slot, NumberStyle& ns) {
  double v = 0.0;
  const std::string cause = parse_decimal(f.text, ns, v);
  if (cause.empty()) {
    // fall through to the range checks
  } else if (cause.rfind("not a number", 0) != 0) {
    field_error(f, cause);
  } else {
    GeographicLib::DMS::flag ind = GeographicLib::DMS::NONE;
    try {
      std::string text = f.text;  // 47:22:14,5 with a decimal comma
      if (ns.comma_allowed && ns.separator != NumberStyle::kPoint) {
        std::replace(text.begin(), text.end(), ',', '.');
      }
      v = decode_dms(text, ind);
    } catch (const std::exception& e) {
      field_error(f, std::string("not a number or DMS angle (") + e.what() + ")" +
                         (cause.size() > 12 ? kCommaFileHint : ""));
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

double parse_value(const Field& f, NumberStyle& ns) {
  double v = 0.0;
  const std::string cause = parse_decimal(f.text, ns, v);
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
enum class Role { kId, kCoord, kSigma, kSigmaAxis, kCorrelation, kDescription, kSkip };
struct ColumnRole {
  Role role = Role::kId;
  int a = 0, b = 0;  // slot(s)
};

struct FrameNames {
  std::vector<std::string> coord[3];    // names of the coordinate columns, canonical first
  std::vector<std::string> letters[3];  // axis letters for sigma/correlation names
};

FrameNames frame_names(const Frame& frame) {
  const std::vector<std::string> height = {"h",   "height",   "u",    "up",        "z",
                                           "alt", "altitude", "ellh", "elevation", "elev"};
  switch (frame.kind) {
    case FrameKind::kEcef:
      return {{{"x"}, {"y"}, {"z"}}, {{"x"}, {"y"}, {"z"}}};
    case FrameKind::kLocal:
      return {{{"x", "e", "east", "easting"},
               {"y", "n", "north", "northing"},
               {"z", "h", "height", "u", "up", "alt", "altitude", "ellh", "elevation", "elev"}},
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

const char* const kDescriptionNames[] = {
    "code",   "desc",    "descr",   "description", "feature", "feature_code", "featurecode",
    "remark", "remarks", "comment", "comments",    "note",    "notes",        "layer"};

std::map<std::string, ColumnRole> header_vocabulary(const Frame& frame) {
  std::map<std::string, ColumnRole> v;
  for (const char* id : {"id", "name", "label", "point", "pt", "point_id", "pointid", "station"}) {
    v[id] = {Role::kId, 0, 0};
  }
  for (const char* d : kDescriptionNames) v[d] = {Role::kDescription, 0, 0};
  v["skip"] = {Role::kSkip, 0, 0};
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

// A column name as matched: lower case, trimmed, runs of blanks and '-' as one '_'.
std::string normalise_name(std::string_view s) {
  std::string out;
  bool pending = false;
  for (char c : s) {
    if (is_blank(c) || c == '-') {
      pending = !out.empty();
      continue;
    }
    if (pending) out += '_';
    pending = false;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

// A unit named in a column name: a length or degrees.
struct Unit {
  bool angle = false;
  LengthUnit length = LengthUnit::kMetre;
  std::string text;
};

std::optional<Unit> parse_unit(const std::string& text) {
  if (text == "deg" || text == "degree" || text == "degrees" || text == "\xc2\xb0") {
    return Unit{true, LengthUnit::kMetre, text};
  }
  if (const auto l = length_unit_from_name(text)) return Unit{false, *l, text};
  return std::nullopt;
}

// A normalised name split into its base and its unit ("easting_[m]", "height(ft)", "sx_mm").
struct SplitName {
  std::string base;
  std::optional<std::string> unit;  // as written, normalised; set when a unit was given
};

SplitName split_unit(const std::string& name, const std::map<std::string, ColumnRole>& vocabulary) {
  if (!name.empty() && (name.back() == ']' || name.back() == ')')) {
    const size_t open = name.rfind(name.back() == ']' ? '[' : '(');
    if (open != std::string::npos && open > 0) {
      std::string base = name.substr(0, open), unit = name.substr(open + 1, name.size() - open - 2);
      while (!base.empty() && base.back() == '_') base.pop_back();
      while (!unit.empty() && unit.front() == '_') unit.erase(0, 1);
      while (!unit.empty() && unit.back() == '_') unit.pop_back();
      return {base, unit};
    }
  }
  if (vocabulary.count(name) == 0) {
    const size_t u = name.rfind('_');
    if (u != std::string::npos && u > 0 && vocabulary.count(name.substr(0, u)) &&
        parse_unit(name.substr(u + 1))) {
      return {name.substr(0, u), name.substr(u + 1)};
    }
  }
  return {name, std::nullopt};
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
  double sigma_factor = 1.0;   // file sigma unit -> coordinate unit
  double sigma_axis_factor[3] = {1.0, 1.0, 1.0};
  std::vector<int> descriptions;  // carried text columns
  size_t num_fields = 4;
  bool optional_last = false;    // the last column (description or skip) may be missing
  bool last_takes_rest = false;  // a last description column takes the rest of a blank-split line
  SigmaLayout sigma_layout = SigmaLayout::kNone;
};

std::string frame_kind_name(const Frame& frame) {
  const std::string s = to_string(frame);
  return s.substr(0, s.find(':'));
}

// The canonical names of the PNEZ letters in a frame: north, east, height.
void letter_names(const Frame& frame, const std::string& spec, std::string& north,
                  std::string& east) {
  switch (frame.kind) {
    case FrameKind::kGeodetic:
      north = "lat";
      east = "lon";
      return;
    case FrameKind::kEcef:
      throw LineError{"--columns \"" + spec +
                      "\": N and E (north, east) do not name ecef coordinates; name the columns, "
                      "e.g. --columns id,x,y,z"};
    default:
      north = "n";
      east = "e";
  }
}

// The column names of a --columns value, as header fields (column = item number).
std::vector<Field> column_spec_fields(const std::string& spec_in, const Frame& frame) {
  std::string spec = spec_in;
  while (!spec.empty() && is_blank(spec.back())) spec.pop_back();
  while (!spec.empty() && is_blank(spec.front())) spec.erase(0, 1);
  if (spec.empty()) throw LineError{"--columns: empty column list"};
  std::vector<Field> out;
  if (spec.find(',') == std::string::npos) {
    bool alpha = true;
    for (char c : spec) alpha &= std::isalpha(static_cast<unsigned char>(c)) != 0;
    if (alpha && spec.size() >= 2 && spec.size() <= 16) {
      std::string north, east;
      for (size_t i = 0; i < spec.size(); ++i) {
        const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(spec[i])));
        std::string name;
        switch (c) {
          case 'P':
            name = "id";
            break;
          case 'N':
          case 'E':
            if (north.empty()) letter_names(frame, spec, north, east);
            name = c == 'N' ? north : east;
            break;
          case 'Z':
            name = "h";
            break;
          case 'D':
            name = "description";
            break;
          default:
            throw LineError{"--columns \"" + spec + "\": letter " + std::string(1, spec[i]) +
                            " is not one of P (point id), N (north), E (east), Z (height), D "
                            "(description); or give comma-separated names, e.g. id,x,y,z,skip"};
        }
        out.push_back({name, static_cast<int>(i) + 1});
      }
      return out;
    }
  }
  size_t start = 0;
  for (;;) {
    const size_t comma = spec.find(',', start);
    std::string item =
        spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    while (!item.empty() && is_blank(item.back())) item.pop_back();
    while (!item.empty() && is_blank(item.front())) item.erase(0, 1);
    if (item.empty()) {
      throw LineError{"--columns \"" + spec + "\": item " + std::to_string(out.size() + 1) +
                      " is empty"};
    }
    out.push_back({item, static_cast<int>(out.size()) + 1});
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// The layout named by header fields or by --columns (`spec` non-empty): roles, units, checks.
Layout named_layout(const std::vector<Field>& fields, const Frame& frame, const ReadOptions& opt,
                    const std::string& spec, CoordinateFormat& format) {
  const std::map<std::string, ColumnRole> vocabulary = header_vocabulary(frame);
  const FrameNames names = frame_names(frame);
  std::set<std::string> ignored;
  if (spec.empty()) {
    for (const std::string& n : opt.ignore_columns) ignored.insert(normalise_name(n));
  }
  auto err = [&](size_t i, const std::string& cause) {
    if (spec.empty()) return LineError{quote_field(fields[i]) + ": " + cause};
    return LineError{"--columns \"" + spec + "\": item " + std::to_string(fields[i].column) +
                     " (\"" + fields[i].text + "\"): " + cause};
  };
  Layout l;
  l.id = -1;
  for (int& c : l.coord) c = -1;
  l.num_fields = fields.size();
  std::map<std::string, int> seen;  // canonical role key -> field index
  std::optional<Unit> coord_unit[3], sigma_unit, axis_unit[3];
  std::vector<std::string> description_names;
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string norm = normalise_name(fields[i].text);
    const SplitName name = split_unit(norm, vocabulary);
    auto it = vocabulary.find(name.base);
    if (it == vocabulary.end()) {
      if (ignored.count(norm) || ignored.count(name.base)) {
        continue;  // read as ignored, as --ignore-columns says
      }
      std::string expected = "id, " + names.coord[0][0] + ", " + names.coord[1][0] + ", " +
                             names.coord[2][0] + ", sigma, s" + names.letters[0][0] + ", s" +
                             names.letters[1][0] + ", s" + names.letters[2][0] + ", r" +
                             names.letters[0][0] + names.letters[1][0] + ", code, ...";
      const std::set<std::string> geodetic_names = {"lat",       "latitude", "lon",   "long",
                                                    "longitude", "phi",      "lambda"};
      if (frame.kind == FrameKind::kLocal && geodetic_names.count(name.base)) {
        throw err(i,
                  "a latitude or longitude column, but the file is read in a local frame: it "
                  "looks like geodetic: use --control-frame geodetic (or --model-frame "
                  "geodetic)");
      }
      throw err(i,
                "unknown column name for a " + frame_kind_name(frame) + " frame (expected " +
                    expected + ")" +
                    (spec.empty() ? "; the line was read as a header since its fields 2-4 are not "
                                    "numbers (--ignore-columns NAME ignores a column)"
                                  : ", or skip"));
    }
    const ColumnRole r = it->second;
    std::optional<Unit> unit;
    if (name.unit) {
      unit = parse_unit(*name.unit);
      if (!unit) {
        throw err(i, "unknown unit \"" + *name.unit + "\" (mm, cm, m, ft, usft; deg for angles)");
      }
      if (r.role != Role::kCoord && r.role != Role::kSigma && r.role != Role::kSigmaAxis) {
        throw err(i, "a unit on a column without a length (only coordinates and sigmas have one)");
      }
      if (unit->angle &&
          !(r.role == Role::kCoord && frame.kind == FrameKind::kGeodetic && r.a < 2)) {
        throw err(i,
                  "unit " + unit->text + " for a length (degrees are for latitude and longitude)");
      }
    }
    if (r.role != Role::kDescription && r.role != Role::kSkip) {
      const std::string key = std::to_string(static_cast<int>(r.role)) + ":" + std::to_string(r.a) +
                              std::to_string(r.b);
      auto dup = seen.find(key);
      if (dup != seen.end()) {
        throw err(i, "same meaning as " + std::string(spec.empty() ? "column " : "item ") +
                         std::to_string(fields[dup->second].column) + " (\"" +
                         fields[dup->second].text + "\")");
      }
      seen[key] = static_cast<int>(i);
    }
    const int idx = static_cast<int>(i);
    switch (r.role) {
      case Role::kId:
        l.id = idx;
        break;
      case Role::kCoord:
        l.coord[r.a] = idx;
        coord_unit[r.a] = unit;
        if (unit && !unit->angle && frame.kind == FrameKind::kGeodetic && r.a < 2) {
          throw err(i, "unit " + unit->text + ", but latitude and longitude are angles (deg)");
        }
        if (unit && !unit->angle && frame.kind != FrameKind::kLocal &&
            unit->length != LengthUnit::kMetre) {
          throw err(i,
                    "unit " + unit->text + ", but " + frame_kind_name(frame) +
                        " coordinates are metres (georient does not convert coordinates: convert "
                        "the file, or read it in a local frame)");
        }
        break;
      case Role::kSigma:
        l.sigma = idx;
        sigma_unit = unit;
        break;
      case Role::kSigmaAxis:
        l.sigma_axis[r.a] = idx;
        axis_unit[r.a] = unit;
        break;
      case Role::kCorrelation:
        l.corr[correlation_index(r.a, r.b)] = idx;
        break;
      case Role::kDescription:
        l.descriptions.push_back(idx);
        description_names.push_back(spec.empty() ? fields[i].text : "description");
        break;
      case Role::kSkip:
        break;
    }
  }
  if (l.id < 0) {
    throw LineError{std::string(spec.empty() ? "header" : "--columns \"" + spec + "\"") +
                    " has no id column (id, name, label, point or pt" +
                    (spec.empty() ? "" : "; P in the letter form") + ")"};
  }
  for (int k = 0; k < 3; ++k) {
    if (l.coord[k] < 0) {
      std::string alts;
      for (const std::string& n : names.coord[k]) alts += (alts.empty() ? "" : "|") + n;
      throw LineError{std::string(spec.empty() ? "header" : "--columns \"" + spec + "\"") +
                      " has no column for coordinate " + std::to_string(k + 1) + " (" + alts + ")"};
    }
  }
  const int num_axis = (l.sigma_axis[0] >= 0) + (l.sigma_axis[1] >= 0) + (l.sigma_axis[2] >= 0);
  const int num_corr = (l.corr[0] >= 0) + (l.corr[1] >= 0) + (l.corr[2] >= 0);
  const std::string what = spec.empty() ? "header" : "--columns";
  if (l.sigma >= 0 && (num_axis > 0 || num_corr > 0)) {
    throw LineError{what + " has both an isotropic sigma and per-axis sigmas or correlations"};
  }
  if (num_axis != 0 && num_axis != 3) {
    throw LineError{what + " has " + std::to_string(num_axis) +
                    " of the 3 per-axis sigmas; give all three"};
  }
  if (num_corr != 0 && (num_corr != 3 || num_axis != 3)) {
    throw LineError{what + " has " + std::to_string(num_corr) +
                    " correlations; correlations need all 3 per-axis sigmas and all 3 of r12 r13 "
                    "r23"};
  }
  l.sigma_layout = l.sigma >= 0    ? SigmaLayout::kIsotropic
                   : num_corr == 3 ? SigmaLayout::kFull
                   : num_axis == 3 ? SigmaLayout::kPerAxis
                                   : SigmaLayout::kNone;
  // The coordinate unit: metres in Earth-tied frames; in a local frame what the file states.
  std::optional<LengthUnit> unit = opt.coordinate_unit;
  int unit_column = -1;
  if (frame.kind == FrameKind::kLocal) {
    for (int k = 0; k < 3; ++k) {
      if (!coord_unit[k]) continue;
      if (unit && *unit != coord_unit[k]->length) {
        throw err(
            static_cast<size_t>(l.coord[k]),
            "unit " + coord_unit[k]->text + " disagrees with " +
                (unit_column < 0 ? std::string("the stated coordinate unit ")
                                 : "column " + std::to_string(fields[unit_column].column) + "'s ") +
                length_unit_name(*unit));
      }
      unit = coord_unit[k]->length;
      unit_column = l.coord[k];
    }
  } else {
    unit = LengthUnit::kMetre;
  }
  format.coordinate_unit = unit;
  format.description_names = description_names;
  // Sigmas: geodetic ones are metres along (n, e, u); others in the coordinate unit.
  const std::optional<LengthUnit> sigma_target =
      frame.kind == FrameKind::kGeodetic ? std::optional<LengthUnit>(LengthUnit::kMetre) : unit;
  auto factor = [&](int index, const std::optional<Unit>& stated) {
    std::optional<LengthUnit> from;
    std::string origin;
    if (stated) {
      from = stated->length;
      origin = "sigmas in " + stated->text;
    } else if (opt.sigma_unit) {
      from = opt.sigma_unit;
      origin = std::string("--sigma-unit ") + length_unit_name(*opt.sigma_unit);
    }
    if (!from) return 1.0;
    if (!sigma_target) {
      throw err(static_cast<size_t>(index),
                origin +
                    ", but the unit of the local coordinates is not stated (name it in a "
                    "coordinate column, e.g. \"x [m]\")");
    }
    return metres_per(*from) / metres_per(*sigma_target);
  };
  if (l.sigma >= 0) l.sigma_factor = factor(l.sigma, sigma_unit);
  for (int k = 0; k < 3; ++k) {
    if (l.sigma_axis[k] >= 0) l.sigma_axis_factor[k] = factor(l.sigma_axis[k], axis_unit[k]);
  }
  // A trailing description (or skipped) column may be missing, as total stations write them.
  const int last = static_cast<int>(fields.size()) - 1;
  const bool last_free = l.id != last && l.coord[0] != last && l.coord[1] != last &&
                         l.coord[2] != last && l.sigma != last && l.sigma_axis[0] != last &&
                         l.sigma_axis[1] != last && l.sigma_axis[2] != last && l.corr[0] != last &&
                         l.corr[1] != last && l.corr[2] != last;
  if (last_free) {
    l.optional_last = true;
    l.last_takes_rest = !l.descriptions.empty() && l.descriptions.back() == last;
  }
  return l;
}

double parse_sigma(const Field& f, NumberStyle& ns) {
  const double s = parse_value(f, ns);
  if (!(s > 0.0)) field_error(f, "standard deviation must be positive");
  return s;
}

CoordinateRecord parse_record(const std::vector<Field>& fields, const Layout& l, const Frame& frame,
                              int line_no, NumberStyle& ns, bool keep_descriptions) {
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
        (frame.kind == FrameKind::kGeodetic && k < 2) ? parse_angle(f, k, ns) : parse_value(f, ns);
  }
  if (keep_descriptions) {
    for (int d : l.descriptions) {
      rec.descriptions.push_back(static_cast<size_t>(d) < fields.size() ? fields[d].text : "");
    }
  }
  Eigen::Vector3d sig;
  switch (l.sigma_layout) {
    case SigmaLayout::kNone:
      return rec;
    case SigmaLayout::kIsotropic: {
      const double s = parse_sigma(fields[l.sigma], ns) * l.sigma_factor;
      rec.covariance = Eigen::Matrix3d::Identity() * (s * s);
      return rec;
    }
    case SigmaLayout::kPerAxis:
    case SigmaLayout::kFull:
      for (int k = 0; k < 3; ++k) {
        sig[k] = parse_sigma(fields[l.sigma_axis[k]], ns) * l.sigma_axis_factor[k];
      }
      break;
  }
  Eigen::Matrix3d corr = Eigen::Matrix3d::Identity();
  if (l.sigma_layout == SigmaLayout::kFull) {
    const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (int k = 0; k < 3; ++k) {
      const Field& f = fields[l.corr[k]];
      const double r = parse_value(f, ns);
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

// More fields than expected in a ','-file, all integers after the id: most likely numbers such as
// 461594,3437 split at their decimal comma.
bool split_decimal_commas(const std::vector<Field>& fields, size_t expected, char delimiter) {
  if (delimiter != ',' || fields.size() <= expected) return false;
  for (size_t k = 1; k < fields.size(); ++k) {
    const std::string& t = fields[k].text;
    if (t.empty() || t.find_first_not_of("+-0123456789") != std::string::npos) return false;
  }
  return true;
}

// Header fields of a blank-delimited file: "Easting [m]" was split at the blank; join a
// bracketed unit to the name before it.
std::vector<Field> join_units(const std::vector<Field>& fields) {
  std::vector<Field> out;
  for (const Field& f : fields) {
    const bool unit = !out.empty() && f.text.size() >= 2 &&
                      ((f.text.front() == '[' && f.text.back() == ']') ||
                       (f.text.front() == '(' && f.text.back() == ')'));
    if (unit) {
      out.back().text += " " + f.text;
    } else {
      out.push_back(f);
      out.back().column = static_cast<int>(out.size());
    }
  }
  return out;
}

// A set of 64-bit id hashes (a multiset: equal hashes of distinct ids are both kept), open
// addressing with linear probing, at most 70 % full.
class IdHashes {
 public:
  // Inserts h; true when h was already present (the ids may or may not be equal).
  bool insert(std::uint64_t h) {
    if (h == 0) h = 1;  // 0 marks an empty slot
    if ((count_ + 1) * 10 > slots_.size() * 7) grow();
    const std::size_t mask = slots_.size() - 1;
    std::size_t i = static_cast<std::size_t>(h) & mask;
    bool found = false;
    while (slots_[i] != 0) {
      found |= slots_[i] == h;
      i = (i + 1) & mask;
    }
    slots_[i] = h;
    ++count_;
    return found;
  }

 private:
  void grow() {
    std::vector<std::uint64_t> old(std::max<std::size_t>(1024, slots_.size() * 2), 0);
    old.swap(slots_);
    const std::size_t mask = slots_.size() - 1;
    for (std::uint64_t h : old) {
      if (h == 0) continue;
      std::size_t i = static_cast<std::size_t>(h) & mask;
      while (slots_[i] != 0) i = (i + 1) & mask;
      slots_[i] = h;
    }
  }
  std::vector<std::uint64_t> slots_;
  std::size_t count_ = 0;
};

}  // namespace

namespace {

// Canonical names first (what reports print); kUnknown has none to read: it is never a choice.
constexpr NameEntry<LengthUnit> kLengthUnitNames[] = {
    {LengthUnit::kMillimetre, "mm"},
    {LengthUnit::kCentimetre, "cm"},
    {LengthUnit::kMetre, "m"},
    {LengthUnit::kFoot, "ft"},
    {LengthUnit::kUsSurveyFoot, "usft"},
    {LengthUnit::kMillimetre, "millimetre"},
    {LengthUnit::kMillimetre, "millimeter"},
    {LengthUnit::kMillimetre, "millimetres"},
    {LengthUnit::kMillimetre, "millimeters"},
    {LengthUnit::kCentimetre, "centimetre"},
    {LengthUnit::kCentimetre, "centimeter"},
    {LengthUnit::kCentimetre, "centimetres"},
    {LengthUnit::kCentimetre, "centimeters"},
    {LengthUnit::kMetre, "metre"},
    {LengthUnit::kMetre, "meter"},
    {LengthUnit::kMetre, "metres"},
    {LengthUnit::kMetre, "meters"},
    {LengthUnit::kFoot, "foot"},
    {LengthUnit::kFoot, "feet"},
    {LengthUnit::kFoot, "intl_ft"},
    {LengthUnit::kUsSurveyFoot, "us_ft"},
    {LengthUnit::kUsSurveyFoot, "survey_ft"},
    {LengthUnit::kUsSurveyFoot, "us_survey_foot"},
    {LengthUnit::kUsSurveyFoot, "us_survey_feet"},
    {LengthUnit::kUsSurveyFoot, "sft"},
};

}  // namespace

EnumNames<LengthUnit> length_unit_names() { return names(kLengthUnitNames); }

std::optional<LengthUnit> length_unit_from_name(std::string_view name) {
  return length_unit_names().from_name(normalise_name(name));
}

const char* length_unit_name(LengthUnit unit) {
  return unit == LengthUnit::kUnknown ? "units" : length_unit_names().name(unit);
}

double metres_per(LengthUnit unit) {
  switch (unit) {
    case LengthUnit::kUnknown:
      throw Error("metres_per: the length unit is not known");
    case LengthUnit::kMillimetre:
      return 0.001;
    case LengthUnit::kCentimetre:
      return 0.01;
    case LengthUnit::kMetre:
      return 1.0;
    case LengthUnit::kFoot:
      return 0.3048;
    case LengthUnit::kUsSurveyFoot:
      return 1200.0 / 3937.0;
  }
  return 1.0;
}

void check_column_spec(const std::string& columns, const Frame& frame) {
  try {
    CoordinateFormat format;
    named_layout(column_spec_fields(columns, frame), frame, ReadOptions{}, columns, format);
  } catch (const LineError& e) {
    throw Error(e.message);
  }
}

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

struct CoordinateReader::Impl {
  std::unique_ptr<std::ifstream> owned;
  std::istream* in = nullptr;
  std::string name;
  Frame frame;
  ReadOptions options;
  std::string reread_path;  // non-empty: ids kept as hashes, confirmed by re-reading this file
  bool check_duplicates = true;
  std::unordered_map<std::string, int> id_line;
  IdHashes hashes;
  CoordinateFormat format;
  Layout layout;
  bool layout_known = false;
  bool spec_layout = false;
  NumberStyle ns;
  std::string line;
  int line_no = 0;
  int first_content_line = 0;  // where the delimiter was detected
  int header_line = 0;
  int first_record_line = 0;
  bool any_line = false;
  bool finished = false;
  std::size_t records = 0;

  void init() {
    if (!options.columns.empty()) {
      try {
        layout = named_layout(column_spec_fields(options.columns, frame), frame, options,
                              options.columns, format);
      } catch (const LineError& e) {
        throw Error(name + ": " + e.message);
      }
      layout_known = spec_layout = true;
    }
  }
  bool next(CoordinateRecord& rec);
  void check_duplicate(const CoordinateRecord& rec);
};

CoordinateReader::CoordinateReader(const std::string& path, const Frame& frame,
                                   const ReadOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": cannot open: is a directory");
  impl_->owned = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*impl_->owned) throw Error(path + ": cannot open: " + std::strerror(errno));
  impl_->in = impl_->owned.get();
  impl_->name = path;
  impl_->frame = frame;
  impl_->options = options;
  if (std::filesystem::is_regular_file(path, ec)) impl_->reread_path = path;
  impl_->init();
}

CoordinateReader::CoordinateReader(std::istream& in, const std::string& display_name,
                                   const Frame& frame, const ReadOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->in = &in;
  impl_->name = display_name;
  impl_->frame = frame;
  impl_->options = options;
  impl_->init();
}

CoordinateReader::~CoordinateReader() = default;

bool CoordinateReader::next(CoordinateRecord& record) { return impl_->next(record); }
const CoordinateFormat& CoordinateReader::format() const { return impl_->format; }
const std::string& CoordinateReader::name() const { return impl_->name; }
const Frame& CoordinateReader::frame() const { return impl_->frame; }

void CoordinateReader::Impl::check_duplicate(const CoordinateRecord& rec) {
  if (!check_duplicates) return;
  int first = 0;
  if (reread_path.empty()) {
    auto [it, inserted] = id_line.emplace(rec.id, rec.line);
    if (inserted) return;
    first = it->second;
  } else {
    if (!hashes.insert(std::hash<std::string_view>{}(rec.id))) return;
    // Equal hashes: read the file again up to this line to compare the ids themselves.
    std::ifstream again(reread_path, std::ios::binary);
    if (!again) {
      throw Error(name + ": cannot re-open to check for a duplicate id: " + std::strerror(errno));
    }
    ReadOptions o = options;
    o.keep_descriptions = false;
    CoordinateReader earlier(again, name, frame, o);
    earlier.impl_->check_duplicates = false;
    CoordinateRecord r;
    while (earlier.next(r) && r.line < rec.line) {
      if (r.id == rec.id) {
        first = r.line;
        break;
      }
    }
    if (first == 0) return;  // distinct ids with equal hashes
  }
  throw LineError{"duplicate point id \"" + rec.id + "\" (first on line " + std::to_string(first) +
                  ")"};
}

bool CoordinateReader::Impl::next(CoordinateRecord& rec) {
  if (finished) return false;
  std::streambuf* sb = in->rdbuf();
  if (sb == nullptr) throw Error(name + ": cannot read");
  bool too_long = false;
  while (read_line(*sb, line, too_long)) {
    ++line_no;
    ns.line = line_no;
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
      bool first_line = false;
      if (first_content_line == 0) {
        // Skip blank and comment lines before detecting the delimiter on real content.
        const size_t first = line.find_first_not_of(" \t\r\v\f");
        if (first == std::string::npos || line[first] == '#') continue;
        format.delimiter = detect_delimiter(line, options.decimal_comma);
        first_content_line = line_no;
        first_line = true;
        ns.delimiter = format.delimiter;
        // --decimal-comma cannot apply to a ','-delimited file (solve's other file, often):
        // it is read with decimal points, and a split decimal comma there fails the column count.
        ns.comma_allowed =
            (options.decimal_comma && format.delimiter != ',') || format.delimiter == ';';
        if (options.decimal_comma && format.delimiter != ',') {
          ns.forced = true;
          ns.separator = NumberStyle::kComma;
          ns.separator_line = 0;
        }
      }
      const bool ws = format.delimiter == ' ';
      // A tab on the line where ',' was detected: a tab file with decimal commas, most likely.
      const bool tab_hint = line_no == first_content_line && format.delimiter == ',';
      std::vector<Field> fields =
          tokenize(line, format.delimiter, first_content_line, ns.forced, tab_hint);
      if (fields.empty()) continue;
      if (first_line && spec_layout) {
        // A header line in a file read with --columns: its coordinate fields are no numbers.
        bool header = true;
        for (int k = 0; k < 3; ++k) {
          const size_t c = static_cast<size_t>(layout.coord[k]);
          if (c < fields.size() && looks_numeric(fields[c].text, ns.comma_allowed)) header = false;
        }
        if (header) {
          throw LineError{"this looks like a header line (column " +
                          std::to_string(layout.coord[0] + 1) + " is \"" +
                          (static_cast<size_t>(layout.coord[0]) < fields.size()
                               ? fields[layout.coord[0]].text
                               : std::string()) +
                          "\"), but --columns describes files without one: drop --columns (the "
                          "header names the columns) or the header line"};
        }
      }
      if (!layout_known) {
        // Header: none of the fields 2..4 reads as a value.
        bool header = fields.size() >= 2;
        for (size_t k = 1; k < std::min<size_t>(fields.size(), 4); ++k) {
          bool value = looks_numeric(fields[k].text, ns.comma_allowed);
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
          layout = named_layout(ws ? join_units(fields) : fields, frame, options, "", format);
          format.has_header = true;
          header_line = line_no;
          continue;
        }
        if (fields.size() != 4) {
          const bool split_numbers = split_decimal_commas(fields, 4, format.delimiter);
          if (fields.size() < 4) {
            throw LineError{std::to_string(fields.size()) + " columns, expected 4 (id c1 c2 c3)"};
          }
          throw LineError{std::to_string(fields.size()) +
                          " columns and no header: name the columns with a header line (e.g. "
                          "id,x,y,z,sigma) or --columns (e.g. PNEZD, id,x,y,z,skip); a file "
                          "without either has exactly id c1 c2 c3" +
                          (split_numbers ? kCommaFileHint : "")};
        }
        layout = Layout{};
        format.coordinate_unit = frame.kind == FrameKind::kLocal
                                     ? options.coordinate_unit
                                     : std::optional<LengthUnit>(LengthUnit::kMetre);
      }
      if (fields.size() != layout.num_fields) {
        const bool short_ok = layout.optional_last && fields.size() + 1 == layout.num_fields;
        const bool long_ok = layout.last_takes_rest && ws && fields.size() > layout.num_fields;
        if (long_ok) {
          Field& last = fields[layout.num_fields - 1];
          for (size_t k = layout.num_fields; k < fields.size(); ++k) {
            last.text += " " + fields[k].text;
          }
          fields.resize(layout.num_fields);
        } else if (!short_ok) {
          const size_t expected = layout.num_fields;
          const bool split_numbers = split_decimal_commas(fields, expected, format.delimiter);
          std::string reference;
          if (spec_layout) {
            reference = " as --columns says";
          } else if (format.has_header) {
            reference = " as in the header (line " + std::to_string(header_line) + ")";
          } else {
            reference = " as on the first data line (line " +
                        std::to_string(records == 0 ? line_no : first_record_line) + ")";
          }
          throw LineError{std::to_string(fields.size()) + " columns, expected " +
                          std::to_string(expected) + reference +
                          (split_numbers ? kCommaFileHint : "")};
        }
      }
      rec = parse_record(fields, layout, frame, line_no, ns, options.keep_descriptions);
      check_duplicate(rec);
      if (records == 0) first_record_line = line_no;
      ++records;
      format.sigma_layout = layout.sigma_layout;
      format.decimal_comma = ns.separator == NumberStyle::kComma;
      return true;
    } catch (const LineError& e) {
      throw Error(where + e.message);
    }
  }
  if (in->bad()) throw Error(name + ":" + std::to_string(line_no) + ": read error");
  if (records == 0) {
    if (!any_line) throw Error(name + ": empty file, no data records");
    if (format.has_header) {
      throw Error(name + ":" + std::to_string(header_line) + ": header only, no data records");
    }
    throw Error(name + ": no data records (only blank or comment lines)");
  }
  finished = true;
  return false;
}

CoordinateFile read_coordinates(std::istream& in, const std::string& name, const Frame& frame,
                                const ReadOptions& options) {
  CoordinateReader reader(in, name, frame, options);
  CoordinateFile file;
  file.path = name;
  file.frame = frame;
  CoordinateRecord rec;
  while (reader.next(rec)) file.records.push_back(std::move(rec));
  file.format = reader.format();
  file.has_header = file.format.has_header;
  file.delimiter = file.format.delimiter;
  file.sigma_layout = file.format.sigma_layout;
  // An option that would change nothing is a mistake the user should hear about.
  if (options.sigma_unit && file.sigma_layout == SigmaLayout::kNone) {
    throw Error(name + ": --sigma-unit " + length_unit_name(*options.sigma_unit) +
                " was given, but the file has no sigma columns");
  }
  return file;
}

CoordinateFile read_coordinate_file(const std::string& path, const Frame& frame,
                                    const ReadOptions& options) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": cannot open: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
  return read_coordinates(in, path, frame, options);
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

std::vector<std::pair<std::string, std::string>> case_insensitive_pairs(
    const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::unordered_map<std::string, std::vector<size_t>> folded;
  for (size_t j = 0; j < b.size(); ++j) folded[lower_ascii(b[j])].push_back(j);
  std::vector<bool> used(b.size(), false);
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& id : a) {
    auto it = folded.find(lower_ascii(id));
    if (it == folded.end()) continue;
    for (size_t j : it->second) {
      if (used[j] || b[j] == id) continue;
      used[j] = true;
      out.emplace_back(id, b[j]);
      break;
    }
  }
  return out;
}

}  // namespace georient
