// Bundler bundle.out v0.3 (Snavely's Bundler manual): a header line, "num_cameras num_points",
// per camera "f k1 k2", three rows of R and t (X_cam = R X + t, camera frame y up, z backward;
// a camera that was not reconstructed is all zeros), per point its position, colour and view
// list "n (camera key x y)*n" (x, y from the image centre, y up).
#include <cmath>
#include <sstream>

#include "camera_model_internal.hpp"
#include "georient/transform.hpp"

namespace georient::camera_io {
namespace {

constexpr double kOrthonormalTolerance = 1e-6;  // bundle.out prints R with ~10 digits

struct Tokens {
  std::string path;
  std::vector<std::pair<std::string_view, int>> items;  // token, line
  std::size_t next = 0;
  std::string text;
  std::pair<std::string_view, int> take(const char* what) {
    if (next >= items.size()) {
      throw Error(path + ":" + std::to_string(items.empty() ? 1 : items.back().second) +
                  ": the file ends before " + what + " (truncated)");
    }
    return items[next++];
  }
  std::string where(int line) const { return path + ":" + std::to_string(line); }
  double real(const char* what) {
    const auto [t, line] = take(what);
    return parse_double(t, where(line), what);
  }
  std::uint64_t count(const char* what, std::uint64_t max = 0xffffffffu) {
    const auto [t, line] = take(what);
    return parse_unsigned(t, where(line), what, max);
  }
};

}  // namespace

CameraModel read_bundler(const std::string& path) {
  Tokens tk;
  tk.path = path;
  tk.text = read_whole_file(path);
  if (tk.text.find('\0') != std::string::npos) throw Error(path + ": contains NUL bytes");
  std::string_view all(tk.text);
  int line = 0;
  std::size_t pos = 0;
  bool header = false;
  while (pos < all.size()) {
    const std::size_t e = all.find('\n', pos);
    const std::string_view l = all.substr(pos, e == std::string_view::npos ? e : e - pos);
    pos = e == std::string_view::npos ? all.size() : e + 1;
    ++line;
    if (line == 1) {
      if (trim(l).rfind("# Bundle file v0.3", 0) != 0) {
        throw Error(path +
                    ":1: not a bundle.out v0.3 (the first line must be \"# Bundle file "
                    "v0.3\")");
      }
      header = true;
      continue;
    }
    if (!trim(l).empty() && trim(l).front() == '#') continue;
    for (const std::string_view t : split_blanks(l)) tk.items.emplace_back(t, line);
  }
  if (!header) throw Error(path + ": empty file");
  CameraModel m;
  m.format = CameraModelFormat::kBundler;
  m.path = path;
  const std::uint64_t nc = tk.count("the number of cameras");
  const std::uint64_t np = tk.count("the number of points");
  // Each camera needs 15 tokens, each point at least 7: a count the file cannot hold is corrupt.
  if (nc * 15 + np * 7 > tk.items.size()) {
    throw Error(tk.where(tk.items[1].second) + ": " + std::to_string(nc) + " cameras and " +
                std::to_string(np) + " points need more numbers than the file has (" +
                std::to_string(tk.items.size()) + " fields; truncated?)");
  }
  for (std::uint64_t i = 0; i < nc; ++i) {
    CameraImage im;
    im.line = tk.items[tk.next].second;
    im.name = std::to_string(i);
    im.image_id = static_cast<std::uint32_t>(i);
    for (double& v : im.bundler_intrinsics) v = tk.real("a camera's f k1 k2");
    Eigen::Matrix3d r;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) r(row, col) = tk.real("a rotation entry");
    }
    Eigen::Vector3d t;
    for (int k = 0; k < 3; ++k) t(k) = tk.real("a translation entry");
    const std::string where = tk.where(im.line) + ": camera " + std::to_string(i);
    if (im.bundler_intrinsics[0] == 0.0 && r.isZero(0.0) && t.isZero(0.0)) {
      im.posed = false;  // not reconstructed: kept as zeros
      im.world_from_camera = Eigen::Matrix3d::Zero();
    } else {
      if (!is_rotation(r, kOrthonormalTolerance)) {
        throw Error(
            where + ": R is not a rotation (max |R^T R - I| = " +
            number((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff()) +
            ", det " + number(r.determinant()) + ")");
      }
      // X_b = R X + t with X_b = F X_cv: R_cw = F R, C = -R^T t.
      const Eigen::Matrix3d r_cw = opencv_from_patb_flip() * r;
      im.world_from_camera = r_cw.transpose();
      im.centre = -(r.transpose() * t);
    }
    m.images.push_back(std::move(im));
  }
  for (std::uint64_t i = 0; i < np; ++i) {
    ModelPoint p;
    p.id = i;
    const int pline = tk.items[tk.next].second;
    for (int k = 0; k < 3; ++k) p.position(k) = tk.real("a point's position");
    for (auto& c : p.rgb) {
      const auto [t, l] = tk.take("a point's colour");
      c = static_cast<std::uint8_t>(parse_unsigned(t, tk.where(l), "a colour", 255));
    }
    const std::uint64_t nv = tk.count("a view list's length");
    for (std::uint64_t v = 0; v < nv; ++v) {
      TrackElement e;
      const auto [ct, cl] = tk.take("a view's camera");
      e.image = static_cast<std::uint32_t>(parse_unsigned(ct, tk.where(cl), "a camera index"));
      if (e.image >= nc) {
        throw Error(tk.where(cl) + ": point " + std::to_string(i) + " (line " +
                    std::to_string(pline) + ") is seen by camera " + std::to_string(e.image) +
                    ", but there are " + std::to_string(nc) + " cameras");
      }
      e.keypoint = static_cast<std::uint32_t>(tk.count("a view's key"));
      e.x = tk.real("a view's x");
      e.y = tk.real("a view's y");
      p.track.push_back(e);
    }
    m.points.push_back(std::move(p));
  }
  if (tk.next != tk.items.size()) {
    throw Error(tk.where(tk.items[tk.next].second) + ": " +
                std::to_string(tk.items.size() - tk.next) +
                " fields after the last point (the counts on line 2 say " + std::to_string(nc) +
                " cameras, " + std::to_string(np) + " points)");
  }
  return m;
}

