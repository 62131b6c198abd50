// Point clouds, text (xyz, csv, Leica PTS): the layout scan, the reader, the column header of
// an output.
#include "point_cloud_internal.hpp"

#include <cctype>

#include "georient/error.hpp"

namespace georient::point_cloud_internal {

namespace {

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
    while (first < line.size() && is_blank(line[first])) ++first;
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

}  // namespace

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
    while (first < line.size() && is_blank(line[first])) ++first;
    if (first == line.size() || line[first] == '#') continue;
    split_fields(line, true, fields);
    std::int64_t count = -1;
    if (l.pts_count_line == 0 && fields.size() == 1 &&
        parse_number(field(line, fields[0]), count) == NumberError::kNone && count >= 0) {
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

std::unique_ptr<Reader> make_text_reader(InputFile& f, const Layout& l) {
  return std::make_unique<TextReader>(f, l);
}

// A PLY or PCD input written as text gets a line naming the columns; a text input has its own.
std::string text_header(const HeaderSpec& h) {
  std::string s;
  const auto& fields = h.in.fields;
  if (family(h.in.format) != Family::kText) {  // name the columns
    for (std::size_t j = 0; j < h.order.size(); ++j) {
      if (j > 0) s += h.separator;
      s += fields[h.order[j]].name;
    }
    s += '\n';
  }
  return s;
}

}  // namespace georient::point_cloud_internal
