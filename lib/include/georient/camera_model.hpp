// georient: photogrammetric camera models — COLMAP sparse models (text and binary), Bundler
// bundle.out, exterior-orientation (EO) tables — read and written with every camera's pose.
//
// Conventions (stated once here; every reader and writer converts to and from them):
//
//  * A transform maps source to target: target = s * R * source + t (transform.hpp).
//  * World frame: the model's frame (the transform's source frame before `apply`, its output
//    frame after).
//  * Camera frame of this library (CameraImage::world_from_camera): the COLMAP / OpenCV frame,
//    x right, y down, z forward (along the viewing direction), in pixel-row order.
//  * CameraImage::world_from_camera is R_wc: it maps a direction in that camera frame to the
//    world frame, v_world = R_wc * v_camera; its transpose R_cw maps world to camera. The camera
//    centre C is in world coordinates; a world point X is at R_cw (X - C) in the camera frame.
//  * COLMAP (images.txt / images.bin) stores, per image, the world-to-camera rotation R_cw as a
//    unit Hamilton quaternion qvec = (QW, QX, QY, QZ) and tvec = -R_cw * C (so that
//    X_camera = R_cw X + tvec). Camera frame: x right, y down, z forward.
//  * Bundler (bundle.out v0.3) stores R_b and t_b with X_camera = R_b X + t_b in the Bundler
//    camera frame: x right, y UP, z BACKWARD (the camera looks down -z). So
//    R_b = F R_cw with F = diag(1, -1, -1), t_b = -R_b C.
//  * EO tables (Pix4D, Metashape OPK, CSV): position X Y Z and angles omega, phi, kappa in
//    degrees, PATB convention as Pix4D documents it ("How are the Internal and External Camera
//    Parameters defined?"): R = Rx(omega) * Ry(phi) * Rz(kappa) (transform.hpp's
//    rotation_from_omega_phi_kappa, elementary counter-clockwise rotations), and a world point X
//    is at X' = R^T (X - T) in the PATB camera frame: x right, y UP, z BACKWARD. So R is the
//    camera-to-world rotation of the PATB frame: R = R_wc * F (F as above).
//    Metashape's OPK export adds the nine entries r11..r33 of a rotation matrix; the reader
//    accepts them when they equal R or R^T (to 1e-5, the file's decimals), and refuses a file
//    whose matrix agrees with neither; the writer keeps the orientation it read (R^T, the
//    world-to-camera matrix, for a table written from another format).
//
// A model's poses are changed only by transform_camera_model() (pose_map.hpp). Poses are held
// as R_wc and C in double: reading and writing without a transform keeps points, keypoints and
// intrinsics bit for bit and poses to a few ulp (quaternion -> matrix -> quaternion, tvec -> C ->
// tvec; camera_model_test measures 1e-12 m and 1e-15 rad). Text numbers are the shortest
// decimals that read back to the same double, so text at UTM or ECEF magnitude keeps far
// better than 1e-4 m (1e-8 m measured); binary files hold the doubles.
//
// Errors: every reader throws georient::Error "PATH:LINE: cause" for text (the line of the
// record), "PATH: record N (byte B): cause" for binary, naming what is wrong (a field that is not
// a number, a wrong field count, a quaternion that is not of unit length, an unknown COLMAP
// camera model, a POINTS2D line that does not pair, a track naming an image that is not in the
// model, a truncated file, trailing bytes, ...). Nothing is skipped silently.
// Layer: io (target georient_io, sources in lib/src/io/; docs/ARCHITECTURE.md).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "georient/names.hpp"
#include "georient/transform.hpp"

