// Exterior-orientation tables: image, X, Y, Z, omega, phi, kappa (degrees, PATB convention;
// camera_model.hpp). Pix4D calibrated_external_camera_parameters.txt ("imageName X Y Z Omega Phi
// Kappa", blank-separated), Metashape's "Omega Phi Kappa" export ("# PhotoID, X, Y, Z, Omega,
// Phi, Kappa, r11, ..., r33" as a comment, tab-separated data), and any delimited table with a
// header naming those columns.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "camera_model_internal.hpp"
#include "georient/transform.hpp"

namespace georient::camera_io {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kMatrixTolerance = 1e-5;  // Metashape prints r11..r33 with 6 decimals

enum Role { kName, kX, kY, kZ, kOmega, kPhi, kKappa, kMatrix, kUnknown, kGeodetic };

std::string lower(std::string_view s) {
  std::string o(s);
  std::transform(o.begin(), o.end(), o.begin(), [](unsigned char c) { return std::tolower(c); });
  return o;
}

Role role(const std::string& n) {
  auto in = [&n](std::initializer_list<const char*> names) {
    return std::any_of(names.begin(), names.end(), [&n](const char* c) { return n == c; });
  };
  if (in({"imagename", "image", "image_name", "name", "id", "photoid", "photo", "label", "filename",
          "file"})) {
    return kName;
  }
  if (in({"x", "e", "east", "easting"})) return kX;
  if (in({"y", "n", "north", "northing"})) return kY;
  if (in({"z", "h", "height", "alt", "altitude", "elevation", "elev", "up", "u"})) return kZ;
  if (n == "omega") return kOmega;
  if (n == "phi") return kPhi;
  if (n == "kappa") return kKappa;
  if (n.size() == 3 && n[0] == 'r' && n[1] >= '1' && n[1] <= '3' && n[2] >= '1' && n[2] <= '3') {
    return kMatrix;
  }
  if (in({"lat", "latitude", "lon", "long", "longitude"})) return kGeodetic;
  return kUnknown;
}

char detect_delimiter(std::string_view line) {
  if (line.find(';') != std::string_view::npos) return ';';
  if (line.find(',') != std::string_view::npos) return ',';
  if (line.find('\t') != std::string_view::npos) return '\t';
  return ' ';
}

struct Header {
  CameraModelFormat format = CameraModelFormat::kEoCsv;
  std::vector<std::string> names;  // lower case
  std::vector<std::string> original;
  std::vector<Role> roles;
  char delimiter = ',';
  int line = 0;
};

// The header of an EO table in the first lines, or nullopt. Throws only for a header that names
// the angle columns but is otherwise wrong (an unknown column, lat/lon, a column missing).
std::optional<Header> find_header(std::istream& in, const std::string& path,
                                  std::vector<std::string>* comments) {
  std::string l;
  int line = 0;
  while (std::getline(in, l)) {
    ++line;
    std::string_view t = trim(l);
    if (line == 1 && t.size() >= 3 && t.substr(0, 3) == "\xEF\xBB\xBF") t.remove_prefix(3);
    if (t.empty()) continue;
    Header h;
    h.line = line;
    if (t.front() == '#') {
      std::string_view rest = trim(t.substr(1));
      if (lower(rest).rfind("photoid", 0) != 0) {
        if (comments) comments->emplace_back(rest);
        continue;
      }
      h.format = CameraModelFormat::kMetashapeOpk;
      t = rest;
    }
    h.delimiter = detect_delimiter(t);
    for (const std::string_view f : split_fields(t, h.delimiter)) {
      h.original.emplace_back(f);
      h.names.push_back(lower(f));
      h.roles.push_back(role(h.names.back()));
    }
    auto count = [&h](Role r) { return std::count(h.roles.begin(), h.roles.end(), r); };
    if (count(kOmega) != 1 || count(kPhi) != 1 || count(kKappa) != 1) return std::nullopt;
    const std::string where = path + ":" + std::to_string(line);
    for (std::size_t i = 0; i < h.roles.size(); ++i) {
      if (h.roles[i] == kGeodetic) {
        throw Error(where + ": column " + std::to_string(i + 1) + " (\"" + h.original[i] +
                    "\"): omega, phi, kappa in a geodetic frame (latitude, longitude) are not "
                    "supported: export the table in a projected or local frame");
      }
      if (h.roles[i] == kUnknown ||
          (h.roles[i] == kMatrix && h.format != CameraModelFormat::kMetashapeOpk)) {
        throw Error(where + ": column " + std::to_string(i + 1) + " (\"" + h.original[i] +
                    "\"): unknown column of an exterior-orientation table (image, x, y, z, "
                    "omega, phi, kappa)");
      }
    }
    for (const auto& [r, n] : {std::pair{kName, "an image name"}, std::pair{kX, "x"},
                               std::pair{kY, "y"}, std::pair{kZ, "z"}}) {
      if (count(r) != 1) {
        throw Error(where + ": the exterior-orientation header needs exactly one " +
                    std::string(n) + " column (image, x, y, z, omega, phi, kappa)");
      }
    }
    if (h.format == CameraModelFormat::kMetashapeOpk && count(kMatrix) != 0 &&
        count(kMatrix) != 9) {
      throw Error(where + ": r11..r33 must be all nine or none");
    }
    if (h.format != CameraModelFormat::kMetashapeOpk && h.names.size() == 7 &&
        h.names[0] == "imagename" && h.delimiter == ' ') {
      h.format = CameraModelFormat::kPix4dEo;
    }
    return h;
  }
  return std::nullopt;
}

}  // namespace

