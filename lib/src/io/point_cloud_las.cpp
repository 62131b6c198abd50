// Point clouds, ASPRS LAS 1.0-1.4 (written from the LAS 1.4 R15 specification): the header of an
// input, its reader and the writer of a LAS output from any input.
//
// A LAS record is fixed fields at fixed offsets; X, Y, Z are int32 scaled by the header's scale
// and offset. Reading decodes them to doubles and keeps the raw records (Chunk::raw); writing
// copies every byte of a LAS record but its first 12 (X, Y, Z), so every attribute (intensity,
// return bits, classification, flags, scan angle, user data, point source id, GPS time, RGB,
// NIR, wave packets, extra bytes) survives byte for byte. The header is written last (bounds,
// counts by return), the output being seekable (AtomicOutputFile's temporary).
#include <cmath>
#include <ctime>
#include <limits>

#include "georient/error.hpp"
#include "point_cloud_internal.hpp"

namespace georient::point_cloud_internal {

struct LasVlr {
  std::string user_id;
  std::uint16_t record_id = 0;
  std::string bytes;  // the whole record, its 54-byte header included
};

struct LasEvlr {
  std::int64_t position = 0;  // of its 60-byte header in the file
  std::int64_t size = 0;      // header included
  std::string user_id;
  std::uint16_t record_id = 0;
};

struct LasInfo {
  int minor = 2;
  std::string header;  // the input's header bytes (header size)
  int point_format = 0;
  std::size_t record_length = 0;
  std::uint64_t count = 0;
  std::uint16_t global_encoding = 0;
  std::array<double, 3> scale{}, offset{}, min{}, max{};
  std::vector<LasVlr> vlrs;
  std::string after_vlrs;  // bytes between the last VLR and the point data
  std::int64_t point_end = 0;
  std::uint64_t waveform_start = 0;
  std::vector<LasEvlr> evlrs;
};

namespace {

constexpr std::size_t kBaseLength[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

std::size_t standard_header_size(int minor) { return minor >= 4 ? 375 : minor == 3 ? 235 : 227; }

const bool kSwap = !host_is_little_endian();  // LAS is little-endian

template <typename T>
T get(const std::string& s, std::size_t at) {
  return load<T>(s.data() + at, kSwap);
}

template <typename T>
void put(std::string& s, std::size_t at, T v) {
  std::string b;
  store(v, kSwap, b);
  s.replace(at, sizeof(T), b);
}

std::string c_string(const std::string& s, std::size_t at, std::size_t n) {
  std::string r = s.substr(at, n);
  return r.substr(0, r.find('\0'));
}

// GeoTIFF keys, their doubles and ASCII, the OGC math-transform WKT and the coordinate-system WKT.
bool is_crs_record(const std::string& user_id, std::uint16_t id) {
  return user_id == "LASF_Projection" &&
         (id == 2111 || id == 2112 || id == 34735 || id == 34736 || id == 34737);
}

[[noreturn]] void refuse_laz(const std::string& path, const std::string& why) {
  throw Error(path + ": LAZ (LASzip-compressed LAS, " + why +
              ") is not supported: Debian 12 packages no LASzip library; decompress it first "
              "(e.g. `laszip -i in.laz -o in.las` or `pdal translate in.laz in.las`)");
}

void add_field(Layout& l, const char* name, Scalar t, std::size_t offset) {
  Field f;
  f.name = name;
  f.type = t;
  f.offset = offset;
  l.fields.push_back(f);
}

// The fields of a point data record format (LAS 1.4 R15 tables 7-17), then the extra bytes.
void las_fields(Layout& l, int format, std::size_t record_length, const std::string& descriptors) {
  add_field(l, "x", Scalar::kInt32, 0);
  add_field(l, "y", Scalar::kInt32, 4);
  add_field(l, "z", Scalar::kInt32, 8);
  add_field(l, "intensity", Scalar::kUInt16, 12);
  std::size_t at = 0;
  if (format <= 5) {
    add_field(l, "return_bits", Scalar::kUInt8, 14);     // return number, count, scan dir, edge
    add_field(l, "classification", Scalar::kUInt8, 15);  // class and its 3 flag bits
    add_field(l, "scan_angle_rank", Scalar::kInt8, 16);
    add_field(l, "user_data", Scalar::kUInt8, 17);
    add_field(l, "point_source_id", Scalar::kUInt16, 18);
    at = 20;
    if (format == 1 || format >= 3) {
      add_field(l, "gps_time", Scalar::kFloat64, at);
      at += 8;
    }
  } else {
    add_field(l, "return_bits", Scalar::kUInt8, 14);  // return number, number of returns
    add_field(l, "flag_bits", Scalar::kUInt8, 15);    // class flags, channel, scan dir, edge
    add_field(l, "classification", Scalar::kUInt8, 16);
    add_field(l, "user_data", Scalar::kUInt8, 17);
    add_field(l, "scan_angle", Scalar::kInt16, 18);
    add_field(l, "point_source_id", Scalar::kUInt16, 20);
    add_field(l, "gps_time", Scalar::kFloat64, 22);
    at = 30;
  }
  if (format == 2 || format == 3 || format == 5 || format == 7 || format == 8 || format == 10) {
    add_field(l, "red", Scalar::kUInt16, at);
    add_field(l, "green", Scalar::kUInt16, at + 2);
    add_field(l, "blue", Scalar::kUInt16, at + 4);
    at += 6;
  }
  if (format == 8 || format == 10) {
    add_field(l, "nir", Scalar::kUInt16, at);
    at += 2;
  }
  if (format == 4 || format == 5 || format == 9 || format == 10) {
    add_field(l, "wave_packet_index", Scalar::kUInt8, at);
    add_field(l, "wave_packet_offset", Scalar::kUInt64, at + 1);
    add_field(l, "wave_packet_size", Scalar::kUInt32, at + 9);
    add_field(l, "wave_return_location", Scalar::kFloat32, at + 13);
    add_field(l, "wave_xt", Scalar::kFloat32, at + 17);
    add_field(l, "wave_yt", Scalar::kFloat32, at + 21);
    add_field(l, "wave_zt", Scalar::kFloat32, at + 25);
    at += 29;
  }
  // Extra bytes named and typed by an extra-bytes VLR (192-byte descriptors; types 1-10 are the
  // scalars; options bit 3 / bit 4: a scale at byte 112 / an offset at byte 136 of the
  // descriptor, value = raw * scale + offset), the rest one byte each.
  static constexpr Scalar kTypes[10] = {
      Scalar::kUInt8, Scalar::kInt8,   Scalar::kUInt16, Scalar::kInt16,   Scalar::kUInt32,
      Scalar::kInt32, Scalar::kUInt64, Scalar::kInt64,  Scalar::kFloat32, Scalar::kFloat64};
  for (std::size_t d = 0; d + 192 <= descriptors.size(); d += 192) {
    const int type = static_cast<unsigned char>(descriptors[d + 2]);
    const std::string name = c_string(descriptors, d + 4, 32);
    if (type < 1 || type > 10 || name.empty() || at + scalar_size(kTypes[type - 1]) > record_length)
      break;
    Field f;
    f.name = name;
    f.type = kTypes[type - 1];
    f.offset = at;
    const int options = static_cast<unsigned char>(descriptors[d + 3]);
    if ((options & 8) != 0) f.scale = get<double>(descriptors, d + 112);
    if ((options & 16) != 0) f.add = get<double>(descriptors, d + 136);
    f.scaled = (options & 24) != 0;
    l.fields.push_back(f);
    at += scalar_size(f.type);
  }
  for (std::size_t b = at; b < record_length; ++b) {
    Field f;
    f.name = "extra_byte_" + std::to_string(b - at);
    f.type = Scalar::kUInt8;
    f.offset = b;
    l.fields.push_back(f);
  }
  l.record_size = record_length;
}

}  // namespace

Layout read_las_header(InputFile& f) {
  const std::string& path = f.path;
  const auto bad = [&](std::size_t byte, const std::string& what) {
    return Error(path + ": bad LAS header: byte " + std::to_string(byte) + ": " + what);
  };
  f.in.seekg(0, std::ios::end);
  const std::int64_t file_size = static_cast<std::int64_t>(f.in.tellg());
  f.in.seekg(0);
  auto info = std::make_shared<LasInfo>();
  std::string& h = info->header;
  h.resize(227);
  f.in.read(h.data(), 227);
  if (f.in.gcount() != 227) {
    throw Error(path + ": truncated LAS header: the file has " + std::to_string(file_size) +
                " bytes, a LAS header at least 227");
  }
  const int major = static_cast<unsigned char>(h[24]);
  const int minor = static_cast<unsigned char>(h[25]);
  if (major != 1 || minor > 4) {
    throw bad(24, "LAS version " + std::to_string(major) + "." + std::to_string(minor) +
                      " (1.0 to 1.4 are read)");
  }
  info->minor = minor;
  const std::size_t header_size = get<std::uint16_t>(h, 94);
  if (header_size < standard_header_size(minor)) {
    throw bad(94, "header size " + std::to_string(header_size) + ", a LAS 1." +
                      std::to_string(minor) + " header has " +
                      std::to_string(standard_header_size(minor)) + " bytes");
  }
  h.resize(header_size);
  f.in.read(h.data() + 227, static_cast<std::streamsize>(header_size - 227));
  if (static_cast<std::size_t>(f.in.gcount()) != header_size - 227) {
    throw Error(path + ": truncated LAS header: header size " + std::to_string(header_size) +
                ", the file has " + std::to_string(file_size) + " bytes");
  }
  const int format_byte = static_cast<unsigned char>(h[104]);
  if ((format_byte & 0xC0) != 0) {
    refuse_laz(path, "point data format byte " + std::to_string(format_byte) +
                         " has the compression bit set");
  }
  if (format_byte > 10) {
    throw bad(104, "point data format " + std::to_string(format_byte) + " (LAS has 0 to 10)");
  }
  if (format_byte >= 6 && minor < 4) {
    throw bad(104, "point data format " + std::to_string(format_byte) + " needs LAS 1.4, the " +
                       "header says 1." + std::to_string(minor));
  }
  info->point_format = format_byte;
  info->record_length = get<std::uint16_t>(h, 105);
  if (info->record_length < kBaseLength[format_byte]) {
    throw bad(105, "point data record length " + std::to_string(info->record_length) +
                       " is smaller than format " + std::to_string(format_byte) + "'s " +
                       std::to_string(kBaseLength[format_byte]) + " bytes");
  }
  info->global_encoding = get<std::uint16_t>(h, 6);
  const std::uint32_t legacy = get<std::uint32_t>(h, 107);
  info->count = legacy;
  if (minor >= 4) {
    info->count = get<std::uint64_t>(h, 247);
    if (legacy != 0 && legacy != info->count) {
      throw bad(107, "legacy point count " + std::to_string(legacy) + " differs from the point " +
                         "count " + std::to_string(info->count) + " at byte 247");
    }
  }
  const char* axis = "xyz";
  for (int k = 0; k < 3; ++k) {
    info->scale[k] = get<double>(h, 131 + 8 * k);
    info->offset[k] = get<double>(h, 155 + 8 * k);
    info->max[k] = get<double>(h, 179 + 16 * k);
    info->min[k] = get<double>(h, 187 + 16 * k);
    if (!(info->scale[k] > 0.0) || !std::isfinite(info->scale[k])) {
      throw bad(131 + 8 * k, std::string(1, axis[k]) + " scale factor " +
                                 text::shortest(info->scale[k]) + " is not a positive number");
    }
    if (!std::isfinite(info->offset[k])) {
      throw bad(155 + 8 * k, std::string(1, axis[k]) + " offset is not finite");
    }
  }
  const std::uint32_t point_offset = get<std::uint32_t>(h, 96);
  if (point_offset < header_size) {
    throw bad(96, "offset to point data " + std::to_string(point_offset) +
                      " is inside the header (" + std::to_string(header_size) + " bytes)");
  }
  // VLRs: between the header and the point data.
  const std::uint32_t num_vlrs = get<std::uint32_t>(h, 100);
  std::int64_t pos = static_cast<std::int64_t>(header_size);
  for (std::uint32_t v = 0; v < num_vlrs; ++v) {
    LasVlr r;
    r.bytes.resize(54);
    if (pos + 54 > point_offset) {
      throw Error(path + ": VLR " + std::to_string(v + 1) + " of " + std::to_string(num_vlrs) +
                  " (byte " + std::to_string(pos) + ") runs past the start of the point data " +
                  "(byte " + std::to_string(point_offset) + ")");
    }
    f.in.read(r.bytes.data(), 54);
    const std::size_t length = get<std::uint16_t>(r.bytes, 20);
    if (pos + 54 + static_cast<std::int64_t>(length) > point_offset || !f.in) {
      throw Error(path + ": VLR " + std::to_string(v + 1) + " of " + std::to_string(num_vlrs) +
                  " (byte " + std::to_string(pos) + ", " + std::to_string(length) +
                  " bytes of data) runs past the start of the point data (byte " +
                  std::to_string(point_offset) + ")");
    }
    r.bytes.resize(54 + length);
    f.in.read(r.bytes.data() + 54, static_cast<std::streamsize>(length));
    r.user_id = c_string(r.bytes, 2, 16);
    r.record_id = get<std::uint16_t>(r.bytes, 18);
    if (r.user_id == "laszip encoded") refuse_laz(path, "it has a LASzip VLR");
    info->vlrs.push_back(std::move(r));
    pos += static_cast<std::int64_t>(54 + length);
  }
  info->after_vlrs.resize(static_cast<std::size_t>(point_offset - pos));
  f.in.read(info->after_vlrs.data(), static_cast<std::streamsize>(info->after_vlrs.size()));
  if (!f.in) throw Error(path + ": truncated LAS file: it ends before the point data");
  // The point data, then (1.3, 1.4) EVLRs up to the end of the file.
  const auto length = static_cast<std::int64_t>(info->record_length);
  const std::int64_t have = file_size > point_offset ? (file_size - point_offset) / length : 0;
  if (static_cast<std::uint64_t>(have) < info->count) {
    throw Error(path + ": truncated: the header states " + std::to_string(info->count) +
                " points of " + std::to_string(length) + " bytes from byte " +
                std::to_string(point_offset) + ", the file (" + std::to_string(file_size) +
                " bytes) ends in point " + std::to_string(have) + " (byte offset " +
                std::to_string(point_offset + have * length) + ")");
  }
  info->point_end = point_offset + static_cast<std::int64_t>(info->count) * length;
  if (minor >= 3) info->waveform_start = get<std::uint64_t>(h, 227);
  std::uint64_t evlr_start = 0;
  std::uint32_t evlr_count = 0;
  if (minor >= 4) {
    evlr_start = get<std::uint64_t>(h, 235);
    evlr_count = get<std::uint32_t>(h, 243);
  }
  pos = info->point_end;
  if (pos < file_size && minor < 3) {
    throw Error(path + ": data after the last point record, at byte offset " + std::to_string(pos) +
                " (the header states " + std::to_string(info->count) +
                " points; does it under-count them?)");
  }
  if (minor >= 4 && evlr_count > 0 && static_cast<std::int64_t>(evlr_start) != pos) {
    throw bad(235, "the first EVLR is at byte " + std::to_string(evlr_start) +
                       ", the point data end at byte " + std::to_string(pos));
  }
  f.in.seekg(pos);
  while (pos < file_size) {
    std::string e(60, '\0');
    f.in.read(e.data(), 60);
    const std::uint64_t n = f.in.gcount() == 60 ? get<std::uint64_t>(e, 20) : 0;
    if (f.in.gcount() != 60 || n > static_cast<std::uint64_t>(file_size - pos - 60)) {
      throw Error(path + ": byte offset " + std::to_string(pos) + ": " +
                  std::to_string(file_size - pos) +
                  " bytes after the point data that are not a whole EVLR (the header states " +
                  std::to_string(info->count) + " points; does it under-count them?)");
    }
    LasEvlr r;
    r.position = pos;
    r.size = 60 + static_cast<std::int64_t>(n);
    r.user_id = c_string(e, 2, 16);
    r.record_id = get<std::uint16_t>(e, 18);
    info->evlrs.push_back(r);
    pos += r.size;
    f.in.seekg(pos);
  }
  if (minor >= 4 && info->evlrs.size() != evlr_count) {
    throw bad(243, std::to_string(evlr_count) + " EVLRs stated, " +
                       std::to_string(info->evlrs.size()) + " found after the point data");
  }
  f.in.clear();
  f.in.seekg(point_offset);
  Layout l;
  l.format = PointCloudFormat::kLas;
  std::string descriptors;
  for (const LasVlr& v : info->vlrs) {
    if (v.user_id == "LASF_Spec" && v.record_id == 4) descriptors = v.bytes.substr(54);
  }
  las_fields(l, info->point_format, info->record_length, descriptors);
  l.count = static_cast<std::int64_t>(info->count);
  l.data_offset = point_offset;
  l.las = info;
  assign_roles(l, path);
  return l;
}

namespace {

class LasReader : public Reader {
 public:
  LasReader(InputFile& f, const Layout& l) : Reader(f, l), info_(*l.las) {}

