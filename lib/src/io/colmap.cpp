// COLMAP sparse models: cameras, images, points3D as text (.txt) and binary (.bin), COLMAP 3.8's
// layouts (src/base/reconstruction.cc): little-endian; camera_t, image_t uint32; point3D_t
// uint64; models by id; names NUL-terminated.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "camera_model_internal.hpp"
#include "georient/transform.hpp"

namespace georient::camera_io {
namespace {

constexpr double kUnitTolerance = 1e-6;  // |q| - 1 accepted (text files round the quaternion)

// Pose of an image from COLMAP's qvec (R_cw) and tvec = -R_cw C.
void set_pose(CameraImage& im, const Eigen::Quaterniond& q, const Eigen::Vector3d& tvec,
              const std::string& where) {
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= kUnitTolerance)) {
    throw Error(where + ": the quaternion (QW, QX, QY, QZ) has length " + number(n) +
                ", not 1 (COLMAP stores a unit quaternion)");
  }
  const Eigen::Matrix3d r_cw = q.normalized().toRotationMatrix();
  im.world_from_camera = r_cw.transpose();
  im.centre = -(r_cw.transpose() * tvec);
}

void colmap_pose(const CameraImage& im, Eigen::Quaterniond& q, Eigen::Vector3d& tvec) {
  const Eigen::Matrix3d r_cw = im.world_from_camera.transpose();
  q = quaternion_from_rotation(r_cw);
  tvec = -(r_cw * im.centre);
}

// Lines of a text file with their numbers; '#' lines and blank lines are skipped by the caller.
struct Lines {
  std::string text;
  std::size_t pos = 0;
  int number = 0;
  bool next(std::string_view& line) {
    if (pos >= text.size()) return false;
    const std::size_t e = text.find('\n', pos);
    line = std::string_view(text).substr(pos, e == std::string::npos ? std::string::npos : e - pos);
    pos = e == std::string::npos ? text.size() : e + 1;
    ++number;
    return true;
  }
  // The next line that is neither blank nor a comment.
  bool next_data(std::string_view& line) {
    while (next(line)) {
      const std::string_view t = trim(line);
      if (!t.empty() && t.front() != '#') return true;
    }
    return false;
  }
};

void check_text(const std::string& text, const std::string& path) {
  if (text.find('\0') != std::string::npos) {
    throw Error(path + ": contains NUL bytes: not a COLMAP text file (a .bin model?)");
  }
}

// The cross-checks every reader runs once the three files are in.
void check_model(const CameraModel& m, const std::string& folder, const char* ext) {
  std::unordered_set<std::uint32_t> cameras;
  for (const ColmapCamera& c : m.cameras) cameras.insert(c.id);
  std::unordered_map<std::uint32_t, std::size_t> images;
  std::unordered_set<std::string> names;
  const std::string ifile = folder + "/images" + ext;
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    const CameraImage& im = m.images[i];
    const std::string where = ifile + (ext[1] == 't' ? ":" : ": record ") + std::to_string(im.line);
    if (!images.emplace(im.image_id, i).second) {
      throw Error(where + ": IMAGE_ID " + std::to_string(im.image_id) + " appears twice");
    }
    if (!names.insert(im.name).second) {
      throw Error(where + ": image name \"" + im.name + "\" appears twice");
    }
    if (cameras.count(im.camera_id) == 0) {
      throw Error(where + ": CAMERA_ID " + std::to_string(im.camera_id) + " is not in cameras" +
                  ext);
    }
  }
  std::unordered_set<std::uint64_t> points;
  const std::string pfile = folder + "/points3D" + ext;
  for (std::size_t k = 0; k < m.points.size(); ++k) {
    const ModelPoint& p = m.points[k];
    const std::string where = pfile + (ext[1] == 't' ? ": point " : ": record ") +
                              std::to_string(ext[1] == 't' ? p.id : k);
    if (!points.insert(p.id).second) {
      throw Error(where + ": POINT3D_ID " + std::to_string(p.id) + " appears twice");
    }
    for (const TrackElement& e : p.track) {
      const auto it = images.find(e.image);
      if (it == images.end()) {
        throw Error(where + ": track names IMAGE_ID " + std::to_string(e.image) +
                    ", which is not in images" + ext);
      }
      if (e.keypoint >= m.images[it->second].keypoints.size()) {
        throw Error(where + ": track names POINT2D_IDX " + std::to_string(e.keypoint) +
                    " of image " + std::to_string(e.image) + ", which has only " +
                    std::to_string(m.images[it->second].keypoints.size()) + " keypoints");
      }
    }
  }
  for (const CameraImage& im : m.images) {
    for (const Keypoint& kp : im.keypoints) {
      if (kp.point3d_id != kNoPoint3d && points.count(kp.point3d_id) == 0) {
        throw Error(ifile + (ext[1] == 't' ? ":" : ": record ") + std::to_string(im.line) +
                    ": a keypoint observes POINT3D_ID " + std::to_string(kp.point3d_id) +
                    ", which is not in points3D" + ext);
      }
    }
  }
}

