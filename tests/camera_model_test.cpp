// Camera models (camera_model.hpp) and their transform (pose_map.hpp): a synthetic block of
// cameras looking at a scene, written, read, transformed; conventions, precision, convergence.
#include "georient/camera_model.hpp"

#include <gtest/gtest.h>
#include <GeographicLib/TransverseMercator.hpp>
#include <GeographicLib/UTMUPS.hpp>

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "georient/error.hpp"
#include "georient/pose_map.hpp"
#include "georient/transform_file.hpp"
#include "georient/workflow.hpp"
#include "test_util.hpp"

namespace georient {
namespace {

using testing::TempDirTest;
constexpr double kDeg = M_PI / 180.0;

// COLMAP's projection of a camera-frame point (x right, y down, z forward) for the models the
// block uses; std::nullopt behind the camera.
Eigen::Vector2d project(const ColmapCamera& c, const Eigen::Vector3d& xc) {
  const double x = xc.x() / xc.z(), y = xc.y() / xc.z();
  const auto& p = c.params;
  switch (c.model_id) {
    case 1:  // PINHOLE fx fy cx cy
      return {p[0] * x + p[2], p[1] * y + p[3]};
    case 2: {  // SIMPLE_RADIAL f cx cy k
      const double d = 1.0 + p[3] * (x * x + y * y);
      return {p[0] * x * d + p[1], p[0] * y * d + p[2]};
    }
    case 4: {  // OPENCV fx fy cx cy k1 k2 p1 p2
      const double r2 = x * x + y * y, radial = 1.0 + p[4] * r2 + p[5] * r2 * r2;
      const double xd = x * radial + 2.0 * p[6] * x * y + p[7] * (r2 + 2.0 * x * x);
      const double yd = y * radial + p[6] * (r2 + 2.0 * y * y) + 2.0 * p[7] * x * y;
      return {p[0] * xd + p[2], p[1] * yd + p[3]};
    }
    default:
      ADD_FAILURE() << "model " << c.model_id;
      return {};
  }
}

// The camera-frame point as COLMAP computes it: R_cw X + tvec, tvec = -R_cw C.
Eigen::Vector3d camera_point(const CameraImage& im, const Eigen::Vector3d& x) {
  const Eigen::Matrix3d r_cw = im.world_from_camera.transpose();
  return r_cw * x + (-(r_cw * im.centre));
}

const ColmapCamera& camera_of(const CameraModel& m, const CameraImage& im) {
  for (const ColmapCamera& c : m.cameras) {
    if (c.id == im.camera_id) return c;
  }
  throw Error("no camera");
}

// A block: 3 x 4 images 40 m above a scene of 300 points, tilted a few degrees, three camera
// models; every point seen by the images it projects into (keypoints = exact projections).
CameraModel make_block(std::mt19937_64& rng, const Eigen::Vector3d& offset) {
  CameraModel m;
  m.format = CameraModelFormat::kColmapText;
  m.path = "synthetic";
  m.cameras = {{1, 1, 4000, 3000, {3000.0, 3001.5, 2000.5, 1499.5}},
               {2, 2, 3000, 2000, {2500.0, 1500.0, 1000.0, -0.02}},
               {3, 4, 4000, 3000, {3100.0, 3099.0, 2010.0, 1490.0, -0.05, 0.01, 1e-4, -2e-4}}};
  std::uniform_real_distribution<double> tilt(-5.0, 5.0);
  for (int i = 0; i < 12; ++i) {
    CameraImage im;
    im.image_id = static_cast<std::uint32_t>(i + 1);
    im.camera_id = static_cast<std::uint32_t>(i % 3 + 1);
    im.name = "IMG_" + std::to_string(1000 + i) + ".JPG";
    im.centre = offset + Eigen::Vector3d(20.0 * (i % 4), 25.0 * (i / 4), 40.0);
    // Nadir (PATB angles 0, 0, kappa) with a few degrees of omega and phi.
    im.world_from_camera = world_from_camera_from_patb_angles(
        {tilt(rng) * kDeg, tilt(rng) * kDeg, (i % 2 ? 90.0 : -3.0) * kDeg});
    m.images.push_back(im);
  }
  const Eigen::Matrix3Xd scene =
      testing::random_points(rng, 300, 30.0, offset + Eigen::Vector3d(30.0, 25.0, 0.0));
  for (Eigen::Index k = 0; k < scene.cols(); ++k) {
    ModelPoint p;
    p.id = static_cast<std::uint64_t>(k + 1);
    p.position = scene.col(k);
    p.position.z() = offset.z() + p.position.z() / 6.0;  // a flat scene, +-5 m
    p.rgb = {static_cast<std::uint8_t>(k), 100, 200};
    p.error = 0.5;
    for (CameraImage& im : m.images) {
      const Eigen::Vector3d xc = camera_point(im, p.position);
      if (xc.z() <= 0.0) continue;
      const ColmapCamera& c = camera_of(m, im);
      const Eigen::Vector2d uv = project(c, xc);
      if (uv.x() < 0 || uv.y() < 0 || uv.x() > double(c.width) || uv.y() > double(c.height)) {
        continue;
      }
      p.track.push_back({im.image_id, static_cast<std::uint32_t>(im.keypoints.size())});
      im.keypoints.push_back({uv.x(), uv.y(), p.id});
    }
    m.points.push_back(p);
  }
  // A keypoint that observes nothing (COLMAP's -1).
  m.images[0].keypoints.push_back({12.5, 17.25, kNoPoint3d});
  return m;
}

// Largest reprojection difference (pixels) of every observation of `a` against `b`'s keypoints.
double max_reprojection_error(const CameraModel& m) {
  std::map<std::uint32_t, const CameraImage*> by_id;
  for (const CameraImage& im : m.images) by_id[im.image_id] = &im;
  double worst = 0.0;
  std::size_t n = 0;
  for (const ModelPoint& p : m.points) {
    for (const TrackElement& e : p.track) {
      const CameraImage& im = *by_id.at(e.image);
      const Keypoint& k = im.keypoints.at(e.keypoint);
      EXPECT_EQ(k.point3d_id, p.id);
      const Eigen::Vector2d uv = project(camera_of(m, im), camera_point(im, p.position));
      worst = std::max(worst, (uv - Eigen::Vector2d(k.x, k.y)).norm());
      ++n;
    }
  }
  EXPECT_GT(n, 800u);  // the block is a real one (~950 observations)
  return worst;
}

SimilarityTransform test_similarity(const Eigen::Vector3d& t) {
  std::mt19937_64 rng(7);
  return {23.5, testing::random_rotation(rng), t};
}

class CameraModelTest : public TempDirTest {};

TEST_F(CameraModelTest, ConventionsOfTheFormats) {
  // PATB omega = phi = kappa = 0: the camera looks straight down (PATB z backward = up), image
  // x east, image top (PATB y up) north; in the OpenCV frame y (down the image) is south.
  const Eigen::Matrix3d nadir = world_from_camera_from_patb_angles({0, 0, 0});
  EXPECT_TRUE(nadir.col(2).isApprox(Eigen::Vector3d(0, 0, -1), 1e-15));  // viewing direction
  EXPECT_TRUE(nadir.col(0).isApprox(Eigen::Vector3d(1, 0, 0), 1e-15));
  EXPECT_TRUE(nadir.col(1).isApprox(Eigen::Vector3d(0, -1, 0), 1e-15));
  // Pix4D: X' = R^T (X - T) has Z' < 0 for a point in front (the camera looks down -Z').
  const Eigen::Vector3d below(0, 0, -10);
  EXPECT_LT((rotation_from_omega_phi_kappa({0.1, -0.2, 0.3}).transpose() * below).z(), 0.0);
  // COLMAP's qvec of that nadir camera is R_cw = diag(1, -1, -1): 180 degrees about x.
  const Eigen::Quaterniond q = quaternion_from_rotation(nadir.transpose());
  EXPECT_NEAR(std::abs(q.x()), 1.0, 1e-15);
  // OPK round trips through the conventions (away from gimbal lock).
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r = testing::random_rotation(rng);
    const OmegaPhiKappa a = patb_angles_from_world_from_camera(r);
    EXPECT_LT(rotation_angle_between(world_from_camera_from_patb_angles(a), r), 1e-14);
  }
}

TEST_F(CameraModelTest, ColmapTextAndBinaryRoundTrip) {
  std::mt19937_64 rng(1);
  const CameraModel m = make_block(rng, {0, 0, 0});
  EXPECT_LT(max_reprojection_error(m), 1e-12);
  for (const CameraModelFormat f :
       {CameraModelFormat::kColmapText, CameraModelFormat::kColmapBinary}) {
    const std::string dir = path(camera_model_format_name(f));
    write_camera_model(m, dir, f, {"a test"});
    EXPECT_EQ(detect_camera_model(dir), f);
    const CameraModel r = read_camera_model(dir);
    ASSERT_EQ(r.images.size(), m.images.size());
    ASSERT_EQ(r.points.size(), m.points.size());
    EXPECT_EQ(r.cameras.size(), 3u);
    for (std::size_t i = 0; i < m.images.size(); ++i) {
      EXPECT_EQ(r.images[i].name, m.images[i].name);
      EXPECT_EQ(r.images[i].keypoints.size(), m.images[i].keypoints.size());
      EXPECT_LT((r.images[i].centre - m.images[i].centre).norm(), 1e-12);
      EXPECT_LT(
          rotation_angle_between(r.images[i].world_from_camera, m.images[i].world_from_camera),
          1e-15);
    }
    EXPECT_EQ(r.images[0].keypoints.back().point3d_id, kNoPoint3d);
    for (std::size_t k = 0; k < m.points.size(); ++k) {
      EXPECT_EQ(r.points[k].position, m.points[k].position);  // shortest decimals: exact
      EXPECT_EQ(r.points[k].track.size(), m.points[k].track.size());
    }
    EXPECT_EQ(r.cameras[2].params, m.cameras[2].params);
    EXPECT_LT(max_reprojection_error(r), 1e-9);
  }
}

// The transform keeps every reprojection and maps centres and orientations as the truth says.
TEST_F(CameraModelTest, TransformKeepsReprojectionsAndMapsPoses) {
  std::mt19937_64 rng(2);
  const CameraModel truth = make_block(rng, {0, 0, 0});
  const SimilarityTransform t = test_similarity({1200.0, -3400.0, 410.0});
  CameraModel m = truth;
  transform_camera_model(m, t);
  for (const CameraModelFormat f :
       {CameraModelFormat::kColmapText, CameraModelFormat::kColmapBinary}) {
    const CameraModel& in = m;
    const std::string dir = path(std::string("t_") + camera_model_format_name(f));
    write_camera_model(in, dir, f);
    const CameraModel r = read_camera_model(dir);
    EXPECT_LT(max_reprojection_error(r), 1e-9) << camera_model_format_name(f);
    for (std::size_t i = 0; i < truth.images.size(); ++i) {
      const CameraImage& a = truth.images[i];
      const Eigen::Vector3d c = t.scale * (t.rotation * a.centre) + t.translation;
      const Eigen::Matrix3d r_cw = a.world_from_camera.transpose() * t.rotation.transpose();
      EXPECT_LT((r.images[i].centre - c).norm(), 1e-9);
      EXPECT_LT(rotation_angle_between(r.images[i].world_from_camera.transpose(), r_cw), 1e-9);
    }
    for (std::size_t k = 0; k < truth.points.size(); ++k) {
      EXPECT_LT((r.points[k].position - t * truth.points[k].position).norm(), 1e-9);
    }
  }
}

// At UTM magnitude, text keeps the positions far better than 1e-4 m and the reprojections.
TEST_F(CameraModelTest, UtmMagnitudePrecision) {
  std::mt19937_64 rng(4);
  const CameraModel truth = make_block(rng, {0, 0, 0});
  CameraModel m = truth;
  const SimilarityTransform t = test_similarity({512345.678, 5276543.21, 431.5});
  transform_camera_model(m, t);
  write_camera_model(m, path("utm"), CameraModelFormat::kColmapText);
  const CameraModel r = read_camera_model(path("utm"));
  double worst = 0.0;
  for (std::size_t i = 0; i < truth.images.size(); ++i) {
    worst = std::max(worst, (r.images[i].centre - (t * truth.images[i].centre)).norm());
  }
  for (std::size_t k = 0; k < truth.points.size(); ++k) {
    worst = std::max(worst, (r.points[k].position - t * truth.points[k].position).norm());
  }
  EXPECT_LT(worst, 1e-8);  // the requirement is 1e-4 m
  EXPECT_LT(max_reprojection_error(r), 1e-6);
}

TEST_F(CameraModelTest, EoTablesRoundTripEveryConvention) {
  std::mt19937_64 rng(5);
  CameraModel m = make_block(rng, {0, 0, 0});
  for (const CameraModelFormat f :
       {CameraModelFormat::kPix4dEo, CameraModelFormat::kMetashapeOpk, CameraModelFormat::kEoCsv}) {
    const std::string p = path(std::string("eo_") + camera_model_format_name(f) + ".txt");
    write_camera_model(m, p, f, {"comment line"});
    EXPECT_EQ(detect_camera_model(p), f);
    const CameraModel r = read_camera_model(p);
    EXPECT_EQ(r.format, f);
    ASSERT_EQ(r.images.size(), m.images.size());
    for (std::size_t i = 0; i < m.images.size(); ++i) {
      EXPECT_EQ(r.images[i].name, m.images[i].name);
      EXPECT_LT((r.images[i].centre - m.images[i].centre).norm(), 1e-12);
      EXPECT_LT(
          rotation_angle_between(r.images[i].world_from_camera, m.images[i].world_from_camera),
          1e-14);
    }
  }
  // Pix4D's header exactly, a line of known angles.
  put(path("p4d.txt"), "imageName X Y Z Omega Phi Kappa\nA.JPG 100 200 300 10 -20 30\n");
  const CameraModel p = read_camera_model(path("p4d.txt"));
  EXPECT_EQ(p.format, CameraModelFormat::kPix4dEo);
  EXPECT_TRUE(
      (p.images[0].world_from_camera * opencv_from_patb_flip())
          .isApprox(rotation_from_omega_phi_kappa({10 * kDeg, -20 * kDeg, 30 * kDeg}), 1e-15));
  // Metashape: the matrix may be R or R^T; anything else is refused.
  const Eigen::Matrix3d r = rotation_from_omega_phi_kappa({10 * kDeg, -20 * kDeg, 30 * kDeg});
  std::ostringstream ms, bad;
  ms << "# Cameras (1)\n# PhotoID, X, Y, Z, Omega, Phi, Kappa, r11, r12, r13, r21, r22, r23, "
        "r31, r32, r33\nA.JPG\t1\t2\t3\t10\t-20\t30";
  bad << ms.str();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      ms << '\t' << r(j, i);
      bad << '\t' << (i == j ? 1.0 : 0.0);
    }
  }
  put(path("ms.txt"), ms.str() + "\n");
  put(path("ms_bad.txt"), bad.str() + "\n");
  const CameraModel mm = read_camera_model(path("ms.txt"));
  EXPECT_TRUE(mm.images[0].matrix_transposed);
  EXPECT_THAT(
      [&] { read_camera_model(path("ms_bad.txt")); },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("ms_bad.txt:3: r11..r33 disagree")));
}

