// Fuzz harness: the coordinate-file reader (coordinate_file.hpp, read_coordinates from a stream).
//
// Input layout: byte 0 selects the frame (value % 6; the seeds use the digits '0'..'5'):
//   0 local, 1 ecef, 2 geodetic, 3 utm:32N, 4 ups:S, 5 enu:47,8,400
// and the read options ((value / 6) % 4): 0 none, 1 --decimal-comma, 2 --columns PNEZD with the
// descriptions kept, 3 --columns "id,x,y,z,sigma [mm]" with metres as the coordinate unit.
// The remaining bytes are the file. On success the accessors and match_by_id run on the result,
// and the reader's documented guarantees are checked: ids non-empty and unique, line numbers
// increasing, coordinates and covariances finite, geodetic latitudes in [-90, 90].
#include <cmath>
#include <set>
#include <sstream>
#include <string>

#include "fuzz_common.hpp"
#include "georient/coordinate_file.hpp"
#include "georient/error.hpp"

namespace {

georient::Frame frame_for(std::uint8_t selector) {
  switch (selector % 6) {
    case 0:
      return georient::Frame::local();
    case 1:
      return georient::Frame::ecef();
    case 2:
      return georient::Frame::geodetic();
    case 3:
      return georient::Frame::utm(32, true);
    case 4:
      return georient::Frame::ups(false);
    default:
      return georient::Frame::enu(47.0, 8.0, 400.0);
  }
}

georient::ReadOptions options_for(std::uint8_t selector) {
  georient::ReadOptions o;
  switch ((selector / 6) % 4) {
    case 1:
      o.decimal_comma = true;
      break;
    case 2:
      o.columns = "PNEZD";
      o.keep_descriptions = true;
      break;
    case 3:
      o.columns = "id,x,y,z,sigma [mm]";
      o.coordinate_unit = georient::LengthUnit::kMetre;
      break;
    default:
      break;
  }
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using georient::fuzz::fuzz_invariant;
  if (size == 0) return 0;
  const georient::Frame frame = frame_for(data[0]);
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  try {
    const georient::CoordinateFile file =
        georient::read_coordinates(in, "fuzz.csv", frame, options_for(data[0]));
    fuzz_invariant(!file.records.empty(), "a file without records was accepted");
    std::set<std::string> ids;
    int previous_line = 0;
    for (const georient::CoordinateRecord& r : file.records) {
      fuzz_invariant(!r.id.empty(), "empty id accepted");
      fuzz_invariant(ids.insert(r.id).second, "duplicate id accepted");
      fuzz_invariant(r.line > previous_line, "line numbers not increasing");
      previous_line = r.line;
      fuzz_invariant(r.coords.allFinite(), "non-finite coordinate accepted");
      if (frame.kind == georient::FrameKind::kGeodetic) {
        fuzz_invariant(std::abs(r.coords.x()) <= 90.0, "latitude outside [-90, 90] accepted");
      }
      fuzz_invariant(
          r.covariance.has_value() == (file.sigma_layout != georient::SigmaLayout::kNone),
          "covariance presence disagrees with the sigma layout");
      if (r.covariance) {
        fuzz_invariant(r.covariance->allFinite(), "non-finite covariance accepted");
        fuzz_invariant((r.covariance->diagonal().array() > 0.0).all(),
                       "non-positive variance accepted");
      }
      fuzz_invariant(file.find(r.id) == &r, "find() does not return the record");
    }
    fuzz_invariant(file.coordinates().cols() == static_cast<Eigen::Index>(file.records.size()),
                   "coordinates() has the wrong size");
    const georient::Matched m = georient::match_by_id(file, file);
    fuzz_invariant(
        m.ids.size() == file.records.size() && m.only_in_source.empty() && m.only_in_target.empty(),
        "a file matched with itself lost points");
  } catch (const georient::Error&) {
    // Malformed input: the expected outcome.
  }
  return 0;
}