// ---- text ------------------------------------------------------------------------------------

void read_cameras_text(CameraModel& m, const std::string& path) {
  Lines in{read_whole_file(path)};
  check_text(in.text, path);
  std::string_view line;
  while (in.next_data(line)) {
    const std::string where = path + ":" + std::to_string(in.number);
    const auto f = split_blanks(line);
    if (f.size() < 4) {
      throw Error(where + ": " + std::to_string(f.size()) +
                  " fields; expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    }
    ColmapCamera c;
    c.id = static_cast<std::uint32_t>(parse_unsigned(f[0], where, "CAMERA_ID", 0xffffffffu));
    const auto id = colmap_camera_model_id(f[1]);
    if (!id) throw Error(where + ": unknown COLMAP camera model \"" + std::string(f[1]) + "\"");
    c.model_id = *id;
    c.width = parse_unsigned(f[2], where, "WIDTH");
    c.height = parse_unsigned(f[3], where, "HEIGHT");
    const int n = colmap_camera_param_count(c.model_id);
    if (static_cast<int>(f.size()) - 4 != n) {
      throw Error(where + ": " + std::string(f[1]) + " has " + std::to_string(n) +
                  " parameters, the line has " + std::to_string(f.size() - 4));
    }
    for (int i = 0; i < n; ++i) c.params.push_back(parse_double(f[4 + i], where, "a parameter"));
    for (const ColmapCamera& o : m.cameras) {
      if (o.id == c.id)
        throw Error(where + ": CAMERA_ID " + std::to_string(c.id) + " appears twice");
    }
    m.cameras.push_back(std::move(c));
  }
}

void read_images_text(CameraModel& m, const std::string& path) {
  Lines in{read_whole_file(path)};
  check_text(in.text, path);
  std::string_view line;
  while (in.next_data(line)) {
    const std::string where = path + ":" + std::to_string(in.number);
    const auto f = split_blanks(line);
    if (f.size() < 10) {
      throw Error(where + ": " + std::to_string(f.size()) +
                  " fields; expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    }
    CameraImage im;
    im.line = in.number;
    im.image_id = static_cast<std::uint32_t>(parse_unsigned(f[0], where, "IMAGE_ID", 0xffffffffu));
    const Eigen::Quaterniond q(parse_double(f[1], where, "QW"), parse_double(f[2], where, "QX"),
                               parse_double(f[3], where, "QY"), parse_double(f[4], where, "QZ"));
    const Eigen::Vector3d t(parse_double(f[5], where, "TX"), parse_double(f[6], where, "TY"),
                            parse_double(f[7], where, "TZ"));
    set_pose(im, q, t, where);
    im.camera_id =
        static_cast<std::uint32_t>(parse_unsigned(f[8], where, "CAMERA_ID", 0xffffffffu));
    // NAME: the rest of the line (a name with blanks is kept whole).
    const std::size_t name_at = static_cast<std::size_t>(f[9].data() - line.data());
    im.name = std::string(trim(line.substr(name_at)));
    // The POINTS2D line follows directly (it may be empty).
    std::string_view pts;
    if (!in.next(pts)) {
      throw Error(where + ": image " + std::to_string(im.image_id) +
                  " has no POINTS2D line (the file ends)");
    }
    const std::string pwhere = path + ":" + std::to_string(in.number);
    const auto p = split_blanks(pts);
    if (p.size() % 3 != 0) {
      throw Error(pwhere + ": POINTS2D has " + std::to_string(p.size()) +
                  " fields, not a multiple of 3 (X Y POINT3D_ID)");
    }
    im.keypoints.reserve(p.size() / 3);
    for (std::size_t i = 0; i < p.size(); i += 3) {
      Keypoint k;
      k.x = parse_double(p[i], pwhere, "X");
      k.y = parse_double(p[i + 1], pwhere, "Y");
      const std::int64_t id = parse_signed(p[i + 2], pwhere, "POINT3D_ID");
      if (id < -1)
        throw Error(pwhere + ": POINT3D_ID " + std::to_string(id) + " (only -1 is negative)");
      k.point3d_id = id == -1 ? kNoPoint3d : static_cast<std::uint64_t>(id);
      im.keypoints.push_back(k);
    }
    m.images.push_back(std::move(im));
  }
}

void read_points_text(CameraModel& m, const std::string& path) {
  Lines in{read_whole_file(path)};
  check_text(in.text, path);
  std::string_view line;
  while (in.next_data(line)) {
    const std::string where = path + ":" + std::to_string(in.number);
    const auto f = split_blanks(line);
    if (f.size() < 8 || (f.size() - 8) % 2 != 0) {
      throw Error(
          where + ": " + std::to_string(f.size()) +
          " fields; expected POINT3D_ID X Y Z R G B ERROR and (IMAGE_ID POINT2D_IDX) pairs");
    }
    ModelPoint p;
    p.id = parse_unsigned(f[0], where, "POINT3D_ID");
    p.position = {parse_double(f[1], where, "X"), parse_double(f[2], where, "Y"),
                  parse_double(f[3], where, "Z")};
    for (int c = 0; c < 3; ++c) {
      p.rgb[c] = static_cast<std::uint8_t>(parse_unsigned(f[4 + c], where, "a colour", 255));
    }
    p.error = parse_double(f[7], where, "ERROR");
    for (std::size_t i = 8; i < f.size(); i += 2) {
      TrackElement e;
      e.image = static_cast<std::uint32_t>(parse_unsigned(f[i], where, "IMAGE_ID", 0xffffffffu));
      e.keypoint =
          static_cast<std::uint32_t>(parse_unsigned(f[i + 1], where, "POINT2D_IDX", 0xffffffffu));
      p.track.push_back(e);
    }
    m.points.push_back(std::move(p));
  }
}

std::string comment_lines(const std::vector<std::string>& comments) {
  std::string s;
  for (const std::string& c : comments) s += "# " + c + "\n";
  return s;
}

std::string cameras_text(const CameraModel& m, const std::vector<std::string>& comments) {
  std::string s = comment_lines(comments);
  s += "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, "
       "PARAMS[]\n# Number of cameras: " +
       std::to_string(m.cameras.size()) + "\n";
  for (const ColmapCamera& c : m.cameras) {
    s += std::to_string(c.id) + " " + *colmap_camera_model_name(c.model_id) + " " +
         std::to_string(c.width) + " " + std::to_string(c.height);
    for (double v : c.params) s += " " + number(v);
    s += "\n";
  }
  return s;
}

std::string images_text(const CameraModel& m, const std::string& path,
                        const std::vector<std::string>& comments) {
  std::size_t observations = 0;
  for (const CameraImage& im : m.images) {
    for (const Keypoint& k : im.keypoints) observations += k.point3d_id != kNoPoint3d;
  }
  std::ostringstream s;
  s << comment_lines(comments)
    << "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, "
       "TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n# Number of images: "
    << m.images.size() << ", mean observations per image: "
    << (m.images.empty() ? 0.0 : double(observations) / double(m.images.size())) << "\n";
  for (const CameraImage& im : m.images) {
    if (im.name.empty() || im.name.find_first_of(" \t\r\n") != std::string::npos) {
      throw Error(path + ": image name \"" + im.name +
                  "\" is empty or has blanks: COLMAP's text reader would cut it (write "
                  "colmap-bin)");
    }
    Eigen::Quaterniond q;
    Eigen::Vector3d t;
    colmap_pose(im, q, t);
    s << im.image_id << ' ' << number(q.w()) << ' ' << number(q.x()) << ' ' << number(q.y()) << ' '
      << number(q.z()) << ' ' << number(t.x()) << ' ' << number(t.y()) << ' ' << number(t.z())
      << ' ' << im.camera_id << ' ' << im.name << '\n';
    bool first = true;
    for (const Keypoint& k : im.keypoints) {
      if (!first) s << ' ';
      first = false;
      s << number(k.x) << ' ' << number(k.y) << ' ';
      if (k.point3d_id == kNoPoint3d) {
        s << "-1";
      } else {
        s << k.point3d_id;
      }
    }
    s << '\n';
  }
  return s.str();
}

std::string points_text(const CameraModel& m, const std::vector<std::string>& comments) {
  std::size_t track = 0;
  for (const ModelPoint& p : m.points) track += p.track.size();
  std::ostringstream s;
  s << comment_lines(comments)
    << "# 3D point list with one line of data per point:\n#   POINT3D_ID, X, Y, Z, R, G, B, "
       "ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n# Number of points: "
    << m.points.size()
    << ", mean track length: " << (m.points.empty() ? 0.0 : double(track) / double(m.points.size()))
    << "\n";
  for (const ModelPoint& p : m.points) {
    s << p.id << ' ' << number(p.position.x()) << ' ' << number(p.position.y()) << ' '
      << number(p.position.z()) << ' ' << int(p.rgb[0]) << ' ' << int(p.rgb[1]) << ' '
      << int(p.rgb[2]) << ' ' << number(p.error);
    for (const TrackElement& e : p.track) s << ' ' << e.image << ' ' << e.keypoint;
    s << '\n';
  }
  return s.str();
}

// ---- binary ----------------------------------------------------------------------------------

bool host_little_endian() {
  const std::uint16_t one = 1;
  unsigned char b = 0;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

struct Reader {
  std::string data, path;
  std::size_t pos = 0;
  std::size_t record = 0;
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(path + ": record " + std::to_string(record) + " (byte " + std::to_string(pos) +
                "): " + what);
  }
  template <class T>
  T get(const char* what) {
    if (data.size() - pos < sizeof(T)) {
      fail(std::string("the file ends inside ") + what + " (truncated)");
    }
    unsigned char b[sizeof(T)];
    std::memcpy(b, data.data() + pos, sizeof(T));
    if (!host_little_endian()) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  double real(const char* what) {
    const double v = get<double>(what);
    if (!std::isfinite(v)) fail(std::string(what) + " is not finite");
    return v;
  }
  // A count of records of at least `min_bytes` each: more than the rest of the file can hold
  // is a corrupt count, refused before any allocation.
  std::uint64_t count(const char* what, std::size_t min_bytes) {
    const std::uint64_t n = get<std::uint64_t>(what);
    if (min_bytes > 0 && n > (data.size() - pos) / min_bytes) {
      fail(std::string(what) + " " + std::to_string(n) + " is more than the " +
           std::to_string(data.size() - pos) + " remaining bytes can hold (corrupt or truncated)");
    }
    return n;
  }
  void end() const {
    if (pos != data.size()) {
      throw Error(path + ": " + std::to_string(data.size() - pos) +
                  " bytes after the last record (byte " + std::to_string(pos) + ")");
    }
  }
};

struct Writer {
  std::string out;
  template <class T>
  void put(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (!host_little_endian()) std::reverse(b, b + sizeof(T));
    out.append(reinterpret_cast<const char*>(b), sizeof(T));
  }
};

void read_cameras_binary(CameraModel& m, const std::string& path) {
  Reader r{read_whole_file(path), path};
  const std::uint64_t n = r.count("the number of cameras", 24);
  for (std::uint64_t i = 0; i < n; ++i) {
    r.record = i;
    ColmapCamera c;
    c.id = r.get<std::uint32_t>("CAMERA_ID");
    c.model_id = r.get<std::int32_t>("MODEL_ID");
    const int np = colmap_camera_param_count(c.model_id);
    if (np < 0) r.fail("unknown COLMAP camera model id " + std::to_string(c.model_id));
    c.width = r.get<std::uint64_t>("WIDTH");
    c.height = r.get<std::uint64_t>("HEIGHT");
    for (int k = 0; k < np; ++k) c.params.push_back(r.real("a parameter"));
    for (const ColmapCamera& o : m.cameras) {
      if (o.id == c.id) r.fail("CAMERA_ID " + std::to_string(c.id) + " appears twice");
    }
    m.cameras.push_back(std::move(c));
  }
  r.end();
}

void read_images_binary(CameraModel& m, const std::string& path) {
  Reader r{read_whole_file(path), path};
  const std::uint64_t n = r.count("the number of images", 73);
  m.images.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    r.record = i;
    CameraImage im;
    im.line = static_cast<int>(i);
    im.image_id = r.get<std::uint32_t>("IMAGE_ID");
    const double qw = r.real("QW"), qx = r.real("QX"), qy = r.real("QY"), qz = r.real("QZ");
    const double tx = r.real("TX"), ty = r.real("TY"), tz = r.real("TZ");
    set_pose(im, Eigen::Quaterniond(qw, qx, qy, qz), Eigen::Vector3d(tx, ty, tz),
             path + ": record " + std::to_string(i));
    im.camera_id = r.get<std::uint32_t>("CAMERA_ID");
    const std::size_t nul = r.data.find('\0', r.pos);
    if (nul == std::string::npos) r.fail("the image name has no terminating NUL (truncated)");
    im.name = r.data.substr(r.pos, nul - r.pos);
    r.pos = nul + 1;
    const std::uint64_t np = r.count("the number of POINTS2D", 24);
    im.keypoints.resize(np);
    for (Keypoint& k : im.keypoints) {
      k.x = r.real("X");
      k.y = r.real("Y");
      k.point3d_id = r.get<std::uint64_t>("POINT3D_ID");
    }
    m.images.push_back(std::move(im));
  }
  r.end();
}

void read_points_binary(CameraModel& m, const std::string& path) {
  Reader r{read_whole_file(path), path};
  const std::uint64_t n = r.count("the number of points", 43);
  m.points.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    r.record = i;
    ModelPoint p;
    p.id = r.get<std::uint64_t>("POINT3D_ID");
    const double x = r.real("X"), y = r.real("Y"), z = r.real("Z");
    p.position = {x, y, z};
    for (auto& c : p.rgb) c = r.get<std::uint8_t>("a colour");
    p.error = r.real("ERROR");
    const std::uint64_t nt = r.count("the track length", 8);
    p.track.resize(nt);
    for (TrackElement& e : p.track) {
      e.image = r.get<std::uint32_t>("IMAGE_ID");
      e.keypoint = r.get<std::uint32_t>("POINT2D_IDX");
    }
    m.points.push_back(std::move(p));
  }
  r.end();
}

std::string cameras_binary(const CameraModel& m) {
  Writer w;
  w.put<std::uint64_t>(m.cameras.size());
  for (const ColmapCamera& c : m.cameras) {
    w.put<std::uint32_t>(c.id);
    w.put<std::int32_t>(c.model_id);
    w.put<std::uint64_t>(c.width);
    w.put<std::uint64_t>(c.height);
    for (double v : c.params) w.put<double>(v);
  }
  return std::move(w.out);
}

std::string images_binary(const CameraModel& m) {
  Writer w;
  w.put<std::uint64_t>(m.images.size());
  for (const CameraImage& im : m.images) {
    Eigen::Quaterniond q;
    Eigen::Vector3d t;
    colmap_pose(im, q, t);
    w.put<std::uint32_t>(im.image_id);
    for (double v : {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z()}) w.put<double>(v);
    w.put<std::uint32_t>(im.camera_id);
    w.out += im.name;
    w.out += '\0';
    w.put<std::uint64_t>(im.keypoints.size());
    for (const Keypoint& k : im.keypoints) {
      w.put<double>(k.x);
      w.put<double>(k.y);
      w.put<std::uint64_t>(k.point3d_id);
    }
  }
  return std::move(w.out);
}

std::string points_binary(const CameraModel& m) {
  Writer w;
  w.put<std::uint64_t>(m.points.size());
  for (const ModelPoint& p : m.points) {
    w.put<std::uint64_t>(p.id);
    for (int k = 0; k < 3; ++k) w.put<double>(p.position[k]);
    for (auto c : p.rgb) w.put<std::uint8_t>(c);
    w.put<double>(p.error);
    w.put<std::uint64_t>(p.track.size());
    for (const TrackElement& e : p.track) {
      w.put<std::uint32_t>(e.image);
      w.put<std::uint32_t>(e.keypoint);
    }
  }
  return std::move(w.out);
}

}  // namespace

CameraModel read_colmap(const std::string& folder, bool binary) {
  CameraModel m;
  m.format = binary ? CameraModelFormat::kColmapBinary : CameraModelFormat::kColmapText;
  m.path = folder;
  const char* ext = binary ? ".bin" : ".txt";
  if (binary) {
    read_cameras_binary(m, folder + "/cameras.bin");
    read_images_binary(m, folder + "/images.bin");
    read_points_binary(m, folder + "/points3D.bin");
  } else {
    read_cameras_text(m, folder + "/cameras.txt");
    read_images_text(m, folder + "/images.txt");
    read_points_text(m, folder + "/points3D.txt");
  }
  check_model(m, folder, ext);
  return m;
}

std::vector<std::pair<std::string, std::string>> colmap_files(
    const CameraModel& model, const std::string& folder, bool binary,
    const std::vector<std::string>& comments) {
  if (binary) {
    return {{folder + "/cameras.bin", cameras_binary(model)},
            {folder + "/images.bin", images_binary(model)},
            {folder + "/points3D.bin", points_binary(model)}};
  }
  return {{folder + "/cameras.txt", cameras_text(model, comments)},
          {folder + "/images.txt", images_text(model, folder + "/images.txt", comments)},
          {folder + "/points3D.txt", points_text(model, comments)}};
}

}  // namespace georient::camera_io
