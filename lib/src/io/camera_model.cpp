// Camera models: format names, detection, the dispatch to the format readers and writers.
#include "georient/camera_model.hpp"

#include <sys/stat.h>
#include <sys/types.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "camera_model_internal.hpp"
#include "georient/atomic_file.hpp"
#include "georient/error.hpp"
#include "georient/transform.hpp"
#include "text/text.hpp"

namespace georient {

namespace camera_io {

std::string_view trim(std::string_view s) { return text::trim(s); }

std::vector<std::string_view> split_blanks(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && text::is_blank(line[i])) ++i;
    const std::size_t b = i;
    while (i < line.size() && !text::is_blank(line[i])) ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
  return out;
}

std::vector<std::string_view> split_fields(std::string_view line, char delimiter) {
  if (delimiter == ' ') return split_blanks(line);
  std::vector<std::string_view> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = line.find(delimiter, b);
    out.push_back(trim(line.substr(b, e == std::string_view::npos ? e : e - b)));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  return out;
}

namespace {
// The message of a field that is not the number asked for, from the toolkit's cause.
[[noreturn]] void bad_number(text::NumberError e, std::string_view field, const std::string& where,
                             const char* what, const std::string& expected) {
  const std::string quoted = std::string(what) + " (\"" + std::string(field) + "\")";
  switch (e) {
    case text::NumberError::kOutOfRange:
      throw Error(where + ": " + quoted +
                  (expected.empty() ? " overflows a double" : " is not " + expected));
    case text::NumberError::kNotFinite:
      throw Error(where + ": " + quoted + " is not finite");
    default:
      throw Error(where + ": " + quoted + " is not " + (expected.empty() ? "a number" : expected));
  }
}
}  // namespace

double parse_double(std::string_view field, const std::string& where, const char* what) {
  double v = 0.0;
  const text::NumberError e = text::parse_finite(field, v);
  if (e != text::NumberError::kNone) bad_number(e, field, where, what, "");
  return v;
}

std::uint64_t parse_unsigned(std::string_view field, const std::string& where, const char* what,
                             std::uint64_t max) {
  const std::string expected =
      "an unsigned integer" +
      (max == ~std::uint64_t{0} ? std::string() : " <= " + std::to_string(max));
  std::uint64_t v = 0;
  const text::NumberError e = text::parse_number(field, v);
  if (e != text::NumberError::kNone) bad_number(e, field, where, what, expected);
  if (v > max) bad_number(text::NumberError::kOutOfRange, field, where, what, expected);
  return v;
}

std::int64_t parse_signed(std::string_view field, const std::string& where, const char* what) {
  std::int64_t v = 0;
  const text::NumberError e = text::parse_number(field, v);
  if (e != text::NumberError::kNone) bad_number(e, field, where, what, "an integer");
  return v;
}

std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw Error(path + ": read error");
  return s.str();
}

}  // namespace camera_io

namespace {

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
bool is_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool colmap_folder(const std::string& dir, const char* ext) {
  for (const char* f : {"cameras", "images", "points3D"}) {
    if (!is_file(dir + "/" + f + ext)) return false;
  }
  return true;
}

}  // namespace

namespace {
constexpr NameEntry<CameraModelFormat> kCameraModelFormatNames[] = {
    {CameraModelFormat::kColmapText, "colmap-text"},
    {CameraModelFormat::kColmapBinary, "colmap-bin"},
    {CameraModelFormat::kBundler, "bundler"},
    {CameraModelFormat::kPix4dEo, "pix4d"},
    {CameraModelFormat::kMetashapeOpk, "metashape"},
    {CameraModelFormat::kEoCsv, "eo-csv"},
};
}  // namespace

EnumNames<CameraModelFormat> camera_model_format_names() { return names(kCameraModelFormatNames); }
const char* camera_model_format_name(CameraModelFormat format) {
  return camera_model_format_names().name(format);
}
std::optional<CameraModelFormat> camera_model_format_from_name(std::string_view name) {
  return camera_model_format_names().from_name(name);
}

bool is_eo_table(CameraModelFormat format) {
  return format == CameraModelFormat::kPix4dEo || format == CameraModelFormat::kMetashapeOpk ||
         format == CameraModelFormat::kEoCsv;
}

Eigen::Matrix3d opencv_from_patb_flip() { return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal(); }

OmegaPhiKappa patb_angles_from_world_from_camera(const Eigen::Matrix3d& world_from_camera) {
  return omega_phi_kappa_from_rotation(world_from_camera * opencv_from_patb_flip());
}

Eigen::Matrix3d world_from_camera_from_patb_angles(const OmegaPhiKappa& opk) {
  return rotation_from_omega_phi_kappa(opk) * opencv_from_patb_flip();
}

std::optional<std::string> colmap_camera_model_name(int model_id) {
  static const char* const names[] = {"SIMPLE_PINHOLE",
                                      "PINHOLE",
                                      "SIMPLE_RADIAL",
                                      "RADIAL",
                                      "OPENCV",
                                      "OPENCV_FISHEYE",
                                      "FULL_OPENCV",
                                      "FOV",
                                      "SIMPLE_RADIAL_FISHEYE",
                                      "RADIAL_FISHEYE",
                                      "THIN_PRISM_FISHEYE"};
  if (model_id < 0 || model_id > 10) return std::nullopt;
  return std::string(names[model_id]);
}

