// The stages of run_solve (lib/src/workflow/solve_pipeline.hpp): request errors before any file,
// pairing in columns, the fit problem equal to the geodesy conversions, and the memory a point
// costs (the bookkeeping that keeps `solve` at a few hundred bytes per point, issue 13 item 7).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "georient/error.hpp"
#include "georient/geodesy.hpp"
#include "test_util.hpp"
#include "workflow/solve_pipeline.hpp"

namespace georient::solve_stages {
namespace {

using ::testing::HasSubstr;

// A scratch directory removed at the end of the test.
class SolvePipeline : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("georient_pipeline_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

// UTM 32N control around (47 N, 9 E) and a local model of the same points (a shifted copy: the
// fit does not matter here, only the frames).
const char* kModel = "id,x,y,z\nA,0,0,0\nB,400,30,5\nC,80,350,-4\nD,390,410,12\nE,200,200,40\n";
const char* kUtm =
    "id,e,n,h,se,sn,su\nA,500000,5205000,400,0.01,0.02,0.03\nB,500400,5205030,405,0.01,0.02,0.03\n"
    "C,500080,5205350,396,0.01,0.02,0.03\nD,500390,5205410,412,0.01,0.02,0.03\n"
    "E,500200,5205200,440,0.01,0.02,0.03\n";

SolveRequest utm_request(const std::string& model, const std::string& control) {
  SolveRequest q;
  q.model_path = model;
  q.control_path = control;
  q.control_frame = Frame::utm(32, true);
  return q;
}

TEST_F(SolvePipeline, RequestErrorsWinOverAMissingFile) {
  // Each request is wrong in itself; the files do not exist. The option must be named, not
  // "cannot open": validate_request runs before any file is opened.
  SolveRequest q;
  q.model_path = (dir_ / "missing_model.csv").string();
  q.control_path = (dir_ / "missing_control.csv").string();
  {
    SolveRequest r = q;
    r.fit_frame = FitFrameChoice::kEnu;  // local control
    EXPECT_ERROR_WITH(run_solve(r), "needs Earth-tied control");
  }
  {
    SolveRequest r = q;
    r.adjustment.snoop = true;
    r.adjustment.ransac_threshold_m = 0.1;
    EXPECT_ERROR_WITH(run_solve(r), "--snoop and --robust are alternatives");
  }
  {
    SolveRequest r = q;
    r.transform_type = TransformType::kAffine;
    r.method = Method::kArunSvd;
    EXPECT_ERROR_WITH(run_solve(r), "--kind affine needs --method affine");
  }
  {
    SolveRequest r = q;
    r.control_frame = Frame::utm(32, true);
    r.local_unit = LengthUnit::kFoot;
    EXPECT_ERROR_WITH(run_solve(r), "is Earth-tied, in metres");
  }
  {
    SolveRequest r = q;
    r.control_read.columns = "PNEQ";  // Q is no column letter
    EXPECT_ERROR_WITH(run_solve(r), "missing_control.csv: ");
    EXPECT_THROW(validate_request(r), Error);
  }
  // The same request with valid options reaches the files.
  EXPECT_ERROR_WITH(run_solve(q), "missing_model.csv: cannot open");
}

TEST_F(SolvePipeline, PairsByIdInModelOrderAndListsTheRest) {
  SolveRequest q;
  q.model_path = write("m.csv", "id,x,y,z\nA,1,2,3\nB,4,5,6\nC,7,8,9\nD,1,1,1\n");
  q.control_path = write("c.csv", "id,x,y,z\nX,0,0,0\nD,10,11,12\nA,13,14,15\nB,16,17,18\n");
  q.check_ids = {"B"};
  const PairedPoints p = read_and_match(q);
  ASSERT_EQ(p.size(), 3);
  EXPECT_EQ(p.ids[0], "A");
  EXPECT_EQ(p.ids[1], "B");
  EXPECT_EQ(p.ids[2], "D");
  EXPECT_EQ(p.model.col(2), Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(p.control.col(2), Eigen::Vector3d(10, 11, 12));
  EXPECT_EQ(p.control.col(0), Eigen::Vector3d(13, 14, 15));
  EXPECT_EQ(p.model_line, (std::vector<int>{2, 3, 5}));
  EXPECT_EQ(p.control_line, (std::vector<int>{4, 5, 3}));
  EXPECT_EQ(p.check, (std::vector<bool>{false, true, false}));
  EXPECT_EQ(p.only_in_model, (std::vector<std::string>{"C"}));
  EXPECT_EQ(p.only_in_control, (std::vector<std::string>{"X"}));
  EXPECT_FALSE(p.control_sigmas);

  q.check_ids = {"X"};
  try {
    read_and_match(q);
    ADD_FAILURE() << "no RequestError";
  } catch (const RequestError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'X' is not in both files"));
    EXPECT_THAT(e.what(), HasSubstr("m.csv: missing"));
    EXPECT_THAT(e.what(), HasSubstr("c.csv: present"));
  }
}

TEST_F(SolvePipeline, CovariancesFollowTheirPointsWhenUnpairedOnesAreDropped) {
  SolveRequest q;
  q.model_path = write("m.csv", "id,x,y,z,sigma\nA,1,2,3,0.1\nC,7,8,9,0.2\nD,1,1,1,0.3\n");
  q.control_path = write("c.csv", "id,x,y,z,sx,sy,sz\nD,10,11,12,1,2,3\nA,13,14,15,4,5,6\n");
  q.adjustment.refine = true;  // an adjustment keeps the covariances
  q.weighting = Weighting::kSigma;
  const PairedPoints p = read_and_match(q);
  ASSERT_EQ(p.size(), 2);
  EXPECT_EQ(p.ids[1], "D");
  ASSERT_EQ(p.model_covariance.size(), 2u);
  ASSERT_EQ(p.control_covariance.size(), 2u);
  EXPECT_EQ(p.model_covariance[1], Eigen::Matrix3d(0.09 * Eigen::Matrix3d::Identity()));
  EXPECT_EQ(p.control_covariance[0], Eigen::Vector3d(16, 25, 36).asDiagonal().toDenseMatrix());
  EXPECT_EQ(p.control_covariance[1], Eigen::Vector3d(1, 4, 9).asDiagonal().toDenseMatrix());
  EXPECT_EQ(p.control_trace, (std::vector<double>{77, 14}));
  EXPECT_TRUE(p.model_sigmas);
  EXPECT_TRUE(p.control_sigmas);
}

TEST_F(SolvePipeline, IdListKeepsTheMaskedIdsInOrder) {
  IdList ids;
  for (const char* id : {"alpha", "", "b", "gamma_delta_epsilon_long_id", "z"}) ids.push_back(id);
  ASSERT_EQ(ids.size(), 5u);
  EXPECT_EQ(ids[3], "gamma_delta_epsilon_long_id");
  ids.keep({true, false, false, true, true});
  ASSERT_EQ(ids.size(), 3u);
  EXPECT_EQ(ids[0], "alpha");
  EXPECT_EQ(ids[1], "gamma_delta_epsilon_long_id");
  EXPECT_EQ(ids[2], "z");
}

TEST_F(SolvePipeline, FitFramePointsOfUtmControlAreTheGeodesyConversion) {
  SolveRequest q = utm_request(write("m.csv", kModel), write("c.csv", kUtm));
  q.check_ids = {"E"};  // not in the ENU origin
  const Frame utm = q.control_frame;
  PairedPoints paired = read_and_match(q);
  const Eigen::Matrix3Xd read = paired.control;
  const FitProblem f = make_fit_problem(q, std::move(paired));
  ASSERT_EQ(f.fit.kind, FrameKind::kEnu);
  // The origin: the geodetic centroid of the four control points (the check point left out).
  Eigen::Matrix3Xd fit_ecef(3, 4);
  for (int i = 0; i < 4; ++i) fit_ecef.col(i) = to_ecef(utm, read.col(i));
  const Eigen::Vector3d origin = geodetic_centroid(fit_ecef, utm.ellipsoid);
  EXPECT_EQ(f.fit, Frame::enu(origin(0), origin(1), origin(2)));
  const LocalTangentFrame enu(f.fit);
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const Eigen::Vector3d ecef = to_ecef(utm, read.col(i));
    EXPECT_LT((f.target.col(i) - enu.enu_from_ecef(ecef)).norm(), 1e-9) << i;
    // Each point's horizon: a fit-frame vector into the point's own (E, N, U).
    const Eigen::Vector3d llh = from_ecef(Frame::geodetic(), ecef);
    const Eigen::Vector3d v(0.01, -0.02, 0.03);
    const Eigen::Vector3d expected =
        enu_from_ecef_rotation(llh(0), llh(1)) * (enu.rotation().transpose() * v);
    EXPECT_LT((f.to_point_enu(i, v) - expected).norm(), 1e-15) << i;
  }
  EXPECT_EQ(f.weights, (Eigen::Matrix<double, 5, 1>() << 1, 1, 1, 1, 0).finished());
  EXPECT_EQ(f.source.col(3), Eigen::Vector3d(390, 410, 12));  // local model: as read
  EXPECT_TRUE(f.target_covariances.empty());  // no adjustment: no covariance is kept
}

TEST_F(SolvePipeline, FitFramePointsOfEcefFitAndCovariances) {
  SolveRequest q = utm_request(write("m.csv", kModel), write("c.csv", kUtm));
  q.fit_frame = FitFrameChoice::kEcef;
  q.adjustment.refine = true;
  const Frame utm = q.control_frame;
  PairedPoints paired = read_and_match(q);
  const Eigen::Matrix3Xd read = paired.control;
  ASSERT_TRUE(paired.control_sigmas);
  ASSERT_EQ(paired.control_covariance.size(), 5u);
  const FitProblem f = make_fit_problem(q, std::move(paired));
  ASSERT_EQ(f.fit.kind, FrameKind::kEcef);
  ASSERT_EQ(f.target_covariances.size(), 5u);
  const Eigen::Matrix3d c = Eigen::Vector3d(0.01, 0.02, 0.03).cwiseAbs2().asDiagonal();
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    EXPECT_LT((f.target.col(i) - to_ecef(utm, read.col(i))).norm(), 1e-9) << i;
    const Eigen::Matrix3d j = ecef_jacobian(utm, read.col(i));
    EXPECT_LT((f.target_covariances[static_cast<std::size_t>(i)] - j * c * j.transpose())
                  .cwiseAbs()
                  .maxCoeff(),
              1e-18)
        << i;
  }
}

TEST_F(SolvePipeline, ControlFrameFitKeepsTheGridAndNeedsNoHorizon) {
  SolveRequest q = utm_request(write("m.csv", kModel), write("c.csv", kUtm));
  q.fit_frame = FitFrameChoice::kControl;
  PairedPoints paired = read_and_match(q);
  const Eigen::Matrix3Xd read = paired.control;
  const FitProblem f = make_fit_problem(q, std::move(paired));
  EXPECT_EQ(f.fit, q.control_frame);
  EXPECT_EQ(f.target, read);
  EXPECT_EQ(f.horizon.cols(), 0);
  const Eigen::Vector3d v(1, 2, 3);
  EXPECT_EQ(f.to_point_enu(0, v), v);  // grid fit: easting, northing, height differences
}

TEST_F(SolvePipeline, ConversionErrorNamesFileLineAndPoint) {
  SolveRequest q = utm_request(write("m.csv", kModel),
                               write("c.csv",
                                     "id,e,n,h\nA,500000,5205000,0\nB,1200000,5205000,0\n"
                                     "C,500080,5205350,0\n"));
  PairedPoints paired = read_and_match(q);
  EXPECT_ERROR_WITH(make_fit_problem(q, std::move(paired)), "c.csv:3: point 'B': ");
  q.weighting = Weighting::kSigma;  // no sigma columns
  q.control_path = write("c2.csv", "id,x,y,z\nA,0,0,0\nB,1,0,0\nC,0,1,0\n");
  q.control_frame = Frame::local();
  EXPECT_ERROR_WITH(make_fit_problem(q, read_and_match(q)),
                    "c2.csv:2: point 'A' has no standard deviations, but --weights sigma");
}

// The regression guard of issue 13 item 7 (not a timing test): what one point costs in the
// stages' columns. The old path held two CoordinateRecord (168 bytes each, ids as std::string)
// plus a Matched copy with two optional covariances (160 bytes) per point: > 500 bytes. The
// bounds below are the columns' own sizes plus slack for growth by doubling.
std::size_t bytes(const PairedPoints& p) {
  return p.ids.capacity_bytes() + sizeof(double) * (p.model.size() + p.control.size()) +
         sizeof(int) * (p.model_line.capacity() + p.control_line.capacity()) +
         sizeof(Eigen::Matrix3d) *
             (p.model_covariance.capacity() + p.control_covariance.capacity()) +
         sizeof(double) * p.control_trace.capacity() + p.check.capacity() / 8;
}
std::size_t bytes(const FitProblem& f) {
  return f.ids.capacity_bytes() +
         sizeof(double) * (f.source.size() + f.model_as_read.size() + f.target.size() +
                           f.weights.size() + f.horizon.size()) +
         sizeof(int) * (f.model_line.capacity() + f.control_line.capacity()) +
         sizeof(Eigen::Matrix3d) *
             (f.target_covariances.capacity() + f.source_covariances.capacity()) +
         f.check.capacity() / 8;
}

TEST_F(SolvePipeline, APointCostsAFewDozenBytesInTheColumns) {
  const int n = 20000;
  std::string model = "id,x,y,z\n", control = "id,e,n,h,se,sn,su\n";
  for (int i = 0; i < n; ++i) {
    const double x = i % 150, y = i / 150;  // ids "P0" .. "P19999": 2-6 characters
    model += "P" + std::to_string(i) + "," + std::to_string(x) + "," + std::to_string(y) + ",1\n";
    control += "P" + std::to_string(i) + "," + std::to_string(500000 + x) + "," +
               std::to_string(5205000 + y) + ",400,0.01,0.01,0.02\n";
  }
  SolveRequest q = utm_request(write("m.csv", model), write("c.csv", control));
  PairedPoints paired = read_and_match(q);
  ASSERT_EQ(paired.size(), n);
  // ids ~12 (+ growth), model and control 48, lines 8: no covariance without an adjustment.
  EXPECT_TRUE(paired.control_covariance.empty());
  EXPECT_TRUE(paired.control_trace.empty());
  EXPECT_LE(bytes(paired), 100u * n);
  const FitProblem f = make_fit_problem(q, std::move(paired));
  // source, target 48, weights 8, horizon 16, ids, lines: under 120 bytes a point.
  EXPECT_LE(bytes(f), 120u * n);

  q.adjustment.refine = true;  // with an adjustment the covariances are kept, 72 bytes each
  const PairedPoints with_cov = read_and_match(q);
  EXPECT_EQ(with_cov.control_covariance.size(), static_cast<std::size_t>(n));
  EXPECT_LE(bytes(with_cov), (100u + 72u) * n);
}

}  // namespace
}  // namespace georient::solve_stages