std::string bundler_text(const CameraModel& m, const std::vector<std::string>& /*comments*/) {
  // No comment lines: Bundler's readers expect the counts on line 2.
  std::ostringstream s;
  s << "# Bundle file v0.3\n";
  s << m.images.size() << ' ' << m.points.size() << '\n';
  for (const CameraImage& im : m.images) {
    const auto& k = im.bundler_intrinsics;
    s << number(k[0]) << ' ' << number(k[1]) << ' ' << number(k[2]) << '\n';
    Eigen::Matrix3d r = Eigen::Matrix3d::Zero();
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    if (im.posed) {
      r = opencv_from_patb_flip() * im.world_from_camera.transpose();
      t = -(r * im.centre);
    }
    for (int row = 0; row < 3; ++row) {
      s << number(r(row, 0)) << ' ' << number(r(row, 1)) << ' ' << number(r(row, 2)) << '\n';
    }
    s << number(t(0)) << ' ' << number(t(1)) << ' ' << number(t(2)) << '\n';
  }
  for (const ModelPoint& p : m.points) {
    s << number(p.position(0)) << ' ' << number(p.position(1)) << ' ' << number(p.position(2))
      << '\n'
      << int(p.rgb[0]) << ' ' << int(p.rgb[1]) << ' ' << int(p.rgb[2]) << '\n'
      << p.track.size();
    for (const TrackElement& e : p.track) {
      s << ' ' << e.image << ' ' << e.keypoint << ' ' << number(e.x) << ' ' << number(e.y);
    }
    s << '\n';
  }
  return s.str();
}

}  // namespace georient::camera_io