std::optional<CameraModelFormat> sniff_eo_table(const std::string& head, const std::string& path) {
  if (head.find('\0') != std::string::npos) return std::nullopt;  // binary: not a table
  std::istringstream s(head);
  const auto h = find_header(s, path, nullptr);
  if (!h) return std::nullopt;
  return h->format;
}

CameraModel read_eo_table(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  std::vector<std::string> comments;
  const auto h = find_header(in, path, &comments);
  if (!h) {
    throw Error(path +
                ": no exterior-orientation header (a line naming image, x, y, z, omega, "
                "phi and kappa columns)");
  }
  CameraModel m;
  m.format = h->format;
  m.path = path;
  m.eo_header = h->original;
  auto col = [&h](Role r) {
    return static_cast<std::size_t>(std::find(h->roles.begin(), h->roles.end(), r) -
                                    h->roles.begin());
  };
  const std::size_t cn = col(kName), cx = col(kX), cy = col(kY), cz = col(kZ), co = col(kOmega),
                    cp = col(kPhi), ck = col(kKappa);
  const bool matrix = std::count(h->roles.begin(), h->roles.end(), kMatrix) == 9;
  std::string l;
  int line = h->line;
  char delimiter = h->delimiter;
  bool first = true;
  while (std::getline(in, l)) {
    ++line;
    const std::string_view t = trim(l);
    if (t.empty() || t.front() == '#') continue;
    const std::string where = path + ":" + std::to_string(line);
    if (t.find('\0') != std::string_view::npos) throw Error(where + ": contains NUL bytes");
    if (first && h->format == CameraModelFormat::kMetashapeOpk) delimiter = detect_delimiter(t);
    first = false;
    const auto f = split_fields(t, delimiter);
    if (f.size() != h->names.size()) {
      throw Error(where + ": " + std::to_string(f.size()) + " fields, the header (line " +
                  std::to_string(h->line) + ") has " + std::to_string(h->names.size()));
    }
    CameraImage im;
    im.line = line;
    im.name = std::string(f[cn]);
    if (im.name.empty()) throw Error(where + ": empty image name");
    im.image_id = static_cast<std::uint32_t>(m.images.size() + 1);
    im.centre = {parse_double(f[cx], where, "x"), parse_double(f[cy], where, "y"),
                 parse_double(f[cz], where, "z")};
    const OmegaPhiKappa opk{parse_double(f[co], where, "omega") * kDeg,
                            parse_double(f[cp], where, "phi") * kDeg,
                            parse_double(f[ck], where, "kappa") * kDeg};
    im.world_from_camera = world_from_camera_from_patb_angles(opk);
    if (matrix) {
      Eigen::Matrix3d r;
      for (std::size_t i = 0; i < h->names.size(); ++i) {
        if (h->roles[i] == kMatrix) {
          r(h->names[i][1] - '1', h->names[i][2] - '1') =
              parse_double(f[i], where, h->original[i].c_str());
        }
      }
      const Eigen::Matrix3d patb = rotation_from_omega_phi_kappa(opk);
      const double d = (r - patb).cwiseAbs().maxCoeff();
      const double dt = (r - patb.transpose()).cwiseAbs().maxCoeff();
      if (dt <= kMatrixTolerance) {
        im.matrix_transposed = true;
      } else if (d <= kMatrixTolerance) {
        im.matrix_transposed = false;
      } else {
        throw Error(where +
                    ": r11..r33 disagree with omega, phi, kappa: neither R = Rx(omega) "
                    "Ry(phi) Rz(kappa) nor its transpose (differences " +
                    number(d) + ", " + number(dt) + "); cannot tell the convention");
      }
    }
    const long dup = m.find_image(im.name);
    if (dup >= 0) {
      throw Error(where + ": image \"" + im.name + "\" appears twice (first on line " +
                  std::to_string(m.images[static_cast<std::size_t>(dup)].line) + ")");
    }
    m.images.push_back(std::move(im));
  }
  if (m.images.empty())
    throw Error(path + ": no cameras after the header (line " + std::to_string(h->line) + ")");
  m.eo_delimiter = delimiter;
  return m;
}

