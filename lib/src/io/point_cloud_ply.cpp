// Point clouds, PLY: the header of an input and of an output.
#include "point_cloud_internal.hpp"

#include "georient/error.hpp"

namespace georient::point_cloud_internal {

namespace {

// One header line: its text, fields and number, for the keyword readers and their messages.
struct PlyLine {
  const std::string& path;
  const std::string& line;
  const std::vector<Span>& fields;
  int number;
  Error bad(const std::string& cause) const {
    return Error(path + ": bad PLY header line " + std::to_string(number) + ": " + cause);
  }
};

// "format ascii 1.0".
void ply_format(Layout& h, const PlyLine& l) {
  const std::string& line = l.line;
  const std::vector<Span>& fields = l.fields;
  const auto bad = [&](const std::string& cause) { return l.bad(cause); };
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
}

// "element vertex 100".
void ply_element(Layout& h, const PlyLine& l) {
  const std::string& line = l.line;
  const std::vector<Span>& fields = l.fields;
  const auto bad = [&](const std::string& cause) { return l.bad(cause); };
  std::int64_t count = -1;
  if (fields.size() != 3 || parse_number(field(line, fields[2]), count) != NumberError::kNone ||
      count < 0) {
    throw bad("expected \"element <name> <count>\"");
  }
  h.elements.push_back({std::string(field(line, fields[1])), count, {}});
  h.ply_lines.push_back(line);
}

// "property float x" or "property list uchar int vertex_indices"; the vertex element's
// properties become the record's fields.
void ply_property(Layout& h, const PlyLine& l) {
  const std::string& line = l.line;
  const std::vector<Span>& fields = l.fields;
  const auto bad = [&](const std::string& cause) { return l.bad(cause); };
  if (h.elements.empty()) throw bad("property before any element");
  PlyElement& e = h.elements.back();
  PlyProperty p;
  const auto type_of = [&](std::size_t i) {
    const std::string type(field(line, fields[i]));
    const auto t = ply_scalar_from_name(type);
    if (!t) {
      throw Error(l.path + ": property \"" + std::string(field(line, fields.back())) +
                  "\" has unsupported type \"" + type + "\" (header line " +
                  std::to_string(l.number) + ")");
    }
    return *t;
  };
  if (fields.size() >= 2 && field(line, fields[1]) == "list") {
    if (fields.size() != 5) throw bad("expected \"property list <count type> <type> <name>\"");
    p.is_list = true;
    p.name = std::string(field(line, fields[4]));
    if (h.elements.size() == 1 && e.name == "vertex") {
      throw Error(l.path + ": list property \"" + p.name + "\" in element vertex is not supported");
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
}

// After end_header: the vertex element first, with x y z.
void check_ply_layout(Layout& h, const std::string& path) {
  if (h.elements.empty() || h.elements.front().name != "vertex") {
    throw Error(path + ": unsupported PLY layout: element vertex must be the first element");
  }
  assign_roles(h, path);
  for (int k = 0; k < 3; ++k) {
    if (h.role[k] < 0) {
      throw Error(path + ": bad PLY header: element vertex has no property " +
                  std::string(1, static_cast<char>('x' + k)));
    }
  }
}

}  // namespace

Layout read_ply_header(InputFile& f) {
  Layout h;
  std::string line;
  int line_number = 0;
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
    const PlyLine l{f.path, line, fields, line_number};
    if (keyword == "end_header") {
      have_end = true;
      break;
    }
    if (keyword == "comment" || keyword == "obj_info") {
      h.ply_lines.push_back(line);
    } else if (keyword == "format") {
      ply_format(h, l);
      have_format = true;
    } else if (keyword == "element") {
      ply_element(h, l);
    } else if (keyword == "property") {
      ply_property(h, l);
    } else {
      throw l.bad("unknown keyword " + quoted(keyword));
    }
  }
  if (!have_end) throw Error(f.path + ": bad PLY header: no end_header line");
  if (!have_format) throw Error(f.path + ": bad PLY header: no format line");
  check_ply_layout(h, f.path);
  h.count = h.elements.front().count;
  h.header_lines = line_number;
  h.data_offset = static_cast<std::int64_t>(f.in.tellg());
  return h;
}

// A PLY input keeps its header lines (coordinates become double); others get a vertex element.
std::string ply_header(const HeaderSpec& h) {
  std::string s;
  const auto& fields = h.in.fields;
  s += "ply\nformat ";
  s += h.out_format == PointCloudFormat::kPlyAscii                ? "ascii"
       : h.out_format == PointCloudFormat::kPlyBinaryLittleEndian ? "binary_little_endian"
                                                                  : "binary_big_endian";
  s += " 1.0\n";
  if (family(h.in.format) == Family::kPly) {
    for (std::size_t i = 0; i < h.in.ply_lines.size(); ++i) {
      const auto it =
          std::find(h.in.ply_field_line.begin(), h.in.ply_field_line.end(), static_cast<int>(i));
      const std::size_t j = static_cast<std::size_t>(it - h.in.ply_field_line.begin());
      if (it != h.in.ply_field_line.end() && fields[j].role >= 0 && fields[j].role < 3) {
        s += "property double " + fields[j].name + "\n";
      } else {
        s += h.in.ply_lines[i] + "\n";
      }
    }
  } else {
    s += "comment written by georient\nelement vertex " + std::to_string(h.num_points) + "\n";
    for (const std::size_t j : h.order) {
      s += std::string("property ") + ply_scalar_name(h.out_type[j]) + " " + fields[j].name + "\n";
    }
  }
  s += "end_header\n";
  return s;
}

}  // namespace georient::point_cloud_internal