  bool read_chunk(Chunk& c, Index max_points) override {
    const Index n = static_cast<Index>(std::min<std::int64_t>(max_points, l_.count - read_));
    c.start(l_, std::max<Index>(n, 0), read_);
    if (n <= 0) return false;
    const std::size_t bytes = static_cast<std::size_t>(n) * info_.record_length;
    c.raw.resize(bytes);
    f_.in.read(c.raw.data(), static_cast<std::streamsize>(bytes));
    if (static_cast<std::size_t>(f_.in.gcount()) != bytes) {
      throw Error(f_.path + ": read error or truncated in point " +
                  std::to_string(read_ + static_cast<std::int64_t>(f_.in.gcount()) /
                                             static_cast<std::int64_t>(info_.record_length)));
    }
    for (Index i = 0; i < n; ++i) {
      const char* r = c.raw.data() + static_cast<std::size_t>(i) * info_.record_length;
      for (int k = 0; k < 3; ++k) {
        c.pub.xyz(k, i) = load<std::int32_t>(r + 4 * k, kSwap) * info_.scale[k] + info_.offset[k];
      }
      for (int k = 0; k < 3 && l_.has_normals(); ++k) {  // extra bytes nx ny nz (float, double)
        const Field& fd = l_.fields[static_cast<std::size_t>(l_.role[3 + k])];
        c.pub.normals(k, i) = decode_scalar(r + fd.offset, fd.type, kSwap);
      }
    }
    c.size = n;
    read_ += n;
    c.finish_points(l_);
    return true;
  }

