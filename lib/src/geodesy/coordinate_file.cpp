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

#include "coordinate_file_internal.hpp"

namespace georient {

using namespace coordinate_file_internal;

namespace {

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
  // The steps of next(), each throwing LineError for the current line:
  void detect_delimiter_on(const std::string& content_line);
  void refuse_header_with_spec(const std::vector<Field>& fields) const;
  bool read_layout_line(const std::vector<Field>& fields, bool ws);  // true: a header line
  void fit_field_count(std::vector<Field>& fields, bool ws) const;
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

void CoordinateReader::Impl::detect_delimiter_on(const std::string& content_line) {
  format.delimiter = detect_delimiter(content_line, options.decimal_comma);
  first_content_line = line_no;
  ns.delimiter = format.delimiter;
  // --decimal-comma cannot apply to a ','-delimited file (solve's other file, often):
  // it is read with decimal points, and a split decimal comma there fails the column count.
  ns.comma_allowed = (options.decimal_comma && format.delimiter != ',') || format.delimiter == ';';
  if (options.decimal_comma && format.delimiter != ',') {
    ns.forced = true;
    ns.separator = NumberStyle::kComma;
    ns.separator_line = 0;
  }
}

// A header line in a file read with --columns: its coordinate fields are no numbers.
void CoordinateReader::Impl::refuse_header_with_spec(const std::vector<Field>& fields) const {
  bool header = true;
  for (int k = 0; k < 3; ++k) {
    const size_t c = static_cast<size_t>(layout.coord[k]);
    if (c < fields.size() && looks_numeric(fields[c].text, ns.comma_allowed)) header = false;
  }
  if (header) {
    throw LineError{
        "this looks like a header line (column " + std::to_string(layout.coord[0] + 1) + " is \"" +
        (static_cast<size_t>(layout.coord[0]) < fields.size() ? fields[layout.coord[0]].text
                                                              : std::string()) +
        "\"), but --columns describes files without one: drop --columns (the "
        "header names the columns) or the header line"};
  }
}

// The first data or header line of a file without --columns fixes the layout: a header (none of
// the fields 2..4 reads as a value) names the columns, else the file is id c1 c2 c3.
bool CoordinateReader::Impl::read_layout_line(const std::vector<Field>& fields, bool ws) {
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
    return true;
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
  return false;
}

// A line with another number of fields than the layout: a missing optional last column, a
// description with blanks in a blank-delimited file, or an error naming the expected count.
void CoordinateReader::Impl::fit_field_count(std::vector<Field>& fields, bool ws) const {
  if (fields.size() == layout.num_fields) return;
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
                    std::to_string(expected) + reference + (split_numbers ? kCommaFileHint : "")};
  }
}

bool CoordinateReader::Impl::next(CoordinateRecord& rec) {
  if (finished) return false;
  std::streambuf* sb = in->rdbuf();
  if (sb == nullptr) throw Error(name + ": cannot read");
  text::LineRead got;
  while ((got = text::read_line(*sb, line, kMaxCoordinateLineBytes)) != text::LineRead::kEnd) {
    ++line_no;
    ns.line = line_no;
    any_line = true;
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (got == text::LineRead::kTooLong) {
      throw Error(where + "line longer than " + std::to_string(kMaxCoordinateLineBytes) + " bytes");
    }
    if (line_no == 1) text::strip_bom(line);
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
        detect_delimiter_on(line);
        first_line = true;
      }
      const bool ws = format.delimiter == ' ';
      // A tab on the line where ',' was detected: a tab file with decimal commas, most likely.
      const bool tab_hint = line_no == first_content_line && format.delimiter == ',';
      std::vector<Field> fields =
          tokenize(line, format.delimiter, first_content_line, ns.forced, tab_hint);
      if (fields.empty()) continue;
      if (first_line && spec_layout) refuse_header_with_spec(fields);
      if (!layout_known && read_layout_line(fields, ws)) continue;
      fit_field_count(fields, ws);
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
  for (size_t j = 0; j < b.size(); ++j) folded[text::lower(b[j])].push_back(j);
  std::vector<bool> used(b.size(), false);
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& id : a) {
    auto it = folded.find(text::lower(id));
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
