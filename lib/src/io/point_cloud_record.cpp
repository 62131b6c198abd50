// Point clouds: the reader of PLY and PCD records (the vertex element of PLY), ascii or binary,
// and of the PLY elements after the vertices.
#include "point_cloud_internal.hpp"

#include <cmath>

#include "georient/error.hpp"

namespace georient::point_cloud_internal {

namespace {

// PLY and PCD records (the vertex element of PLY).
class RecordReader : public Reader {
 public:
  RecordReader(InputFile& f, const Layout& l)
      : Reader(f, l), swap_(needs_swap(l.format)), line_number_(l.header_lines) {}

  bool read_chunk(Chunk& c, Index max_points) override {
    const Index n = static_cast<Index>(std::min<std::int64_t>(max_points, l_.count - read_));
    if (n <= 0) {
      c.start(l_, 0, read_);
      return false;
    }
    c.start(l_, n, read_);
    if (is_binary(l_.format)) {
      read_binary(c, n);
    } else {
      read_ascii(c, n);
    }
    c.size = n;
    read_ += n;
    c.finish_points(l_);
    return true;
  }

  void finish(std::ostream* out) override {
    std::int64_t offset =
        l_.data_offset + l_.count * static_cast<std::int64_t>(l_.record_size);  // binary
    for (std::size_t e = 1; e < l_.elements.size(); ++e) {
      if (is_binary(l_.format)) {
        copy_binary_element(l_.elements[e], offset, out);
      } else {
        copy_ascii_element(l_.elements[e], out);
      }
    }
    const std::string declared =
        family(l_.format) == Family::kPly
            ? "the header declares " + std::to_string(l_.count) + " vertices" +
                  (l_.elements.size() > 1 ? " and the elements after them" : "")
            : "the header declares POINTS " + std::to_string(l_.count);
    if (is_binary(l_.format)) {
      if (f_.in.peek() != std::char_traits<char>::eof()) {
        throw Error(f_.path + ": data after the last declared record, at byte offset " +
                    std::to_string(offset) + " (" + declared + "; does it under-count them?)");
      }
    } else {
      std::string line;
      while (std::getline(f_.in, line)) {
        ++line_number_;
        if (!text::is_blank_text(line)) {
          throw Error(f_.path + ":" + std::to_string(line_number_) +
                      ": data after the last declared record (" + declared +
                      "; does it under-count them?)");
        }
      }
    }
    if (f_.in.bad()) throw Error(f_.path + ": read error");
  }