  void finish(std::ostream*) override {
    if (f_.in.bad()) throw Error(f_.path + ": read error");
  }

 private:
  const LasInfo& info_;
};

std::uint8_t extra_bytes_type(Scalar t) {
  switch (t) {
    case Scalar::kUInt8:
      return 1;
    case Scalar::kInt8:
      return 2;
    case Scalar::kUInt16:
      return 3;
    case Scalar::kInt16:
      return 4;
    case Scalar::kUInt32:
      return 5;
    case Scalar::kInt32:
      return 6;
    case Scalar::kUInt64:
      return 7;
    case Scalar::kInt64:
      return 8;
    case Scalar::kFloat32:
      return 9;
    case Scalar::kFloat64:
      return 10;
  }
  return 0;
}

std::string vlr(const std::string& user_id, std::uint16_t id, const std::string& description,
                const std::string& data) {
  std::string r(54, '\0');
  r.replace(2, std::min<std::size_t>(user_id.size(), 16), user_id.substr(0, 16));
  put<std::uint16_t>(r, 18, id);
  put<std::uint16_t>(r, 20, static_cast<std::uint16_t>(data.size()));
  r.replace(22, std::min<std::size_t>(description.size(), 32), description.substr(0, 32));
  return r + data;
}

class LasWriter : public Writer {
 public:
  LasWriter(const std::string& input_path, const Layout& in, const PointCloudMap& map,
            const PointCloudOptions& options, std::ostream& out)
      : path_(input_path),
        in_(in),
        las_(in.las.get()),
        map_(map),
        wkt_(options.las_crs_wkt),
        resolution_(options.las_resolution),
        out_(out) {
    for (int k = 0; k < 3; ++k) {
      if (!(resolution_[k] > 0.0) || !std::isfinite(resolution_[k])) {
        throw Error("transform_point_cloud: las_resolution must be positive");
      }
    }
    if (las_ != nullptr) {
      format_ = las_->point_format;
      record_length_ = las_->record_length;
      minor_ = wkt_.empty() ? las_->minor : 4;
      for (const LasVlr& v : las_->vlrs) {
        if (is_crs_record(v.user_id, v.record_id)) {
          dropped_crs_ = true;
        } else {
          vlrs_.push_back(v.bytes);
        }
      }
      for (const LasEvlr& e : las_->evlrs) {
        if (is_crs_record(e.user_id, e.record_id)) dropped_crs_ = true;
      }
      if (dropped_crs_ && wkt_.empty()) {
        notes.push_back(input_path +
                        ": its CRS records (GeoTIFF keys / WKT) no longer describe the mapped "
                        "coordinates and were not copied: the output frame has no CRS");
      }
    } else {
      // Any other input: point format 0 (LAS 1.4), the fields after x y z as extra bytes
      // described by an extra-bytes VLR, so that nothing is lost (normals included).
      format_ = 0;
      minor_ = 4;
      record_length_ = 20;
      std::string descriptors;
      for (std::size_t j = 0; j < in.fields.size(); ++j) {
        const Field& f = in.fields[j];
        if (f.role >= 0 && f.role < 3) continue;
        const Scalar t = family(in.format) == Family::kText ? Scalar::kFloat64 : f.type;
        if (f.name.size() > 32) {
          throw Error(input_path + ": field \"" + f.name +
                      "\": LAS extra-byte names have at most 32 characters");
        }
        extras_.push_back({j, t});
        record_length_ += scalar_size(t);
        std::string d(192, '\0');
        d[2] = static_cast<char>(extra_bytes_type(t));
        d.replace(4, f.name.size(), f.name);
        const std::string what = f.role >= 3 ? "normal (mapped)" : "from the input";
        d.replace(160, what.size(), what);
        descriptors += d;
      }
      if (record_length_ > 65535) throw Error(input_path + ": too many fields for a LAS record");
      if (!extras_.empty()) vlrs_.push_back(vlr("LASF_Spec", 4, "extra bytes", descriptors));
    }
    if (!wkt_.empty()) {
      if (wkt_.size() + 1 > 65535) throw Error("the output CRS's WKT is too long for a LAS VLR");
      vlrs_.push_back(vlr("LASF_Projection", 2112, "OGC WKT coordinate system", wkt_ + '\0'));
    }
    header_size_ = standard_header_size(minor_);
    extra_header_ = las_ != nullptr ? las_->header.substr(standard_header_size(las_->minor)) : "";
    point_offset_ = static_cast<std::int64_t>(header_size_ + extra_header_.size());
    for (const std::string& v : vlrs_) point_offset_ += static_cast<std::int64_t>(v.size());
    if (las_ != nullptr) point_offset_ += static_cast<std::int64_t>(las_->after_vlrs.size());
    for (int k = 0; k < 3; ++k) {
      lo_[k] = std::numeric_limits<std::int32_t>::max();
      hi_[k] = std::numeric_limits<std::int32_t>::min();
    }
  }