namespace georient {

/// The formats of camera models.
enum class CameraModelFormat {
  kColmapText,    ///< folder with cameras.txt, images.txt, points3D.txt
  kColmapBinary,  ///< folder with cameras.bin, images.bin, points3D.bin
  kBundler,       ///< bundle.out, v0.3
  kPix4dEo,       ///< Pix4D calibrated_external_camera_parameters.txt (imageName X Y Z Omega ...)
  kMetashapeOpk,  ///< Metashape "Omega Phi Kappa" export (# PhotoID, X, Y, Z, Omega, ..., r33)
  kEoCsv,         ///< a delimited table with a header: image, x, y, z, omega, phi, kappa
};

/// The name table (names.hpp): "colmap-text", "colmap-bin", "bundler", "pix4d", "metashape",
/// "eo-csv" (`--input-type`, `--output-type`).
EnumNames<CameraModelFormat> camera_model_format_names();
const char* camera_model_format_name(CameraModelFormat format);
std::optional<CameraModelFormat> camera_model_format_from_name(std::string_view name);
/// True for the three EO table formats.
bool is_eo_table(CameraModelFormat format);

/// The camera frame flip F = diag(1, -1, -1) between the OpenCV frame (y down, z forward) and
/// the Bundler / PATB frame (y up, z backward); F = F^-1.
Eigen::Matrix3d opencv_from_patb_flip();

/// PATB omega, phi, kappa (radians) of a camera-to-world rotation R_wc of this library's camera
/// frame, and back (see the file comment: R_patb = R_wc F).
OmegaPhiKappa patb_angles_from_world_from_camera(const Eigen::Matrix3d& world_from_camera);
Eigen::Matrix3d world_from_camera_from_patb_angles(const OmegaPhiKappa& opk);

/// A COLMAP camera (intrinsics). Models and parameter counts are COLMAP's (3.8):
/// SIMPLE_PINHOLE 3, PINHOLE 4, SIMPLE_RADIAL 4, RADIAL 5, OPENCV 8, OPENCV_FISHEYE 8,
/// FULL_OPENCV 12, FOV 5, SIMPLE_RADIAL_FISHEYE 4, RADIAL_FISHEYE 5, THIN_PRISM_FISHEYE 12
/// (model ids 0..10 in that order).
struct ColmapCamera {
  std::uint32_t id = 0;
  int model_id = 0;
  std::uint64_t width = 0, height = 0;
  std::vector<double> params;
};

/// COLMAP's name of a model id ("PINHOLE"), its parameter count; std::nullopt / -1 when unknown.
std::optional<std::string> colmap_camera_model_name(int model_id);
std::optional<int> colmap_camera_model_id(std::string_view name);
int colmap_camera_param_count(int model_id);

/// COLMAP's "no 3-D point" id of a keypoint (-1 in text, 2^64 - 1 in binary).
inline constexpr std::uint64_t kNoPoint3d = ~std::uint64_t{0};

/// A keypoint of an image (COLMAP POINTS2D): pixel position and the 3-D point it observes.
struct Keypoint {
  double x = 0.0, y = 0.0;
  std::uint64_t point3d_id = kNoPoint3d;
};

/// One image (a camera pose).
struct CameraImage {
  std::string name;  ///< image name (COLMAP NAME, EO table image column; Bundler: its index)
  /// R_wc: this library's camera frame (x right, y down, z forward) to world.
  Eigen::Matrix3d world_from_camera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< C, world coordinates
  /// False for a Bundler camera that was not reconstructed (f = 0, R = 0, t = 0): kept as read,
  /// never transformed.
  bool posed = true;
  std::uint32_t image_id = 0, camera_id = 0;   ///< COLMAP
  std::vector<Keypoint> keypoints;             ///< COLMAP POINTS2D
  std::array<double, 3> bundler_intrinsics{};  ///< Bundler f, k1, k2
  /// Metashape OPK: the r11..r33 columns held R^T (world-to-camera) rather than R.
  bool matrix_transposed = true;
  int line = 0;  ///< text: the record's line; binary: its 0-based record index
};

/// One element of a 3-D point's track.
struct TrackElement {
  std::uint32_t image = 0;     ///< COLMAP IMAGE_ID; Bundler: camera index
  std::uint32_t keypoint = 0;  ///< COLMAP POINT2D_IDX; Bundler: key index
  double x = 0.0, y = 0.0;     ///< Bundler only: the measurement (image centre origin, y up)
};

/// A 3-D (tie) point.
struct ModelPoint {
  std::uint64_t id = 0;  ///< COLMAP POINT3D_ID; Bundler: index
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::array<std::uint8_t, 3> rgb{};
  double error = 0.0;  ///< COLMAP reprojection error (pixels), carried
  std::vector<TrackElement> track;
};

/// A camera model of any format.
struct CameraModel {
  CameraModelFormat format = CameraModelFormat::kColmapText;
  std::string path;                   ///< as read (a folder for COLMAP)
  std::vector<ColmapCamera> cameras;  ///< COLMAP only
  std::vector<CameraImage> images;    ///< in file order
  std::vector<ModelPoint> points;     ///< COLMAP, Bundler
  /// EO tables: the header names as read (kEoCsv keeps them on writing) and the delimiter.
  std::vector<std::string> eo_header;
  char eo_delimiter = ',';

  /// Index of the image with this name, or -1.
  long find_image(std::string_view name) const;
};

/// What `path` holds when it is a camera model: a folder with cameras/images/points3D (.txt or
/// .bin), a file starting "# Bundle file v0.3", an EO table recognised by its header (Pix4D's
/// `imageName X Y Z Omega Phi Kappa`, Metashape's `# PhotoID, X, Y, Z, Omega, Phi, Kappa`, or a
/// delimited header naming an image column, x y z, omega, phi and kappa). std::nullopt
/// otherwise (e.g. an ordinary coordinate file). Never throws for content; unreadable: nullopt.
std::optional<CameraModelFormat> detect_camera_model(const std::string& path);

/// Reads a camera model; `format` std::nullopt detects it (an Error when it cannot). Throws
/// georient::Error (see the file comment). Checks: unique image ids and names, every image's
/// camera present, every track's image present and its keypoint index in range, quaternions of
/// unit length (to 1e-6, then normalised), Bundler rotations orthonormal (to 1e-6).
CameraModel read_camera_model(const std::string& path,
                              std::optional<CameraModelFormat> format = std::nullopt);

/// The files of `model` written as `format` at `path` (a folder for COLMAP: the three files in
/// it), as (path, contents) pairs for write_files_atomically(). `comments` are written as '#'
/// lines at the top of each text file (binary formats hold none). Throws georient::Error when
/// the model cannot be written so: an EO table or a Bundler model as COLMAP (no intrinsics), a
/// COLMAP or EO model as Bundler, a Bundler model as an EO table (no image names), an image name
/// with blanks in COLMAP text (COLMAP's reader would cut it), an unposed Bundler camera in an EO
/// table. Text numbers are the shortest decimals that read back to the same double.
std::vector<std::pair<std::string, std::string>> camera_model_files(
    const CameraModel& model, const std::string& path, CameraModelFormat format,
    const std::vector<std::string>& comments = {});

/// Whether `from` can be written as `to` (camera_model_files would not refuse for the format
/// alone); the reason when not.
std::optional<std::string> camera_model_conversion_refused(CameraModelFormat from,
                                                           CameraModelFormat to);

/// Writes every file of camera_model_files() as one all-or-none step (commit_all), creating
/// the COLMAP folder when missing; returns the paths written. Throws georient::Error.
std::vector<std::string> write_camera_model(const CameraModel& model, const std::string& path,
                                            CameraModelFormat format,
                                            const std::vector<std::string>& comments = {});

}  // namespace georient
