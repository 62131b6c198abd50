// Coordinate files: which field is what, named by a header line or by --columns; length units.
#include "coordinate_file_internal.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>
#include <set>

#include "georient/error.hpp"

namespace georient::coordinate_file_internal {

// Column roles.
enum class Role { kId, kCoord, kSigma, kSigmaAxis, kCorrelation, kDescription, kSkip, kType };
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
    case FrameKind::kCrs: {  // the CRS's own axis names, in its order (northing first, ...)
      FrameNames n;
      const FrameDescription d = describe_frame(frame);
      for (std::size_t k = 0; k < 3 && k < d.axes.size(); ++k) {
        const std::string a = text::lower(d.axes[k].abbreviation);
        const std::string name = text::lower(d.axes[k].name);
        n.coord[k] = {a};
        if (name != a) n.coord[k].push_back(name);
        n.letters[k] = {a};
      }
      for (const std::string& h : height) {
        if (std::find(n.coord[2].begin(), n.coord[2].end(), h) == n.coord[2].end()) {
          n.coord[2].push_back(h);
        }
      }
      return n;
    }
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
  for (const char* t : {"type", "point_type", "use"}) v[t] = {Role::kType, 0, 0};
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
  const std::string spec(text::trim(spec_in));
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
    const std::string item(text::trim(
        std::string_view(spec).substr(start, comma == std::string::npos ? comma : comma - start)));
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

namespace {

// How a message names a field: "column 3 ("x")" in a header, "--columns "...": item 3 ("x")".
struct ColumnErrors {
  const std::vector<Field>& fields;
  const std::string& spec;
  LineError operator()(size_t i, const std::string& cause) const {
    if (spec.empty()) return LineError{quote_field(fields[i]) + ": " + cause};
    return LineError{"--columns \"" + spec + "\": item " + std::to_string(fields[i].column) +
                     " (\"" + fields[i].text + "\"): " + cause};
  }
};

// The roles of the columns and the units their names state, before the checks of the whole.
struct NamedColumns {
  Layout l;
  std::optional<Unit> coord_unit[3], sigma_unit, axis_unit[3];
  std::vector<std::string> description_names;
};

// A column name that is no role: the error, with the names that would be.
[[noreturn]] void unknown_column(const ColumnErrors& err, size_t i, const SplitName& name,
                                 const Frame& frame, const FrameNames& names) {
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
  throw err(i, "unknown column name for a " + frame_kind_name(frame) + " frame (expected " +
                   expected + ")" +
                   (err.spec.empty() ? "; the line was read as a header since its fields 2-4 are "
                                       "not numbers (--ignore-columns NAME ignores a column)"
                                     : ", or skip"));
}

// The unit a column name states, checked against the column's role.
std::optional<Unit> stated_unit(const ColumnErrors& err, size_t i, const SplitName& name,
                                const ColumnRole& r, const Frame& frame) {
  std::optional<Unit> unit;
  if (!name.unit) return unit;
  unit = parse_unit(*name.unit);
  if (!unit) {
    throw err(i, "unknown unit \"" + *name.unit + "\" (mm, cm, m, ft, usft; deg for angles)");
  }
  if (r.role != Role::kCoord && r.role != Role::kSigma && r.role != Role::kSigmaAxis) {
    throw err(i, "a unit on a column without a length (only coordinates and sigmas have one)");
  }
  if (unit->angle && !(r.role == Role::kCoord && frame.kind == FrameKind::kGeodetic && r.a < 2)) {
    throw err(i, "unit " + unit->text + " for a length (degrees are for latitude and longitude)");
  }
  return unit;
}

// Puts field i in its role.
void place_column(NamedColumns& c, const ColumnErrors& err, size_t i, const ColumnRole& r,
                  const std::optional<Unit>& unit, const Frame& frame) {
  Layout& l = c.l;
  const int idx = static_cast<int>(i);
  switch (r.role) {
    case Role::kId:
      l.id = idx;
      break;
    case Role::kCoord:
      l.coord[r.a] = idx;
      c.coord_unit[r.a] = unit;
      if (unit && !unit->angle && frame.kind == FrameKind::kGeodetic && r.a < 2) {
        throw err(i, "unit " + unit->text + ", but latitude and longitude are angles (deg)");
      }
      if (unit && !unit->angle && frame.kind != FrameKind::kLocal &&
          unit->length != LengthUnit::kMetre) {
        throw err(i, "unit " + unit->text + ", but " + frame_kind_name(frame) +
                         " coordinates are metres (georient does not convert coordinates: convert "
                         "the file, or read it in a local frame)");
      }
      break;
    case Role::kSigma:
      l.sigma = idx;
      c.sigma_unit = unit;
      break;
    case Role::kSigmaAxis:
      l.sigma_axis[r.a] = idx;
      c.axis_unit[r.a] = unit;
      break;
    case Role::kCorrelation:
      l.corr[correlation_index(r.a, r.b)] = idx;
      break;
    case Role::kDescription:
      l.descriptions.push_back(idx);
      c.description_names.push_back(err.spec.empty() ? err.fields[i].text : "description");
      break;
    case Role::kType:
      l.type = idx;
      break;
    case Role::kSkip:
      break;
  }
}

// Step 1: every field's role and unit; unknown names, bad units and duplicates are errors.
NamedColumns name_columns(const ColumnErrors& err, const Frame& frame, const ReadOptions& opt) {
  const std::vector<Field>& fields = err.fields;
  const std::map<std::string, ColumnRole> vocabulary = header_vocabulary(frame);
  const FrameNames names = frame_names(frame);
  std::set<std::string> ignored;
  if (err.spec.empty()) {
    for (const std::string& n : opt.ignore_columns) ignored.insert(normalise_name(n));
  }
  NamedColumns c;
  Layout& l = c.l;
  l.id = -1;
  for (int& k : l.coord) k = -1;
  l.num_fields = fields.size();
  std::map<std::string, int> seen;  // canonical role key -> field index
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string norm = normalise_name(fields[i].text);
    const SplitName name = split_unit(norm, vocabulary);
    auto it = vocabulary.find(name.base);
    if (it == vocabulary.end()) {
      if (ignored.count(norm) || ignored.count(name.base)) {
        continue;  // read as ignored, as --ignore-columns says
      }
      unknown_column(err, i, name, frame, names);
    }
    const ColumnRole r = it->second;
    const std::optional<Unit> unit = stated_unit(err, i, name, r, frame);
    if (r.role != Role::kDescription && r.role != Role::kSkip) {
      const std::string key = std::to_string(static_cast<int>(r.role)) + ":" + std::to_string(r.a) +
                              std::to_string(r.b);
      auto dup = seen.find(key);
      if (dup != seen.end()) {
        throw err(i, "same meaning as " + std::string(err.spec.empty() ? "column " : "item ") +
                         std::to_string(fields[dup->second].column) + " (\"" +
                         fields[dup->second].text + "\")");
      }
      seen[key] = static_cast<int>(i);
    }
    place_column(c, err, i, r, unit, frame);
  }
  return c;
}

// Step 2: an id and three coordinates, and a complete set of sigmas and correlations.
SigmaLayout check_roles(const Layout& l, const Frame& frame, const std::string& spec) {
  const FrameNames names = frame_names(frame);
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
  return l.sigma >= 0    ? SigmaLayout::kIsotropic
         : num_corr == 3 ? SigmaLayout::kFull
         : num_axis == 3 ? SigmaLayout::kPerAxis
                         : SigmaLayout::kNone;
}

// Step 3: the coordinate unit: metres in Earth-tied frames; in a local frame what the file states.
std::optional<LengthUnit> coordinate_unit(const NamedColumns& c, const ColumnErrors& err,
                                          const Frame& frame, const ReadOptions& opt) {
  const Layout& l = c.l;
  const std::vector<Field>& fields = err.fields;
  std::optional<LengthUnit> unit = opt.coordinate_unit;
  int unit_column = -1;
  if (frame.kind == FrameKind::kLocal) {
    for (int k = 0; k < 3; ++k) {
      if (!c.coord_unit[k]) continue;
      if (unit && *unit != c.coord_unit[k]->length) {
        throw err(
            static_cast<size_t>(l.coord[k]),
            "unit " + c.coord_unit[k]->text + " disagrees with " +
                (unit_column < 0 ? std::string("the stated coordinate unit ")
                                 : "column " + std::to_string(fields[unit_column].column) + "'s ") +
                length_unit_name(*unit));
      }
      unit = c.coord_unit[k]->length;
      unit_column = l.coord[k];
    }
  } else {
    unit = LengthUnit::kMetre;
  }
  return unit;
}

// Step 4: the factors from the stated sigma units to the coordinate unit (geodetic sigmas are
// metres along (n, e, u)).
void sigma_factors(NamedColumns& c, const ColumnErrors& err, const Frame& frame,
                   const ReadOptions& opt, const std::optional<LengthUnit>& unit) {
  Layout& l = c.l;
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
  if (l.sigma >= 0) l.sigma_factor = factor(l.sigma, c.sigma_unit);
  for (int k = 0; k < 3; ++k) {
    if (l.sigma_axis[k] >= 0) l.sigma_axis_factor[k] = factor(l.sigma_axis[k], c.axis_unit[k]);
  }
}

// Step 5: a trailing description (or skipped) column may be missing, as total stations write them.
void allow_missing_last(Layout& l) {
  const int last = static_cast<int>(l.num_fields) - 1;
  const bool last_free = l.id != last && l.coord[0] != last && l.coord[1] != last &&
                         l.coord[2] != last && l.sigma != last && l.sigma_axis[0] != last &&
                         l.sigma_axis[1] != last && l.sigma_axis[2] != last && l.corr[0] != last &&
                         l.corr[1] != last && l.corr[2] != last && l.type != last;
  if (last_free) {
    l.optional_last = true;
    l.last_takes_rest = !l.descriptions.empty() && l.descriptions.back() == last;
  }
}

}  // namespace