TEST_F(CameraModelTest, BundlerRoundTripAndConvention) {
  std::mt19937_64 rng(6);
  CameraModel m = make_block(rng, {0, 0, 0});
  m.format = CameraModelFormat::kBundler;
  for (CameraImage& im : m.images) im.bundler_intrinsics = {3000.0, -0.01, 0.001};
  for (ModelPoint& p : m.points) {
    for (TrackElement& e : p.track) {
      e.image -= 1;  // Bundler: camera index
      e.x = 1.5;
      e.y = -2.5;
    }
  }
  CameraImage unposed;
  unposed.posed = false;
  unposed.world_from_camera.setZero();
  m.images.push_back(unposed);
  write_camera_model(m, path("bundle.out"), CameraModelFormat::kBundler);
  EXPECT_EQ(detect_camera_model(path("bundle.out")), CameraModelFormat::kBundler);
  CameraModel r = read_camera_model(path("bundle.out"));
  ASSERT_EQ(r.images.size(), m.images.size());
  EXPECT_FALSE(r.images.back().posed);
  // Bundler's own convention: a point in front has X_cam = R X + t with negative z.
  std::ifstream in(path("bundle.out"));
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  std::getline(in, line);  // f k1 k2 of camera 0
  Eigen::Matrix3d rb;
  Eigen::Vector3d tb;
  in >> rb(0, 0) >> rb(0, 1) >> rb(0, 2) >> rb(1, 0) >> rb(1, 1) >> rb(1, 2) >> rb(2, 0) >>
      rb(2, 1) >> rb(2, 2) >> tb(0) >> tb(1) >> tb(2);
  const ModelPoint& seen = *std::find_if(m.points.begin(), m.points.end(), [](const ModelPoint& p) {
    return std::any_of(p.track.begin(), p.track.end(),
                       [](const TrackElement& e) { return e.image == 0; });
  });
  EXPECT_LT((rb * seen.position + tb).z(), 0.0);
  for (std::size_t i = 0; i + 1 < m.images.size(); ++i) {
    EXPECT_LT((r.images[i].centre - m.images[i].centre).norm(), 1e-12);
    EXPECT_LT(rotation_angle_between(r.images[i].world_from_camera, m.images[i].world_from_camera),
              1e-14);
  }
  const SimilarityTransform t = test_similarity({10, 20, 30});
  transform_camera_model(r, t);
  EXPECT_TRUE(r.images.back().world_from_camera.isZero(0.0));  // unposed: untouched
  EXPECT_LT((r.images[0].centre - t * m.images[0].centre).norm(), 1e-9);
}