std::string eo_table_text(const CameraModel& m, CameraModelFormat format,
                          const std::vector<std::string>& comments) {
  std::ostringstream s;
  for (const std::string& c : comments) s << "# " << c << '\n';
  std::vector<std::string> names = {"image", "x", "y", "z", "omega", "phi", "kappa"};
  char d = ',';
  if (format == CameraModelFormat::kPix4dEo) {
    names = {"imageName", "X", "Y", "Z", "Omega", "Phi", "Kappa"};
    d = ' ';
  } else if (format == CameraModelFormat::kMetashapeOpk) {
    s << "# Cameras (" << m.images.size() << ")\n";
    names = {"PhotoID", "X", "Y", "Z", "Omega", "Phi", "Kappa"};
    d = '\t';
  } else if (m.format == CameraModelFormat::kEoCsv && m.eo_header.size() == 7) {
    // A CSV keeps its own names (in the canonical order) and delimiter.
    for (const std::string& n : m.eo_header) {
      const Role r = role(lower(n));
      if (r <= kKappa) names[r] = n;
    }
    d = m.eo_delimiter;
  }
  const std::string sep = d == ' ' ? " " : std::string(1, d);
  if (format == CameraModelFormat::kMetashapeOpk) {
    s << "# PhotoID, X, Y, Z, Omega, Phi, Kappa, r11, r12, r13, r21, r22, r23, r31, r32, r33\n";
  } else {
    for (std::size_t i = 0; i < names.size(); ++i) s << (i ? sep : "") << names[i];
    s << '\n';
  }
  for (const CameraImage& im : m.images) {
    if (!im.posed) throw Error(m.path + ": camera " + im.name + " has no pose");
    if (im.name.find(d == ' ' ? ' ' : d) != std::string::npos ||
        (d == ' ' && im.name.find('\t') != std::string::npos)) {
      throw Error("image name \"" + im.name + "\" contains the table's delimiter");
    }
    // "+ 0.0" below: -0 is written as 0.
    const OmegaPhiKappa opk = patb_angles_from_world_from_camera(im.world_from_camera);
    s << im.name << sep << number(im.centre.x()) << sep << number(im.centre.y()) << sep
      << number(im.centre.z()) << sep << number(opk.omega / kDeg + 0.0) << sep
      << number(opk.phi / kDeg + 0.0) << sep << number(opk.kappa / kDeg + 0.0);
    if (format == CameraModelFormat::kMetashapeOpk) {
      const Eigen::Matrix3d patb = im.world_from_camera * opencv_from_patb_flip();
      const Eigen::Matrix3d r = im.matrix_transposed ? Eigen::Matrix3d(patb.transpose()) : patb;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) s << sep << number(r(i, j));
      }
    }
    s << '\n';
  }
  return s.str();
}

}  // namespace georient::camera_io
