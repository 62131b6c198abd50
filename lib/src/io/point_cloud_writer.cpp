// Point clouds: the writer of text, PLY and PCD outputs (the header from the format's file),
// splicing mapped coordinates into text records or encoding binary ones.
#include "point_cloud_internal.hpp"

#include "georient/error.hpp"

namespace georient::point_cloud_internal {

namespace {

class FieldWriter : public Writer {
 public:
  FieldWriter(const std::string& input_path, const Layout& in, PointCloudFormat out_format,
              std::ostream& out)
      : path_(input_path),
        in_(in),
        out_format_(out_format),
        out_(out),
        in_family_(family(in.format)),
        out_family_(family(out_format)),
        in_swap_(needs_swap(in.format)),
        out_swap_(needs_swap(out_format)),
        sep_(out_format == PointCloudFormat::kCsv ? ',' : ' ') {
    const std::size_t nf = in.fields.size();
    // Text gets x y z first; PLY and PCD keep the input's field order.
    if (out_family_ == Family::kText && in_family_ != Family::kText) {
      for (int k = 0; k < 3; ++k) order_.push_back(static_cast<std::size_t>(in.role[k]));
      for (std::size_t j = 0; j < nf; ++j) {
        if (in.fields[j].role < 0 || in.fields[j].role >= 3) order_.push_back(j);
      }
    } else {
      for (std::size_t j = 0; j < nf; ++j) order_.push_back(j);
    }
    for (std::size_t j = 0; j < nf; ++j) {
      const Field& f = in.fields[j];
      Scalar t = in_family_ == Family::kText ? Scalar::kFloat64 : f.type;
      if (f.role >= 0 && f.role < 3) t = Scalar::kFloat64;  // see the file comment
      if (f.scaled) t = Scalar::kFloat64;                   // raw * scale + add
      out_type_.push_back(t);
      if (out_family_ == Family::kPly && ply_scalar_name(t) == nullptr) {
        throw Error(path_ + ": field \"" + f.name +
                    "\" has a 64-bit integer type, which PLY cannot hold");
      }
      if (f.role >= 0) role_fields_.push_back(j);
    }
    splice_ = !is_binary(in.format) && !is_binary(out_format) && in_family_ == out_family_;
  }

  void write_header(std::int64_t num_points) override {
    const HeaderSpec h{in_, out_format_, order_, out_type_, sep_, num_points};
    write(out_family_ == Family::kText  ? text_header(h)
          : out_family_ == Family::kPly ? ply_header(h)
                                        : pcd_header(h));
  }

  void write_chunk(const Chunk& c) override {
    buffer_.clear();
    std::size_t pass = 0;
    for (Index i = 0; i < c.size; ++i) {
      for (; pass < c.passthrough.size() && c.passthrough[pass].before == i; ++pass) {
        write_pass(c.passthrough[pass]);
      }
      write_point(c, i);
    }
    for (; pass < c.passthrough.size(); ++pass) write_pass(c.passthrough[pass]);
    write(buffer_);
  }

  void write_trailing(const std::vector<Pass>& lines) override {
    buffer_.clear();
    for (const auto& p : lines) write_pass(p);
    write(buffer_);
  }

 private:
  void write(const std::string& s) { out_.write(s.data(), static_cast<std::streamsize>(s.size())); }

  // Comments, blank lines and the header of a text input: text output only.
  void write_pass(const Pass& p) {
    if (out_family_ != Family::kText) return;
    if (p.header && sep_ == ',' && p.line.find(',') == std::string::npos) {
      split_fields(p.line, false, scratch_fields_);
      for (std::size_t j = 0; j < scratch_fields_.size(); ++j) {
        if (j > 0) buffer_ += ',';
        buffer_ += field(p.line, scratch_fields_[j]);
      }
      buffer_ += '\n';
      return;
    }
    buffer_ += p.line;
    buffer_ += '\n';
  }

  void append_role(const Chunk& c, Index i, std::size_t j) {
    const int r = in_.fields[j].role;
    if (r < 3) return append_shortest(buffer_, c.pub.xyz(r, i));
    const double v = c.pub.normals(r - 3, i);
    if (out_type_[j] == Scalar::kFloat32) return append_shortest(buffer_, static_cast<float>(v));
    append_shortest(buffer_, v);
  }

  [[noreturn]] void bad_value(const Chunk& c, Index i, std::size_t j, std::string_view token) {
    const Field& f = in_.fields[j];
    if (in_family_ == Family::kText) {
      throw Error(where(in_, path_, c, i) + ": column " + std::to_string(j + 1) + " (" +
                  quoted(token) + "): not a number (" + family_name(out_family_) +
                  " output stores the column \"" + f.name + "\" as a double)");
    }
    throw Error(where(in_, path_, c, i) + ": " +
                (in_family_ == Family::kPly ? "property \"" : "field \"") + f.name + "\" (" +
                quoted(token) + "): not a value of its type");
  }