// An ENU fit written to a UTM grid turns every camera by the meridian convergence.
TEST_F(CameraModelTest, GridConvergenceMatchesGeographicLib) {
  for (const auto& [lat, lon] :
       {std::pair{47.3, 11.2}, std::pair{47.3, 6.4}, std::pair{-33.9, 8.1}}) {
    TransformFile tf;
    tf.source_frame = "local";
    tf.fit_frame = "enu:" + std::to_string(lat) + "," + std::to_string(lon) + ",0";
    const bool north = lat > 0;
    tf.target_frame = north ? "utm:32N" : "utm:32S";
    CameraModel m;
    m.format = CameraModelFormat::kPix4dEo;
    m.path = "grid";
    CameraImage im;
    im.name = "A";
    // Looking horizontally to true north: OpenCV z = north, x = east, y = down.
    im.world_from_camera << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    m.images.push_back(im);
    const CameraModelMapSummary s = transform_camera_model(m, tf, parse_frame(tf.target_frame));
    EXPECT_TRUE(s.grid);
    const Eigen::Vector3d view = m.images[0].world_from_camera.col(2);
    const double bearing = std::atan2(view.x(), view.y()) / kDeg;  // grid bearing of true north
    double x, y, gamma, k;
    GeographicLib::TransverseMercator::UTM().Forward(9.0, lat, lon, x, y, gamma, k);
    // GeographicLib's gamma is the bearing of grid north clockwise from true north, so true
    // north lies at grid bearing -gamma.
    EXPECT_NEAR(bearing, -gamma, 1e-9) << lat << " " << lon;
    EXPECT_NEAR(s.max_frame_rotation_deg, std::abs(gamma), 1e-9);
    // And independently of GeographicLib's gamma: the grid bearing of a 1 m step north.
    const Frame utm = parse_frame(tf.target_frame);
    const Frame enu = parse_frame(tf.fit_frame);
    const Eigen::Vector3d a = convert(enu, utm, {0, 0, 0}), b = convert(enu, utm, {0, 1, 0});
    EXPECT_NEAR(bearing, std::atan2(b.x() - a.x(), b.y() - a.y()) / kDeg, 1e-6);
  }
}