  void write_header(std::int64_t) override {
    // Refused before a byte is written: a pipe would get a header of zeros and no error later.
    if (!out_.seekp(0)) throw Error(kNotSeekable);
    write(std::string(header_size_, '\0') + extra_header_);
    for (const std::string& v : vlrs_) write(v);
    if (las_ != nullptr) {
      write(las_->after_vlrs);
      choose_from_header();
    }
  }

  void write_chunk(const Chunk& c) override {
    if (points_ == 0 && c.size > 0 && chosen_from_header_ && !inside_header_box(c)) {
      chosen_ = false;  // a header box that does not hold the points: no bound
    }
    if (!chosen_ && c.size > 0) {
      try {
        choose_from_points(c);
      } catch (const Error&) {
        if (!header_refusal_.empty()) throw Error(header_refusal_);
        throw;
      }
    }
    buffer_.clear();
    std::string ints;
    for (Index i = 0; i < c.size; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      if (c.no_return_count > 0 && c.no_return[ui] != 0) {
        throw Error(where(in_, path_, c, i) +
                    ": a NaN \"no return\" point (PCL's marker for a missing measurement): only "
                    "PCD output can keep it, not LAS");
      }
      const std::size_t start = buffer_.size();
      if (las_ != nullptr) {
        buffer_.append(c.raw, ui * record_length_, record_length_);
      } else {
        buffer_.append(20, '\0');
      }
      ints.clear();
      for (int k = 0; k < 3; ++k) {
        const double x = c.pub.xyz(k, i);
        const double q = std::round((x - offset_[k]) / scale_[k]);
        if (!(q >= kMin && q <= kMax)) {
          throw Error(where(in_, path_, c, i) + ": the mapped " + "xyz"[k] + " " +
                      text::shortest(x) + " is outside what LAS holds at scale " +
                      text::shortest_fixed(scale_[k]) + " and offset " +
                      text::shortest(offset_[k]) + " (" + range_text(k) + "; " + chosen_from_ +
                      ")" +
                      (header_refusal_.empty() ? "" : "; before streaming: " + header_refusal_));
        }
        const auto v = static_cast<std::int32_t>(q);
        lo_[k] = std::min(lo_[k], v);
        hi_[k] = std::max(hi_[k], v);
        store(v, kSwap, ints);
      }
      buffer_.replace(start, 12, ints);
      if (las_ != nullptr && in_.has_normals()) {  // mapped normals in their extra bytes
        for (int k = 0; k < 3; ++k) {
          const Field& fd = in_.fields[static_cast<std::size_t>(in_.role[3 + k])];
          std::string v;
          if (fd.type == Scalar::kFloat32) {
            store(static_cast<float>(c.pub.normals(k, i)), kSwap, v);
          } else {
            store(c.pub.normals(k, i), kSwap, v);
          }
          buffer_.replace(start + fd.offset, v.size(), v);
        }
      }
      if (las_ == nullptr) append_extras(c, i);
      const int ret = las_ == nullptr ? 0
                      : format_ <= 5  ? (static_cast<unsigned char>(buffer_[start + 14]) & 7)
                                      : (static_cast<unsigned char>(buffer_[start + 14]) & 15);
      if (ret >= 1) ++by_return_[static_cast<std::size_t>(ret - 1)];
    }
    points_ += static_cast<std::uint64_t>(c.size);
    write(buffer_);
  }