  double scaled_value(const char* record, const Field& f) const {
    return decode_scalar(record + f.offset, f.type, in_swap_) * f.scale + f.add;
  }

  void write_point(const Chunk& c, Index i) {
    const auto ui = static_cast<std::size_t>(i);
    const bool no_return = c.no_return_count > 0 && c.no_return[ui] != 0;
    if (no_return && out_family_ != Family::kPcd) {
      throw Error(where(in_, path_, c, i) +
                  ": a NaN \"no return\" point (PCL's marker for a missing measurement): only "
                  "PCD output can keep it, not " +
                  point_cloud_format_name(out_format_));
    }
    const std::size_t nf = in_.fields.size();
    if (splice_) {
      const std::string& line = c.lines[ui];
      const Span* spans = &c.spans[nf * ui];
      if (no_return) {
        buffer_ += line;
      } else if (sep_ == ',' && line.find(',') == std::string::npos) {
        for (std::size_t j = 0; j < nf; ++j) {  // whitespace-separated text -> csv
          if (j > 0) buffer_ += ',';
          if (in_.fields[j].role >= 0) {
            append_role(c, i, j);
          } else {
            buffer_ += field(line, spans[j]);
          }
        }
        if (!line.empty() && line.back() == '\r') buffer_ += '\r';
      } else {  // replace the coordinate and normal fields, copy every other byte
        std::size_t pos = 0;
        for (const std::size_t j : role_fields_) {
          buffer_.append(line, pos, spans[j].begin - pos);
          append_role(c, i, j);
          pos = spans[j].end;
        }
        buffer_.append(line, pos, std::string::npos);
      }
      buffer_ += '\n';
      return;
    }
    const char* record = is_binary(in_.format) ? c.raw.data() + ui * in_.record_size : nullptr;
    if (!is_binary(out_format_)) {
      for (std::size_t k = 0; k < order_.size(); ++k) {
        const std::size_t j = order_[k];
        if (k > 0) buffer_ += sep_;
        const int role = in_.fields[j].role;
        if (role >= 0 && !(no_return && role >= 3)) {
          append_role(c, i, j);
        } else if (record != nullptr && in_.fields[j].scaled) {
          append_shortest(buffer_, scaled_value(record, in_.fields[j]));
        } else if (record != nullptr) {
          append_scalar_text(record + in_.fields[j].offset, in_.fields[j].type, in_swap_, buffer_);
        } else {
          const std::string_view token = field(c.lines[ui], c.spans[nf * ui + j]);
          scratch_.clear();
          if (out_family_ != Family::kText && !store_token(token, out_type_[j], false, scratch_)) {
            bad_value(c, i, j, token);
          }
          buffer_ += token;
        }
      }
      buffer_ += '\n';
      return;
    }
    for (const std::size_t j : order_) {
      const Field& f = in_.fields[j];
      if (f.role >= 0 && f.role < 3) {
        store(c.pub.xyz(f.role, i), out_swap_, buffer_);
      } else if (f.role >= 3 && !no_return) {
        const double v = c.pub.normals(f.role - 3, i);
        if (out_type_[j] == Scalar::kFloat32) {
          store(static_cast<float>(v), out_swap_, buffer_);
        } else {
          store(v, out_swap_, buffer_);
        }
      } else if (record != nullptr && f.scaled) {
        store(scaled_value(record, f), out_swap_, buffer_);
      } else if (record != nullptr) {
        const std::size_t size = scalar_size(f.type);
        const char* src = record + f.offset;
        if (in_swap_ == out_swap_ || size == 1) {
          buffer_.append(src, size);  // same byte order: byte for byte
        } else {
          char bytes[8];
          std::memcpy(bytes, src, size);
          std::reverse(bytes, bytes + size);
          buffer_.append(bytes, size);
        }
      } else {
        const std::string_view token = field(c.lines[ui], c.spans[nf * ui + j]);
        if (!store_token(token, out_type_[j], out_swap_, buffer_)) bad_value(c, i, j, token);
      }
    }
  }

  std::string path_;
  const Layout& in_;
  PointCloudFormat out_format_;
  std::ostream& out_;
  Family in_family_, out_family_;
  bool in_swap_, out_swap_;
  char sep_;
  bool splice_ = false;
  std::vector<std::size_t> order_;        // output field order (input field indices)
  std::vector<Scalar> out_type_;          // per input field: its type in the output
  std::vector<std::size_t> role_fields_;  // fields with a role, in line order
  std::string buffer_, scratch_;
  std::vector<Span> scratch_fields_;
};

}  // namespace

std::unique_ptr<Writer> make_field_writer(const std::string& input_path, const Layout& in,
                                          PointCloudFormat out_format, std::ostream& out) {
  return std::make_unique<FieldWriter>(input_path, in, out_format, out);
}

}  // namespace georient::point_cloud_internal