TEST_F(CameraModelTest, RefusalsAndErrors) {
  std::mt19937_64 rng(8);
  CameraModel m = make_block(rng, {0, 0, 0});
  TransformFile affine;
  affine.type = TransformType::kAffine;
  EXPECT_THROW(transform_camera_model(m, affine, Frame::local()), RequestError);
  TransformFile reflect;
  reflect.similarity.rotation = Eigen::Vector3d(1, 1, -1).asDiagonal();
  reflect.reflection = true;
  EXPECT_THROW(transform_camera_model(m, reflect, Frame::local()), RequestError);
  // A bad quaternion names file and line.
  write_camera_model(m, path("bad"), CameraModelFormat::kColmapText);
  std::string images = slurp(path("bad/images.txt"));
  const auto at = images.find("\n1 ") + 3;
  images.replace(at, 1, "7");  // QW of image 1 becomes 7.xxx
  put(path("bad/images.txt"), images);
  EXPECT_THAT(
      [&] { read_camera_model(path("bad")); },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("bad/images.txt:5: the quaternion")));
  // A truncated binary file names the record and byte.
  write_camera_model(m, path("badbin"), CameraModelFormat::kColmapBinary);
  std::string pts = slurp(path("badbin/points3D.bin"));
  put(path("badbin/points3D.bin"), pts.substr(0, pts.size() - 3));
  EXPECT_THAT(
      [&] { read_camera_model(path("badbin")); },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("points3D.bin: record 299 (byte")));
  // An EO table cannot become COLMAP (no intrinsics).
  EXPECT_TRUE(
      camera_model_conversion_refused(CameraModelFormat::kEoCsv, CameraModelFormat::kColmapText));
  EXPECT_THROW(camera_model_output_format(CameraModelFormat::kPix4dEo, path("x/"), std::nullopt),
               RequestError);
}