  void write_trailing(const std::vector<Pass>&) override {}

  void finish() override {
    if (!chosen_) choose_default();
    std::uint64_t waveform_out = 0;
    std::uint64_t evlr_start = 0;
    std::uint32_t evlr_count = 0;
    std::int64_t pos = point_offset_ + static_cast<std::int64_t>(points_ * record_length_);
    if (las_ != nullptr && !las_->evlrs.empty()) {
      InputFile f(path_);
      std::string bytes;
      for (const LasEvlr& e : las_->evlrs) {
        if (is_crs_record(e.user_id, e.record_id)) continue;
        if (evlr_count == 0) evlr_start = static_cast<std::uint64_t>(pos);
        if (static_cast<std::uint64_t>(e.position) == las_->waveform_start) {
          waveform_out = static_cast<std::uint64_t>(pos);
        }
        f.in.seekg(e.position);
        for (std::int64_t left = e.size; left > 0;) {
          const auto n = static_cast<std::size_t>(std::min<std::int64_t>(left, 1 << 20));
          bytes.resize(n);
          f.in.read(bytes.data(), static_cast<std::streamsize>(n));
          if (static_cast<std::size_t>(f.in.gcount()) != n) {
            throw Error(path_ + ": read error in the EVLR at byte " + std::to_string(e.position));
          }
          write(bytes);
          left -= static_cast<std::int64_t>(n);
        }
        pos += e.size;
        ++evlr_count;
      }
    }
    if (las_ != nullptr && las_->waveform_start != 0 && waveform_out == 0) {
      notes.push_back(path_ + ": the header's start of waveform data (byte " +
                      std::to_string(las_->waveform_start) +
                      ") is not an EVLR; the output states none");
    }
    if (minor_ < 4 && evlr_count > 0 && waveform_out == 0) {
      throw Error(path_ + ": EVLRs other than waveform data need LAS 1.4");
    }
    std::string h = header(waveform_out, evlr_start, evlr_count);
    out_.flush();
    if (!out_.seekp(0)) throw Error(kNotSeekable);
    write(h);
    out_.flush();
  }

