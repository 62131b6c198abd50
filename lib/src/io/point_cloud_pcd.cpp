// Point clouds, PCD: the header of an input and of an output.
#include "point_cloud_internal.hpp"

#include <limits>

#include "georient/error.hpp"

namespace georient::point_cloud_internal {

std::optional<Scalar> pcd_scalar(char type, int size) {
  switch (type) {
    case 'F':
      if (size == 4) return Scalar::kFloat32;
      if (size == 8) return Scalar::kFloat64;
      break;
    case 'I':
      if (size == 1) return Scalar::kInt8;
      if (size == 2) return Scalar::kInt16;
      if (size == 4) return Scalar::kInt32;
      if (size == 8) return Scalar::kInt64;
      break;
    case 'U':
      if (size == 1) return Scalar::kUInt8;
      if (size == 2) return Scalar::kUInt16;
      if (size == 4) return Scalar::kUInt32;
      if (size == 8) return Scalar::kUInt64;
      break;
    default:
      break;
  }
  return std::nullopt;
}

namespace {

// One header line: its text, fields and number, for the keyword readers and their messages.
struct PcdLine {
  const std::string& path;
  const std::string& line;
  const std::vector<Span>& fields;
  std::int64_t number;
  Error bad(const std::string& cause) const {
    return Error(path + ":" + std::to_string(number) + ": bad PCD header: " + cause);
  }
};

// What the header lines state, before the checks of the whole.
struct PcdKeywords {
  std::vector<std::string> names, types;
  std::vector<int> sizes, counts;
  std::int64_t points = -1, width = -1, height = -1;
};

// "VIEWPOINT 0 0 0 1 0 0 0": only the identity (a transformed cloud would keep a stale one).
void check_viewpoint(const PcdLine& l) {
  const std::string& line = l.line;
  const std::vector<Span>& fs = l.fields;
  const auto bad = [&](const std::string& cause) { return l.bad(cause); };
  std::vector<double> v;
  for (std::size_t i = 1; i < fs.size(); ++i) {
    double x;
    if (parse_number(field(line, fs[i]), x) != NumberError::kNone)
      throw bad("VIEWPOINT " + quoted(field(line, fs[i])));
    v.push_back(x);
  }
  if (v.size() != 7) throw bad("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
  if (v != std::vector<double>{0, 0, 0, 1, 0, 0, 0}) {
    throw Error(l.path + ":" + std::to_string(l.number) +
                ": VIEWPOINT is not the identity 0 0 0 1 0 0 0: georient does not transform "
                "sensor viewpoints (it would be left stale)");
  }
}

// "DATA ascii" or "DATA binary".
PointCloudFormat pcd_data_format(const PcdLine& l) {
  const std::string& line = l.line;
  const std::vector<Span>& fs = l.fields;
  const auto bad = [&](const std::string& cause) { return l.bad(cause); };
  const std::string kind = fs.size() > 1 ? std::string(field(line, fs[1])) : "";
  if (kind == "ascii") {
    return PointCloudFormat::kPcdAscii;
  } else if (kind == "binary") {
    return PointCloudFormat::kPcdBinary;
  } else if (kind == "binary_compressed") {
    throw Error(l.path + ":" + std::to_string(l.number) +
                ": PCD DATA binary_compressed is not supported (only ascii and binary)");
  } else {
    throw bad("unknown DATA " + quoted(kind));
  }
}

// The record's fields from FIELDS, SIZE, TYPE and COUNT.
void pcd_fields(Layout& h, PcdKeywords& k, const std::string& path) {
  const std::vector<std::string>& names = k.names;
  const std::vector<std::string>& types = k.types;
  const std::vector<int>& sizes = k.sizes;
  std::vector<int>& counts = k.counts;
  if (counts.empty()) counts.assign(names.size(), 1);
  if (sizes.size() != names.size() || types.size() != names.size() ||
      counts.size() != names.size()) {
    throw Error(path + ": bad PCD header: " + std::to_string(names.size()) + " FIELDS but " +
                std::to_string(sizes.size()) + " SIZE, " + std::to_string(types.size()) +
                " TYPE and " + std::to_string(counts.size()) + " COUNT values");
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (counts[i] != 1) {
      throw Error(path + ": PCD field \"" + names[i] + "\" has COUNT " + std::to_string(counts[i]) +
                  "; only COUNT 1 is supported");
    }
    const auto t = types[i].size() == 1 ? pcd_scalar(types[i][0], sizes[i]) : std::nullopt;
    if (!t) {
      throw Error(path + ": PCD field \"" + names[i] + "\": TYPE " + types[i] + " SIZE " +
                  std::to_string(sizes[i]) + " is not supported (F 4/8, I or U 1/2/4/8)");
    }
    Field fd;
    fd.name = names[i];
    fd.type = *t;
    fd.offset = h.record_size;
    h.record_size += scalar_size(*t);
    h.fields.push_back(fd);
  }
}

// WIDTH x HEIGHT and POINTS, which must agree.
void pcd_point_count(Layout& h, PcdKeywords& k, const std::string& path) {
  std::int64_t& width = k.width;
  std::int64_t& height = k.height;
  std::int64_t& points = k.points;
  if (width < 0) throw Error(path + ": bad PCD header: no WIDTH");
  if (height < 0) height = 1;
  if (width > 0 && height > std::numeric_limits<std::int64_t>::max() / width) {
    throw Error(path + ": bad PCD header: WIDTH x HEIGHT overflows");
  }
  if (points < 0) points = width * height;
  if (width * height != points) {
    throw Error(path + ": bad PCD header: WIDTH " + std::to_string(width) + " x HEIGHT " +
                std::to_string(height) + " is not POINTS " + std::to_string(points));
  }
  h.width = width;
  h.height = height;
  h.count = points;
}

}  // namespace

Layout read_pcd_header(InputFile& f) {
  Layout h;
  std::string line;
  std::int64_t line_number = 0;
  std::vector<Span> fs;
  PcdKeywords kw;
  bool data = false;
  const auto bad = [&](const std::string& cause) {
    return Error(f.path + ":" + std::to_string(line_number) + ": bad PCD header: " + cause);
  };
  while (std::getline(f.in, line)) {
    ++line_number;
    strip_cr(line);
    split_fields(line, false, fs);
    if (fs.empty() || line[fs[0].begin] == '#') continue;
    const std::string key(field(line, fs[0]));
    const PcdLine l{f.path, line, fs, line_number};
    const auto ints = [&](std::vector<int>& out, const char* what) {
      for (std::size_t i = 1; i < fs.size(); ++i) {
        int n = 0;
        if (parse_number(field(line, fs[i]), n) != NumberError::kNone || n < 1) {
          throw bad(std::string(what) + " " + quoted(field(line, fs[i])));
        }
        out.push_back(n);
      }
    };
    const auto count = [&](std::int64_t& out) {
      if (fs.size() != 2 || parse_number(field(line, fs[1]), out) != NumberError::kNone ||
          out < 0) {
        throw bad(key + " must be one non-negative integer");
      }
    };
    if (key == "FIELDS") {
      for (std::size_t i = 1; i < fs.size(); ++i) kw.names.emplace_back(field(line, fs[i]));
    } else if (key == "SIZE") {
      ints(kw.sizes, "SIZE");
    } else if (key == "TYPE") {
      for (std::size_t i = 1; i < fs.size(); ++i) kw.types.emplace_back(field(line, fs[i]));
    } else if (key == "COUNT") {
      ints(kw.counts, "COUNT");
    } else if (key == "WIDTH") {
      count(kw.width);
    } else if (key == "HEIGHT") {
      count(kw.height);
    } else if (key == "POINTS") {
      count(kw.points);
    } else if (key == "VIEWPOINT") {
      check_viewpoint(l);
    } else if (key == "VERSION") {
    } else if (key == "DATA") {
      h.format = pcd_data_format(l);
      data = true;
      break;
    } else {
      throw bad("unknown keyword " + quoted(key));
    }
  }
  if (!data) throw Error(f.path + ": bad PCD header: no DATA line");
  if (kw.names.empty()) throw Error(f.path + ": bad PCD header: no FIELDS");
  pcd_fields(h, kw, f.path);
  pcd_point_count(h, kw, f.path);
  assign_roles(h, f.path);
  for (int k = 0; k < 3; ++k) {
    if (h.role[k] < 0) {
      throw Error(f.path + ": bad PCD header: no field " +
                  std::string(1, static_cast<char>('x' + k)));
    }
  }
  h.header_lines = line_number;
  h.data_offset = static_cast<std::int64_t>(f.in.tellg());
  return h;
}

// A PCD input keeps its WIDTH and HEIGHT (an organised cloud stays organised).
std::string pcd_header(const HeaderSpec& h) {
  std::string s;
  const auto& fields = h.in.fields;
  const bool pcd_in = family(h.in.format) == Family::kPcd;
  s += "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const std::size_t j : h.order) s += " " + fields[j].name;
  s += "\nSIZE";
  for (const std::size_t j : h.order) s += " " + std::to_string(scalar_size(h.out_type[j]));
  s += "\nTYPE";
  for (const std::size_t j : h.order) s += std::string(" ") + pcd_type_letter(h.out_type[j]);
  s += "\nCOUNT";
  for (std::size_t j = 0; j < h.order.size(); ++j) s += " 1";
  s += "\nWIDTH " + std::to_string(pcd_in ? h.in.width : h.num_points) + "\nHEIGHT " +
       std::to_string(pcd_in ? h.in.height : 1) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
       std::to_string(h.num_points) + "\nDATA " +
       (h.out_format == PointCloudFormat::kPcdAscii ? "ascii" : "binary") + "\n";
  return s;
}

}  // namespace georient::point_cloud_internal