// Detection reads regular files only: a FIFO is never opened (it would block here, and a
// sniff would eat input that its real reader needs).
TEST_F(CameraModelTest, DetectionLeavesFifosAlone) {
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  EXPECT_FALSE(detect_camera_model(path("fifo")));
  // A coordinate file is not a camera model; a plain table with the angles is.
  put(path("coords.csv"), "id,x,y,z\nA,1,2,3\n");
  EXPECT_FALSE(detect_camera_model(path("coords.csv")));
  put(path("eo.csv"), "name;E;N;H;Omega;Phi;Kappa\nA;1;2;3;0;0;0\n");
  EXPECT_EQ(detect_camera_model(path("eo.csv")), CameraModelFormat::kEoCsv);
  const CameraModel m = read_camera_model(path("eo.csv"));
  write_camera_model(m, path("eo2.csv"), CameraModelFormat::kEoCsv);
  EXPECT_THAT(slurp(path("eo2.csv")),
              ::testing::HasSubstr("name;E;N;H;Omega;Phi;Kappa\nA;1;2;3;0;0;0\n"));
  // A header naming the angles and an unknown column is an error naming the column.
  put(path("eo_bad.csv"), "name,x,y,z,omega,phi,kappa,roll\nA,1,2,3,0,0,0,0\n");
  EXPECT_THAT(
      [&] { read_camera_model(path("eo_bad.csv"), CameraModelFormat::kEoCsv); },
      ::testing::ThrowsMessage<Error>(::testing::HasSubstr("eo_bad.csv:1: column 8 (\"roll\")")));
  // COLMAP text cannot hold a name with a blank (COLMAP's reader cuts it): refused.
  std::mt19937_64 rng(12);
  CameraModel c = make_block(rng, {0, 0, 0});
  c.images[2].name = "DJI 0003.JPG";
  EXPECT_THAT([&] { write_camera_model(c, path("blank"), CameraModelFormat::kColmapText); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("has blanks")));
  write_camera_model(c, path("blank_bin"), CameraModelFormat::kColmapBinary);  // binary can
  EXPECT_EQ(read_camera_model(path("blank_bin")).images[2].name, "DJI 0003.JPG");
}