// The layout named by header fields or by --columns (`spec` non-empty): roles, units, checks.
Layout named_layout(const std::vector<Field>& fields, const Frame& frame, const ReadOptions& opt,
                    const std::string& spec, CoordinateFormat& format) {
  const ColumnErrors err{fields, spec};
  NamedColumns c = name_columns(err, frame, opt);
  c.l.sigma_layout = check_roles(c.l, frame, spec);
  const std::optional<LengthUnit> unit = coordinate_unit(c, err, frame, opt);
  format.coordinate_unit = unit;
  format.description_names = c.description_names;
  sigma_factors(c, err, frame, opt, unit);
  allow_missing_last(c.l);
  return c.l;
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

}  // namespace georient::coordinate_file_internal

namespace georient {

using namespace coordinate_file_internal;

namespace {

// Canonical names first (what reports print); kUnknown has none to read: it is never a choice.
constexpr NameEntry<PointUse> kPointUseNames[] = {
    {PointUse::kControl, "control"}, {PointUse::kCheck, "check"}, {PointUse::kIgnore, "ignore"},
    {PointUse::kControl, "gcp"},     {PointUse::kCheck, "chk"},
};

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

EnumNames<PointUse> point_use_names() { return names(kPointUseNames); }

const char* known_components_name(KnownComponents known) {
  switch (known) {
    case KnownComponents::kHorizontal:
      return "horizontal";
    case KnownComponents::kHeight:
      return "height";
    case KnownComponents::kAll:
      break;
  }
  return "3-D";
}

namespace coordinate_file_internal {
std::optional<KnownComponents> partial_point_from_name(std::string_view name) {
  for (const char* h : {"horizontal", "control_h", "2d", "hz"}) {
    if (name == h) return KnownComponents::kHorizontal;
  }
  for (const char* v : {"height", "control_v", "vertical", "1d"}) {
    if (name == v) return KnownComponents::kHeight;
  }
  return std::nullopt;
}
}  // namespace coordinate_file_internal
const char* point_use_name(PointUse use) {
  return use == PointUse::kUnspecified ? "unspecified" : point_use_names().name(use);
}
std::optional<PointUse> point_use_from_name(std::string_view name) {
  return point_use_names().from_name(name);
}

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

}  // namespace georient