 private:
  static constexpr const char* kNotSeekable =
      "LAS output must be a regular file (not a pipe): its header is written after the points";
  static constexpr double kMin = std::numeric_limits<std::int32_t>::min();
  static constexpr double kMax = std::numeric_limits<std::int32_t>::max();

  void write(const std::string& s) { out_.write(s.data(), static_cast<std::streamsize>(s.size())); }

  std::string range_text(int k) const {
    return "the 32-bit integers reach " + text::shortest(offset_[k] + kMin * scale_[k]) + " to " +
           text::shortest(offset_[k] + kMax * scale_[k]);
  }

  void append_extras(const Chunk& c, Index i) {
    const auto ui = static_cast<std::size_t>(i);
    const std::size_t nf = in_.fields.size();
    const bool in_swap = needs_swap(in_.format);
    const char* record = is_binary(in_.format) ? c.raw.data() + ui * in_.record_size : nullptr;
    for (const auto& [j, t] : extras_) {
      const Field& f = in_.fields[j];
      if (f.role >= 3) {
        const double v = c.pub.normals(f.role - 3, i);
        if (t == Scalar::kFloat32) {
          store(static_cast<float>(v), kSwap, buffer_);
        } else {
          store(v, kSwap, buffer_);
        }
      } else if (record != nullptr) {
        const std::size_t size = scalar_size(t);
        char bytes[8];
        std::memcpy(bytes, record + f.offset, size);
        if (in_swap != kSwap) std::reverse(bytes, bytes + size);
        buffer_.append(bytes, size);
      } else {
        const std::string_view token = field(c.lines[ui], c.spans[nf * ui + j]);
        if (!store_token(token, t, kSwap, buffer_)) {
          throw Error(where(in_, path_, c, i) + ": column " + std::to_string(j + 1) + " (" +
                      quoted(token) + "): not a number (LAS output stores the column \"" + f.name +
                      "\" as a double extra byte field)");
        }
      }
    }
  }