// All or none: a COLMAP output whose images.txt cannot be written leaves the old cameras.txt.
TEST_F(CameraModelTest, OutputIsAllOrNone) {
  std::mt19937_64 rng(9);
  const CameraModel m = make_block(rng, {0, 0, 0});
  std::filesystem::create_directories(path("out/images.txt"));  // a directory: cannot be replaced
  put(path("out/cameras.txt"), "old\n");
  EXPECT_THROW(write_camera_model(m, path("out"), CameraModelFormat::kColmapText), Error);
  EXPECT_EQ(slurp(path("out/cameras.txt")), "old\n");
  EXPECT_FALSE(std::filesystem::exists(path("out/points3D.txt")));
}

// Cameras as control: the centres of a model against their GNSS positions with outliers.
TEST_F(CameraModelTest, CameraCentresSolveWithRansac) {
  std::mt19937_64 rng(10);
  CameraModel m = make_block(rng, {0, 0, 0});
  const SimilarityTransform t = test_similarity({500000.0, 5200000.0, 400.0});
  std::ofstream gnss(path("gnss.csv"));
  gnss << "id,e,n,h\n";
  std::normal_distribution<double> noise(0.0, 0.02);
  for (std::size_t i = 0; i < m.images.size(); ++i) {
    Eigen::Vector3d g = t * m.images[i].centre;
    g += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i == 3) g.x() += 25.0;  // a GNSS outlier
    gnss.precision(17);
    gnss << m.images[i].name << ',' << g.x() << ',' << g.y() << ',' << g.z() << '\n';
  }
  gnss.close();
  SolveRequest q;
  q.model_path = "synthetic";
  q.model_points = camera_centres(m, Frame::local());
  q.control_path = path("gnss.csv");
  q.control_frame = Frame::utm(32, true);
  q.fit_frame = FitFrameChoice::kControl;
  q.adjustment.ransac_threshold_m = 1.0;
  const SolveReport r = run_solve(q);
  ASSERT_TRUE(r.ok()) << r.reason;
  EXPECT_EQ(r.rejected_ids(), std::vector<std::string>{"IMG_1003.JPG"});
  EXPECT_NEAR(r.final_similarity().scale, 23.5, 0.01);
  EXPECT_LT(rotation_angle_between(r.final_similarity().rotation, t.rotation), 1e-3);
}

