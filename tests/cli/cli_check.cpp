// cli_check: assertions on the outputs of the real `georient` binary, for tests/cli (no python3
// on a fresh Debian machine). Two modes:
//
//   cli_check report REPORT.json --scale S --ppm P --largest ID [--check ID,ID,...]
//       the solve --json report: schema 1, status ok and usable; |scale / S - 1| <= P ppm; ID has
//       the largest 3-D residual among the control points (and summary.control agrees); the
//       check points are exactly the listed ids; every residual obeys the documented convention
//       v = control - fitted (docs/JSON_REPORT.md) to 1e-9 m.
//   cli_check geodetic APPLIED.csv CONTROL.csv TOL_M ID...
//       `apply --to geodetic` output against the surveyed geodetic control: for each ID the
//       horizontal (north, east, on a sphere of radius 6371 km: fine at the cm level over a
//       block) and vertical differences are within TOL_M metres.
//
// Prints what it measured; exits 0 when every assertion holds, 1 otherwise.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

int failures = 0;

void expect(bool ok, const std::string& what) {
  std::cout << (ok ? "ok:   " : "FAIL: ") << what << '\n';
  if (!ok) ++failures;
}

std::vector<std::string> split(const std::string& s, char delim) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string f;
  while (std::getline(ss, f, delim)) out.push_back(f);
  return out;
}

int check_report(int argc, char** argv) {
  if (argc < 3) return 2;
  std::ifstream in(argv[2]);
  if (!in) {
    std::cerr << "cli_check: cannot open " << argv[2] << '\n';
    return 1;
  }
  double want_scale = 0, ppm = 0;
  std::string largest, checks;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--scale")
      want_scale = std::atof(argv[i + 1]);
    else if (k == "--ppm")
      ppm = std::atof(argv[i + 1]);
    else if (k == "--largest")
      largest = argv[i + 1];
    else if (k == "--check")
      checks = argv[i + 1];
    else
      return 2;
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    std::cerr << "cli_check: " << argv[2] << ": " << e.what() << '\n';
    return 1;
  }
  expect(j.value("georient_report", 0) == 2, "georient_report == 2");
  expect(j.value("status", "") == "ok", "status == \"ok\" (got " + j.value("status", "?") + ")");
  expect(j.value("usable", false), "usable == true");
  if (!j.contains("transform") || !j.contains("points")) {
    expect(false, "report has \"transform\" and \"points\"");
    return 1;
  }
  const double s = j["transform"]["scale"].get<double>();
  const double dev_ppm = (s / want_scale - 1.0) * 1e6;
  std::ostringstream msg;
  msg.precision(10);
  msg << "scale " << s << " within " << ppm << " ppm of " << want_scale << " (" << dev_ppm
      << " ppm)";
  expect(std::abs(dev_ppm) <= ppm, msg.str());

  std::string max_id;
  double max_norm = -1;
  std::vector<std::string> check_ids;
  double worst_convention = 0;
  for (const auto& p : j["points"]) {
    const std::string id = p["id"].get<std::string>();
    if (p["use"] == "control") {
      const double n = p["norm_3d"].get<double>();
      if (n > max_norm) max_norm = n, max_id = id;
    } else {
      check_ids.push_back(id);
    }
    for (int k = 0; k < 3; ++k) {
      const double v = p["control_fit_frame"][k].get<double>() -
                       p["fitted_fit_frame"][k].get<double>() -
                       p["residual_fit_frame"][k].get<double>();
      worst_convention = std::max(worst_convention, std::abs(v));
    }
  }
  expect(max_id == largest, "largest control residual: " + max_id + " (" +
                                std::to_string(max_norm) + " m), expected " + largest);
  expect(j["summary"]["control"]["largest_id"] == largest,
         "summary.control.largest_id == " + largest);
  if (!checks.empty()) {
    expect(check_ids == split(checks, ','), "check points are exactly " + checks);
    expect(j["summary"]["check"]["count"].get<std::size_t>() == check_ids.size(),
           "summary.check.count == number of check points");
  }
  expect(worst_convention <= 1e-9, "residual_fit_frame == control - fitted (max deviation " +
                                       std::to_string(worst_convention) + " m)");
  return failures ? 1 : 0;
}

// id -> (lat, lon, h) of a CSV with '#' comments and one header line starting with "id".
std::map<std::string, std::vector<double>> read_geodetic(const char* path) {
  std::map<std::string, std::vector<double>> out;
  std::ifstream in(path);
  if (!in) {
    std::cerr << "cli_check: cannot open " << path << '\n';
    std::exit(1);
  }
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("id", 0) == 0) continue;
    const auto f = split(line, ',');
    if (f.size() < 4) continue;
    out[f[0]] = {std::atof(f[1].c_str()), std::atof(f[2].c_str()), std::atof(f[3].c_str())};
  }
  return out;
}

int check_geodetic(int argc, char** argv) {
  if (argc < 6) return 2;
  const auto applied = read_geodetic(argv[2]);
  const auto control = read_geodetic(argv[3]);
  const double tol = std::atof(argv[4]);
  constexpr double kDeg = M_PI / 180.0, kRadius = 6371000.0;
  for (int i = 5; i < argc; ++i) {
    const std::string id = argv[i];
    if (!applied.count(id) || !control.count(id)) {
      expect(false, id + " is in both " + argv[2] + " and " + argv[3]);
      continue;
    }
    const auto& a = applied.at(id);
    const auto& c = control.at(id);
    const double dn = (a[0] - c[0]) * kDeg * kRadius;
    const double de = (a[1] - c[1]) * kDeg * kRadius * std::cos(c[0] * kDeg);
    const double du = a[2] - c[2];
    std::ostringstream msg;
    msg.precision(4);
    msg << std::fixed << id << ": applied - control = (dN " << dn << ", dE " << de << ", dU " << du
        << ") m, tolerance " << tol << " m";
    expect(std::hypot(dn, de) <= tol && std::abs(du) <= tol, msg.str());
  }
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  int rc = 2;
  if (mode == "report") rc = check_report(argc, argv);
  if (mode == "geodetic") rc = check_geodetic(argc, argv);
  if (rc == 2) {
    std::cerr
        << "usage: cli_check report REPORT.json --scale S --ppm P --largest ID [--check IDS]\n"
           "       cli_check geodetic APPLIED.csv CONTROL.csv TOL_M ID...\n";
  }
  return rc;
}
