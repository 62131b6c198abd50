// Coordinate files: the fields of a line (delimiters, quotes), the numbers and angles in them,
// and the record they make.
#include "coordinate_file_internal.hpp"

#include <GeographicLib/DMS.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>

namespace georient::coordinate_file_internal {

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
  return text::parse_finite(t, v) == text::NumberError::kNone;
}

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
      const std::optional<size_t> closed = text::read_quoted(line, i, f.text);
      if (!closed) {
        throw LineError{"column " + std::to_string(f.column) + ": unterminated quoted field"};
      }
      size_t j = *closed;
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

bool looks_numeric(std::string_view s, bool comma_allowed) {
  double v;
  const text::NumberError e = text::parse_finite(s, v);
  return e == text::NumberError::kNone || e == text::NumberError::kOutOfRange ||
         e == text::NumberError::kNotFinite || (comma_allowed && is_decimal_comma_number(s));
}

// "decimal point, but line 3 has a decimal comma (...)".
std::string separator_conflict(const NumberStyle& ns, const char* found, const char* fixed) {
  if (ns.separator_line == 0) {
    return std::string(found) + " in a file read with --decimal-comma";
  }
  return std::string(found) + ", but line " + std::to_string(ns.separator_line) + " has a " +
         fixed + " (a file uses one decimal separator)";
}

std::string DecimalError::message() const {
  if (!conflict.empty()) return conflict;
  return std::string(text::number_error_name(number)) + (comma_hint ? kCommaFileHint : "");
}

// A number with the file's decimal separator; fixes the separator at the first one that shows it.
DecimalError parse_decimal(std::string_view text, NumberStyle& ns, double& out) {
  using text::NumberError;
  const bool has_comma = text.find(',') != std::string_view::npos;
  if (!has_comma) {
    const NumberError e = text::parse_finite(text, out);
    if (e == NumberError::kNone && ns.comma_allowed && text.find('.') != std::string_view::npos) {
      if (ns.separator == NumberStyle::kComma) {
        return {NumberError::kNone, separator_conflict(ns, "decimal point", "decimal comma"),
                false};
      }
      if (ns.separator == NumberStyle::kUnknown) {
        ns.separator = NumberStyle::kPoint;
        ns.separator_line = ns.line;
      }
    } else if (e == NumberError::kNotANumber && ns.delimiter == ',' &&
               text.find_first_of(" \t") != std::string_view::npos) {
      return {e, "", true};
    }
    return {e, "", false};
  }
  if (!is_decimal_comma_number(text)) return {NumberError::kNotANumber, "", false};
  if (!ns.comma_allowed) return {NumberError::kNotANumber, "", true};
  if (ns.separator == NumberStyle::kPoint) {
    return {NumberError::kNone, separator_conflict(ns, "decimal comma", "decimal point"), false};
  }
  std::string t(text);
  t[t.find(',')] = '.';
  const NumberError e = text::parse_finite(t, out);
  if (e == NumberError::kNone && ns.separator == NumberStyle::kUnknown) {
    ns.separator = NumberStyle::kComma;
    ns.separator_line = ns.line;
  }
  return {e, "", false};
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
  const DecimalError cause = parse_decimal(f.text, ns, v);
  if (cause.ok()) {
    // fall through to the range checks
  } else if (!cause.conflict.empty() || cause.number != text::NumberError::kNotANumber) {
    field_error(f, cause.message());  // a number, but not a good one: no DMS either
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
                         (cause.comma_hint ? kCommaFileHint : ""));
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
  const DecimalError cause = parse_decimal(f.text, ns, v);
  if (!cause.ok()) field_error(f, cause.message());
  return v;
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
  const size_t bad = text::invalid_utf8_at(rec.id);
  if (bad != std::string::npos) {
    char hex[8];
    std::snprintf(hex, sizeof(hex), "0x%02X", static_cast<unsigned char>(rec.id[bad]));
    throw LineError{"column " + std::to_string(idf.column) +
                    ": point id is not valid UTF-8 (byte " + hex + " at offset " +
                    std::to_string(bad) + ")"};
  }
  if (l.type >= 0) {  // strict: an empty or unknown type is an error, never a default
    const Field& f = fields[l.type];
    const std::string name = text::lower(f.text);
    const auto use = point_use_from_name(name);
    const auto known = partial_point_from_name(name);
    if (!use && !known) {
      field_error(f, f.text.empty()
                         ? "empty point type (control, check, ignore, horizontal or height)"
                         : "unknown point type (control, check, ignore, horizontal or height)");
    }
    rec.use = use ? *use : PointUse::kControl;
    if (known) {
      if (frame.kind == FrameKind::kEcef) {
        field_error(f,
                    "a point known only horizontally or only in height needs a frame with a "
                    "height axis; ecef X, Y, Z each mix horizontal and height (give the "
                    "control as geodetic, utm or enu)");
      }
      rec.known = *known;
    }
  }
  const unsigned mask = known_mask(rec.known);
  for (int k = 0; k < 3; ++k) {
    const Field& f = fields[l.coord[k]];
    const bool known = (mask >> k) & 1u;
    if (f.text.empty()) {
      if (known) {
        field_error(f, rec.known == KnownComponents::kAll
                           ? "empty coordinate (a point known only horizontally or only in "
                             "height needs the type horizontal or height in a type column)"
                           : "empty coordinate, but the point type says it is known");
      }
      rec.coords[k] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    // An unknown coordinate that holds a number is checked as one, then not kept.
    const double v =
        (frame.kind == FrameKind::kGeodetic && k < 2) ? parse_angle(f, k, ns) : parse_value(f, ns);
    rec.coords[k] = known ? v : std::numeric_limits<double>::quiet_NaN();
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
        const Field& f = fields[l.sigma_axis[k]];
        sig[k] = ((mask >> k) & 1u) == 0 && f.text.empty()
                     ? 0.0  // placeholder, below
                     : parse_sigma(f, ns) * l.sigma_axis_factor[k];
      }
      break;
  }
  if (mask != 7u) {  // the unknown axes: a placeholder (largest known sigma), never used
    double largest = 0.0;
    for (int k = 0; k < 3; ++k) {
      if ((mask >> k) & 1u) largest = std::max(largest, sig[k]);
    }
    for (int k = 0; k < 3; ++k) {
      if (((mask >> k) & 1u) == 0) sig[k] = largest;
    }
  }
  Eigen::Matrix3d corr = Eigen::Matrix3d::Identity();
  if (l.sigma_layout == SigmaLayout::kFull) {
    const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (int k = 0; k < 3; ++k) {
      const Field& f = fields[l.corr[k]];
      const unsigned pair = (1u << pairs[k][0]) | (1u << pairs[k][1]);
      if ((mask & pair) != pair) {  // involves an unknown axis: no correlation kept
        if (!f.text.empty()) (void)parse_value(f, ns);
        continue;
      }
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

}  // namespace georient::coordinate_file_internal