 private:
  // A point's x, y, z and normals: finite, or (PCD) all three coordinates NaN = "no return".
  void check_point(Chunk& c, Index i) {
    const auto bad = [&](int role, double value) {
      throw Error(where(l_, f_.path, c, i) + ": " +
                  (family(l_.format) == Family::kPly ? "property \"" : "field \"") +
                  l_.fields[static_cast<std::size_t>(l_.role[role])].name + "\" is " +
                  text::shortest(value) + ", not a finite number");
    };
    const auto x = c.pub.xyz.col(i);
    if (!x.allFinite()) {
      if (family(l_.format) == Family::kPcd && x.array().isNaN().all()) {
        c.no_return[static_cast<std::size_t>(i)] = 1;
        ++c.no_return_count;
        return;
      }
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(x(k))) bad(k, x(k));
      }
    }
    if (l_.has_normals()) {
      const auto nrm = c.pub.normals.col(i);
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(nrm(k))) bad(3 + k, nrm(k));
      }
    }
  }

  void read_binary(Chunk& c, Index n) {
    const std::size_t rs = l_.record_size;
    c.raw.resize(static_cast<std::size_t>(n) * rs);
    f_.in.read(c.raw.data(), static_cast<std::streamsize>(c.raw.size()));
    const auto got = static_cast<std::size_t>(f_.in.gcount());
    if (got != c.raw.size()) {
      const std::int64_t record = read_ + static_cast<std::int64_t>(got / rs);
      throw Error(f_.path +
                  ": truncated: " + (family(l_.format) == Family::kPly ? "vertex " : "point ") +
                  std::to_string(record) + " of " + std::to_string(l_.count) + " (byte offset " +
                  std::to_string(l_.data_offset + static_cast<std::int64_t>(record) *
                                                      static_cast<std::int64_t>(rs)) +
                  ", file ends at " +
                  std::to_string(l_.data_offset + read_ * static_cast<std::int64_t>(rs) +
                                 static_cast<std::int64_t>(got)) +
                  ")");
    }
    const int roles = l_.has_normals() ? 6 : 3;
    const Field* f[6] = {};
    Scalar common = Scalar::kFloat32;  // the one type of all role fields, if they share one
    for (int r = 0; r < roles; ++r) {
      f[r] = &l_.fields[static_cast<std::size_t>(l_.role[r])];
      if (r == 0) common = f[r]->type;
      if (f[r]->type != common || (common != Scalar::kFloat32 && common != Scalar::kFloat64)) {
        common = Scalar::kInt8;  // mixed or integer: the general decoder
      }
    }
    if (!swap_ && common == Scalar::kFloat32) {
      decode_roles<float>(c, n, f, roles);
    } else if (!swap_ && common == Scalar::kFloat64) {
      decode_roles<double>(c, n, f, roles);
    } else {
      for (Index i = 0; i < n; ++i) {
        const char* record = c.raw.data() + static_cast<std::size_t>(i) * rs;
        for (int k = 0; k < 3; ++k) {
          c.pub.xyz(k, i) = decode_scalar(record + f[k]->offset, f[k]->type, swap_);
        }
        for (int k = 3; k < roles; ++k) {
          c.pub.normals(k - 3, i) = decode_scalar(record + f[k]->offset, f[k]->type, swap_);
        }
      }
    }
    for (Index i = 0; i < n; ++i) {
      if (!c.pub.xyz.col(i).allFinite() || (roles == 6 && !c.pub.normals.col(i).allFinite())) {
        check_point(c, i);
      }
    }
  }

  // The common case (every role field float, or every one double, in host byte order) without
  // the per-value type switch.
  template <typename T>
  void decode_roles(Chunk& c, Index n, const Field* const* f, int roles) {
    const std::size_t rs = l_.record_size;
    std::size_t offset[6] = {};
    for (int r = 0; r < roles; ++r) offset[r] = f[r]->offset;
    double* xyz = c.pub.xyz.data();
    double* normals = c.pub.normals.data();
    for (Index i = 0; i < n; ++i) {
      const char* record = c.raw.data() + static_cast<std::size_t>(i) * rs;
      T v[6];
      for (int r = 0; r < roles; ++r) std::memcpy(&v[r], record + offset[r], sizeof(T));
      for (int k = 0; k < 3; ++k) xyz[3 * i + k] = v[k];
      if (roles == 6) {
        for (int k = 0; k < 3; ++k) normals[3 * i + k] = v[3 + k];
      }
    }
  }

  void read_ascii(Chunk& c, Index n) {
    const std::size_t nf = l_.fields.size();
    const bool ply = family(l_.format) == Family::kPly;
    for (Index i = 0; i < n; ++i) {
      std::string& line = c.lines[static_cast<std::size_t>(i)];
      if (!std::getline(f_.in, line)) {
        throw Error(f_.path + ": truncated: " + (ply ? "vertex " : "point ") +
                    std::to_string(read_ + i) + " of " + std::to_string(l_.count) +
                    " (end of file after line " + std::to_string(line_number_) + ")");
      }
      ++line_number_;
      c.line_numbers[static_cast<std::size_t>(i)] = line_number_;
      split_fields(line, false, fields_);
      const auto loc = [&] { return f_.path + ":" + std::to_string(line_number_) + ": "; };
      if (line.find('\0') != std::string::npos) {
        throw Error(loc() + "NUL byte in the line: " + quoted(line));
      }
      if (fields_.size() != nf) {
        throw Error(loc() + (ply ? "vertex " : "point ") + std::to_string(read_ + i) + ": " +
                    std::to_string(fields_.size()) + " values, expected " + std::to_string(nf));
      }
      const int roles = l_.has_normals() ? 6 : 3;
      for (int r = 0; r < roles; ++r) {
        const std::size_t col = static_cast<std::size_t>(l_.role[r]);
        const std::string_view token = field(line, fields_[col]);
        double v;
        if (parse_number(token, v) != NumberError::kNone) {
          const char* cause = finite_number(token, v);
          throw Error(loc() + "column " + std::to_string(col + 1) + " (" + quoted(token) +
                      "): " + (cause != nullptr ? cause : "not a number"));
        }
        if (r < 3) {
          c.pub.xyz(r, i) = v;
        } else {
          c.pub.normals(r - 3, i) = v;
        }
      }
      if (!c.pub.xyz.col(i).allFinite() || (roles == 6 && !c.pub.normals.col(i).allFinite())) {
        check_point(c, i);
      }
      c.spans.insert(c.spans.end(), fields_.begin(), fields_.end());
    }
  }

  // Reads `n` bytes of an element record (appended to `block`); `offset` counts them.
  void take(std::string& block, std::size_t n, std::int64_t& offset, const PlyElement& e,
            std::int64_t record) {
    const std::size_t at = block.size();
    block.resize(at + n);
    f_.in.read(&block[at], static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(f_.in.gcount()) != n) {
      throw Error(f_.path + ": truncated: element " + e.name + " " + std::to_string(record) +
                  " of " + std::to_string(e.count) + " (file ends at byte offset " +
                  std::to_string(offset + static_cast<std::int64_t>(f_.in.gcount())) + ")");
    }
    offset += static_cast<std::int64_t>(n);
  }

  void copy_binary_element(const PlyElement& e, std::int64_t& offset, std::ostream* out) {
    std::string block;
    const auto flush = [&] {
      if (out != nullptr) out->write(block.data(), static_cast<std::streamsize>(block.size()));
      block.clear();
    };
    for (std::int64_t r = 0; r < e.count; ++r) {
      for (const PlyProperty& p : e.properties) {
        if (!p.is_list) {
          take(block, scalar_size(p.type), offset, e, r);
          continue;
        }
        const std::size_t cs = scalar_size(p.count_type);
        take(block, cs, offset, e, r);
        const double items = decode_scalar(block.data() + block.size() - cs, p.count_type, swap_);
        if (items < 0) {
          throw Error(f_.path + ": element " + e.name + " " + std::to_string(r) +
                      ": negative list length at byte offset " +
                      std::to_string(offset - static_cast<std::int64_t>(cs)));
        }
        // In pieces: a (corrupt) count of 4e9 items must not allocate 16 GB.
        auto bytes = static_cast<std::uint64_t>(items) * scalar_size(p.type);
        while (bytes > 0) {
          const auto piece = static_cast<std::size_t>(std::min<std::uint64_t>(bytes, 1u << 20));
          take(block, piece, offset, e, r);
          bytes -= piece;
          if (block.size() >= (1u << 20)) flush();
        }
      }
      if (block.size() >= (1u << 20)) flush();
    }
    flush();
  }

  void copy_ascii_element(const PlyElement& e, std::ostream* out) {
    std::string line;
    for (std::int64_t r = 0; r < e.count; ++r) {
      if (!std::getline(f_.in, line)) {
        throw Error(f_.path + ": truncated: element " + e.name + " " + std::to_string(r) + " of " +
                    std::to_string(e.count) + " (end of file after line " +
                    std::to_string(line_number_) + ")");
      }
      ++line_number_;
      split_fields(line, false, fields_);
      std::size_t expected = 0;
      for (const PlyProperty& p : e.properties) {
        if (!p.is_list) {
          ++expected;
          continue;
        }
        std::int64_t items = -1;
        if (expected >= fields_.size() ||
            parse_number(field(line, fields_[expected]), items) != NumberError::kNone ||
            items < 0) {
          throw Error(f_.path + ":" + std::to_string(line_number_) + ": element " + e.name + " " +
                      std::to_string(r) + ": list length of \"" + p.name + "\" is not a count");
        }
        expected += 1 + static_cast<std::size_t>(items);
      }
      if (fields_.size() != expected) {
        throw Error(f_.path + ":" + std::to_string(line_number_) + ": element " + e.name + " " +
                    std::to_string(r) + ": " + std::to_string(fields_.size()) +
                    " values, expected " + std::to_string(expected));
      }
      if (out != nullptr) {
        out->write(line.data(), static_cast<std::streamsize>(line.size()));
        out->put('\n');
      }
    }
  }

  bool swap_;
  std::int64_t line_number_;
  std::vector<Span> fields_;
};

}  // namespace

std::unique_ptr<Reader> make_record_reader(InputFile& f, const Layout& l) {
  return std::make_unique<RecordReader>(f, l);
}

}  // namespace georient::point_cloud_internal