  // Scale and offset for an output extent [lo, hi] per axis (`why` for the messages): the
  // input's scale when finer than the resolution and the extent fits at it, else the resolution.
  void choose(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
              const std::string& why) {
    chosen_ = true;
    chosen_from_ = why;
    for (int k = 0; k < 3; ++k) {
      const double pad = 1e-3 * (hi[k] - lo[k]);  // margin for a map that is not affine
      const double a = lo[k] - pad, b = hi[k] + pad;
      offset_[k] = std::round(0.5 * (a + b));
      const auto fits = [&](double s) {
        return (a - offset_[k]) / s >= kMin + 1 && (b - offset_[k]) / s <= kMax - 1;
      };
      std::vector<double> candidates;
      if (las_ != nullptr && las_->scale[k] < resolution_[k]) candidates.push_back(las_->scale[k]);
      candidates.push_back(resolution_[k]);
      bool ok = false;
      for (const double s : candidates) {
        if (fits(s)) {
          scale_[k] = s;
          ok = true;
          break;
        }
      }
      if (!ok) {
        throw Error(path_ + ": the mapped " + "xyz"[k] + " extent " + text::shortest(lo[k]) +
                    " to " + text::shortest(hi[k]) + " (" + why +
                    ") cannot be held in LAS's 32-bit integers at the scale " +
                    text::shortest_fixed(resolution_[k]) + " (at most " +
                    text::shortest(resolution_[k] * 4294967294.0) + " units wide)");
      }
    }
  }

  // Whether the first chunk's input points lie in the input header's box (to half a unit).
  bool inside_header_box(const Chunk& c) const {
    for (Index i = 0; i < c.size; ++i) {
      const char* r = c.raw.data() + static_cast<std::size_t>(i) * las_->record_length;
      for (int k = 0; k < 3; ++k) {
        const double x = load<std::int32_t>(r + 4 * k, kSwap) * las_->scale[k] + las_->offset[k];
        if (x < las_->min[k] - las_->scale[k] || x > las_->max[k] + las_->scale[k]) return false;
      }
    }
    return true;
  }

  void choose_from_header() {
    PointCloudChunk corners;
    corners.xyz.resize(3, 8);
    for (int c = 0; c < 8; ++c) {
      for (int k = 0; k < 3; ++k) corners.xyz(k, c) = (c >> k & 1) ? las_->max[k] : las_->min[k];
    }
    const Eigen::Matrix3Xd before = corners.xyz;
    try {
      map_(corners);
    } catch (const Error&) {
      return;  // e.g. a corner outside a UTM zone: decided from the first points instead
    }
    if (corners.xyz.cols() != 8 || !corners.xyz.allFinite()) return;
    if (corners.xyz == before) {  // the identity: keep the input's scale and offset
      chosen_ = true;
      scale_ = las_->scale;
      offset_ = las_->offset;
      chosen_from_ = "the input's scale and offset, kept by an identity map";
      return;
    }
    std::array<double, 3> lo{}, hi{};
    for (int k = 0; k < 3; ++k) {
      lo[k] = corners.xyz.row(k).minCoeff();
      hi[k] = corners.xyz.row(k).maxCoeff();
    }
    try {
      choose(lo, hi, "the input header's bounding box, mapped");
      chosen_from_header_ = true;
    } catch (const Error& e) {
      chosen_ = false;  // a wrong header box must not refuse a file whose points fit
      header_refusal_ = e.what();
    }
  }

