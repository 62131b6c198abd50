// Private to the coordinate-file reader (not installed). A line goes through three steps:
//   coordinate_fields.cpp   the delimiter, the fields of a line, numbers and angles in them, and
//                           the record (id, coordinates, covariance) that the fields make
//   coordinate_columns.cpp  which field is what: a header line or --columns, units, the Layout
//   coordinate_file.cpp     the streaming CoordinateReader that drives both, line by line
#pragma once

#include <GeographicLib/DMS.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "georient/coordinate_file.hpp"
#include "text/text.hpp"

namespace georient::coordinate_file_internal {

struct Field {
  std::string text;
  int column = 0;  // 1-based
};

// Thrown inside line processing, turned into "NAME:LINE: ..." by the caller.
struct LineError {
  std::string message;
};

// "column 3 ("1.5x")": how a message names a field.
std::string quote_field(const Field& f);
[[noreturn]] void field_error(const Field& f, const std::string& cause);
std::string delimiter_name(char d);
using text::is_blank;

// Appended to errors that a decimal comma in a ','-delimited file causes.
inline constexpr const char* kCommaFileHint =
    " (decimal comma? In a ','-delimited file 461594,3437 is two fields: write ';' between the "
    "fields, then decimal commas are read)";

// Chooses the delimiter from the first content line (coordinate_fields.cpp).
char detect_delimiter(const std::string& line, bool comma_is_decimal);
// Splits one line (comment included, line end removed) into fields with delimiter `delim`
// (' ' = runs of blanks). Returns no fields for a blank or comment-only line.
std::vector<Field> tokenize(const std::string& line, char delim, int detected_line,
                            bool comma_is_decimal, bool tab_hint);
// A field that reads as a value (possibly out of range or not finite), or as a decimal-comma
// number where `comma_allowed`: what tells a data line from a header line.
bool looks_numeric(std::string_view s, bool comma_allowed);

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

// Why a field is not a number with the file's decimal separator: a NumberError, or a decimal
// separator that the file's first one rules out; message() words it for the user.
struct DecimalError {
  text::NumberError number = text::NumberError::kNone;
  std::string conflict;     // "decimal point, but line 3 has a decimal comma (...)"
  bool comma_hint = false;  // a decimal comma in a ','-delimited file, most likely (kCommaFileHint)
  bool ok() const { return number == text::NumberError::kNone && conflict.empty(); }
  std::string message() const;
};

// GeographicLib::DMS::Decode of the text (m and s designators too); throws on text that is no
// angle.
double decode_dms(const std::string& text, GeographicLib::DMS::flag& ind);

// Index of the correlation between slots a < b in (r12, r13, r23).
inline int correlation_index(int a, int b) { return a == 0 ? b - 1 : 2; }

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
  int type = -1;                  // the point-type column (control, check, ignore)
  size_t num_fields = 4;
  bool optional_last = false;    // the last column (description or skip) may be missing
  bool last_takes_rest = false;  // a last description column takes the rest of a blank-split line
  SigmaLayout sigma_layout = SigmaLayout::kNone;
};

// The partial-point names of the type column (lower case): horizontal, height and aliases.
std::optional<KnownComponents> partial_point_from_name(std::string_view name);

CoordinateRecord parse_record(const std::vector<Field>& fields, const Layout& l, const Frame& frame,
                              int line_no, NumberStyle& ns, bool keep_descriptions);

// coordinate_columns.cpp
// A column name as matched: lower case, trimmed, runs of blanks and '-' as one '_'.
std::string normalise_name(std::string_view s);
// The column names of a --columns value, as header fields (column = item number).
std::vector<Field> column_spec_fields(const std::string& spec_in, const Frame& frame);
// The layout named by header fields or by --columns (`spec` non-empty): roles, units, checks.
Layout named_layout(const std::vector<Field>& fields, const Frame& frame, const ReadOptions& opt,
                    const std::string& spec, CoordinateFormat& format);
// Header fields of a blank-delimited file: "Easting [m]" was split at the blank; join a
// bracketed unit to the name before it.
std::vector<Field> join_units(const std::vector<Field>& fields);

}  // namespace georient::coordinate_file_internal