std::optional<int> colmap_camera_model_id(std::string_view name) {
  for (int i = 0; i <= 10; ++i) {
    if (*colmap_camera_model_name(i) == name) return i;
  }
  return std::nullopt;
}

int colmap_camera_param_count(int model_id) {
  static const int counts[] = {3, 4, 4, 5, 8, 8, 12, 5, 4, 5, 12};
  return model_id < 0 || model_id > 10 ? -1 : counts[model_id];
}

long CameraModel::find_image(std::string_view name) const {
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (images[i].name == name) return static_cast<long>(i);
  }
  return -1;
}

std::optional<CameraModelFormat> detect_camera_model(const std::string& path) {
  if (is_directory(path)) {
    if (colmap_folder(path, ".txt")) return CameraModelFormat::kColmapText;
    if (colmap_folder(path, ".bin")) return CameraModelFormat::kColmapBinary;
    return std::nullopt;
  }
  // Regular files only: sniffing a FIFO or a device would eat input its real reader needs.
  if (!is_file(path)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string head(std::size_t{64} * 1024,
                   '\0');  // the first 64 KiB say it: a large file is never read
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (camera_io::trim(head.substr(0, head.find('\n'))).rfind("# Bundle file v0.3", 0) == 0) {
    return CameraModelFormat::kBundler;
  }
  try {
    return camera_io::sniff_eo_table(head, path);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

CameraModel read_camera_model(const std::string& path, std::optional<CameraModelFormat> format) {
  if (!format) format = detect_camera_model(path);
  if (!format) {
    throw Error(path +
                ": not a camera model (a COLMAP folder with cameras, images and points3D .txt or "
                ".bin; a bundle.out starting \"# Bundle file v0.3\"; or an exterior-orientation "
                "table with a header naming image, x, y, z, omega, phi, kappa)");
  }
  switch (*format) {
    case CameraModelFormat::kColmapText:
    case CameraModelFormat::kColmapBinary:
      if (!is_directory(path)) throw Error(path + ": a COLMAP model is a folder");
      return camera_io::read_colmap(path, *format == CameraModelFormat::kColmapBinary);
    case CameraModelFormat::kBundler:
      return camera_io::read_bundler(path);
    default:
      return camera_io::read_eo_table(path);
  }
}

std::optional<std::string> camera_model_conversion_refused(CameraModelFormat from,
                                                           CameraModelFormat to) {
  const bool colmap_from =
      from == CameraModelFormat::kColmapText || from == CameraModelFormat::kColmapBinary;
  const bool colmap_to =
      to == CameraModelFormat::kColmapText || to == CameraModelFormat::kColmapBinary;
  if (colmap_to && !colmap_from) {
    return std::string("a ") + camera_model_format_name(from) +
           " model cannot be written as COLMAP: it has no COLMAP intrinsics (cameras.txt)";
  }
  if (to == CameraModelFormat::kBundler && from != CameraModelFormat::kBundler) {
    return std::string("a ") + camera_model_format_name(from) +
           " model cannot be written as bundle.out: it has no Bundler intrinsics (f, k1, k2)";
  }
  if (is_eo_table(to) && from == CameraModelFormat::kBundler) {
    return std::string(
        "a bundle.out has no image names (they are in list.txt): it cannot be written as an "
        "exterior-orientation table");
  }
  return std::nullopt;
}

std::vector<std::pair<std::string, std::string>> camera_model_files(
    const CameraModel& model, const std::string& path, CameraModelFormat format,
    const std::vector<std::string>& comments) {
  if (const auto why = camera_model_conversion_refused(model.format, format)) {
    throw Error(path + ": " + *why);
  }
  switch (format) {
    case CameraModelFormat::kColmapText:
    case CameraModelFormat::kColmapBinary:
      return camera_io::colmap_files(model, path, format == CameraModelFormat::kColmapBinary,
                                     comments);
    case CameraModelFormat::kBundler:
      return {{path, camera_io::bundler_text(model, comments)}};
    default:
      return {{path, camera_io::eo_table_text(model, format, comments)}};
  }
}

std::vector<std::string> write_camera_model(const CameraModel& model, const std::string& path,
                                            CameraModelFormat format,
                                            const std::vector<std::string>& comments) {
  const auto files = camera_model_files(model, path, format, comments);
  if ((format == CameraModelFormat::kColmapText || format == CameraModelFormat::kColmapBinary) &&
      !is_directory(path)) {
    // An empty folder is not half a model: the files appear together or not at all.
    if (::mkdir(path.c_str(), 0777) != 0) {
      throw Error(path + ": cannot create the model folder: " + std::strerror(errno));
    }
  }
  write_files_atomically(files);
  std::vector<std::string> paths;
  paths.reserve(files.size());
  for (const auto& f : files) paths.push_back(f.first);
  return paths;
}

}  // namespace georient