  void choose_from_points(const Chunk& c) {
    std::array<double, 3> lo{}, hi{};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::numeric_limits<double>::infinity();
      hi[k] = -lo[k];
    }
    for (Index i = 0; i < c.size; ++i) {
      if (c.no_return_count > 0 && c.no_return[static_cast<std::size_t>(i)] != 0) continue;
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], c.pub.xyz(k, i));
        hi[k] = std::max(hi[k], c.pub.xyz(k, i));
      }
    }
    if (!std::isfinite(lo[0])) return choose_default();
    choose(lo, hi, "the offset was chosen from the first " + std::to_string(c.size) + " points");
  }

  void choose_default() {
    chosen_ = true;
    scale_ = resolution_;
    offset_ = {0.0, 0.0, 0.0};
  }

  std::string header(std::uint64_t waveform, std::uint64_t evlr_start, std::uint32_t evlrs) {
    std::string h(header_size_, '\0');
    h.replace(0, 4, "LASF");
    std::uint16_t ge = 0;
    if (las_ != nullptr) {
      h.replace(4, 20, las_->header.substr(4, 20));    // file source id, encoding, GUID
      h.replace(26, 32, las_->header.substr(26, 32));  // system identifier
      h.replace(90, 4, las_->header.substr(90, 4));    // creation day and year
      ge = las_->global_encoding;
    } else {
      const std::string id = "georient";
      h.replace(26, id.size(), id);
      const std::time_t now = std::time(nullptr);
      std::tm t{};
      gmtime_r(&now, &t);
      put<std::uint16_t>(h, 90, static_cast<std::uint16_t>(t.tm_yday + 1));
      put<std::uint16_t>(h, 92, static_cast<std::uint16_t>(t.tm_year + 1900));
    }
    ge = static_cast<std::uint16_t>(ge & ~16u);
    if (!wkt_.empty() || format_ >= 6) ge |= 16u;  // OGC WKT; formats 6-10 require it
    put<std::uint16_t>(h, 6, ge);
    h[24] = 1;
    h[25] = static_cast<char>(minor_);
    const std::string software = "georient";
    h.replace(58, 32, std::string(32, '\0'));
    h.replace(58, software.size(), software);
    put<std::uint16_t>(h, 94, static_cast<std::uint16_t>(header_size_));
    put<std::uint32_t>(h, 96, static_cast<std::uint32_t>(point_offset_));
    put<std::uint32_t>(h, 100, static_cast<std::uint32_t>(vlrs_.size()));
    h[104] = static_cast<char>(format_);
    put<std::uint16_t>(h, 105, static_cast<std::uint16_t>(record_length_));
    const bool legacy = format_ <= 5 && points_ <= std::numeric_limits<std::uint32_t>::max();
    if (minor_ < 4 && !legacy) throw Error(path_ + ": more points than LAS 1.3 can count");
    put<std::uint32_t>(h, 107, legacy ? static_cast<std::uint32_t>(points_) : 0u);
    for (int r = 0; r < 5; ++r) {
      put<std::uint32_t>(
          h, 111 + 4 * r,
          legacy ? static_cast<std::uint32_t>(by_return_[static_cast<std::size_t>(r)]) : 0u);
    }
    for (int k = 0; k < 3; ++k) {
      put<double>(h, 131 + 8 * k, scale_[k]);
      put<double>(h, 155 + 8 * k, offset_[k]);
      const double mx = points_ > 0 ? hi_[k] * scale_[k] + offset_[k] : 0.0;
      const double mn = points_ > 0 ? lo_[k] * scale_[k] + offset_[k] : 0.0;
      put<double>(h, 179 + 16 * k, mx);
      put<double>(h, 187 + 16 * k, mn);
    }
    if (minor_ >= 3) put<std::uint64_t>(h, 227, waveform);
    if (minor_ >= 4) {
      put<std::uint64_t>(h, 235, evlr_start);
      put<std::uint32_t>(h, 243, evlrs);
      put<std::uint64_t>(h, 247, points_);
      for (int r = 0; r < 15; ++r) put<std::uint64_t>(h, 255 + 8 * r, by_return_[r]);
    }
    return h;
  }

  std::string path_;
  const Layout& in_;
  const LasInfo* las_;
  const PointCloudMap& map_;
  std::string wkt_;
  std::array<double, 3> resolution_;
  std::ostream& out_;
  int format_ = 0;
  int minor_ = 4;
  std::size_t record_length_ = 20;
  std::vector<std::pair<std::size_t, Scalar>> extras_;  // non-LAS input: field, type
  std::vector<std::string> vlrs_;
  bool dropped_crs_ = false;
  std::size_t header_size_ = 375;
  std::string extra_header_;
  std::int64_t point_offset_ = 0;
  bool chosen_ = false;
  bool chosen_from_header_ = false;  // (not for the identity, which keeps the input's)
  std::string header_refusal_;       // the header's box, mapped, does not fit
  std::string chosen_from_;
  std::array<double, 3> scale_{}, offset_{};
  std::array<std::int32_t, 3> lo_{}, hi_{};
  std::uint64_t points_ = 0;
  std::array<std::uint64_t, 15> by_return_{};
  std::string buffer_;
};

}  // namespace

std::unique_ptr<Reader> make_las_reader(InputFile& f, const Layout& l) {
  return std::make_unique<LasReader>(f, l);
}

std::unique_ptr<Writer> make_las_writer(const std::string& input_path, const Layout& in,
                                        const PointCloudMap& map, const PointCloudOptions& options,
                                        std::ostream& out) {
  return std::make_unique<LasWriter>(input_path, in, map, options, out);
}

}  // namespace georient::point_cloud_internal