// Interop: COLMAP 3.8 itself reads the written model, converts it to binary and back, and the
// poses it writes are ours.
TEST_F(CameraModelTest, ColmapReadsOurModel) {
  if (std::system("command -v colmap >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "colmap is not installed (Debian package colmap): interop test skipped";
  }
  std::mt19937_64 rng(11);
  CameraModel m = make_block(rng, {0, 0, 0});
  transform_camera_model(m, test_similarity({512345.678, 5276543.21, 431.5}));
  write_camera_model(m, path("ours"), CameraModelFormat::kColmapText, {"georient test"});
  std::filesystem::create_directories(path("bin"));
  std::filesystem::create_directories(path("txt"));
  const std::string env = "QT_QPA_PLATFORM=offscreen ";
  ASSERT_EQ(
      std::system((env + "colmap model_converter --input_path " + path("ours") + " --output_path " +
                   path("bin") + " --output_type BIN >" + path("c1.log") + " 2>&1")
                      .c_str()),
      0)
      << slurp(path("c1.log"));
  ASSERT_EQ(
      std::system((env + "colmap model_converter --input_path " + path("bin") + " --output_path " +
                   path("txt") + " --output_type TXT >" + path("c2.log") + " 2>&1")
                      .c_str()),
      0)
      << slurp(path("c2.log"));
  ASSERT_EQ(std::system((env + "colmap model_analyzer --path " + path("bin") + " >" +
                         path("a.log") + " 2>&1")
                            .c_str()),
            0)
      << slurp(path("a.log"));
  const std::string analysis = slurp(path("a.log"));
  EXPECT_THAT(analysis, ::testing::HasSubstr("Registered images: 12"));
  EXPECT_THAT(analysis, ::testing::HasSubstr("Points: 300"));
  const CameraModel b = read_camera_model(path("bin"));
  EXPECT_EQ(b.format, CameraModelFormat::kColmapBinary);
  ASSERT_EQ(b.images.size(), m.images.size());
  for (const CameraImage& im : b.images) {  // COLMAP may reorder: match by name
    const CameraImage& o = m.images.at(static_cast<std::size_t>(m.find_image(im.name)));
    EXPECT_LT((im.centre - o.centre).norm(), 1e-8);
    EXPECT_LT(rotation_angle_between(im.world_from_camera, o.world_from_camera), 1e-12);
  }
  EXPECT_LT(max_reprojection_error(b), 1e-6);
  const CameraModel t = read_camera_model(path("txt"));
  EXPECT_EQ(t.points.size(), 300u);
  // COLMAP's own text writer: report how many digits survive (the issue: it loses some).
  double worst = 0.0;
  for (const CameraImage& im : t.images) {
    worst = std::max(
        worst,
        (im.centre - m.images.at(static_cast<std::size_t>(m.find_image(im.name))).centre).norm());
  }
  RecordProperty("colmap_text_centre_error_m", std::to_string(worst));
  std::cout << "COLMAP's own text writer: largest camera-centre change " << worst << " m\n";
}

}  // namespace
}  // namespace georient
