// georient: apply_to_coordinate_file and the frame hints; see apply_coordinates.hpp.
#include "georient/apply_coordinates.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>

#include "georient/error.hpp"
#include "georient/workflow.hpp"
#include "text/text.hpp"

namespace georient {
namespace {

std::string column_names(const Frame& f) {
  switch (f.kind) {
    case FrameKind::kGeodetic:
      return "id,lat,lon,h";
    case FrameKind::kUtmUps:
      return "id,e,n,h";
    case FrameKind::kEnu:
      return "id,e,n,u";
    case FrameKind::kCrs: {  // the CRS's axis abbreviations, in its order: the file reads back
      std::string names = "id";
      for (const AxisDescription& a : describe_frame(f).axes) {
        names += ',';
        for (char c : a.abbreviation) {
          names += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        }
      }
      return names;
    }
    default:
      return "id,x,y,z";
  }
}

// A text field as the coordinate reader reads it back: quoted when it holds a delimiter, a quote,
// a comment mark or edge blanks.
void append_text(std::string& line, const std::string& value) {
  const bool quote = value.empty() || value.find_first_of(",;\t\"#") != std::string::npos ||
                     value.front() == ' ' || value.back() == ' ';
  if (!quote) {
    line += value;
    return;
  }
  text::append_quoted(line, value);
}

// Shortest round trip (decimals < 0) or fixed decimals (at most kMaxOutputDecimals + 5).
void append_number(std::string& line, double v, int decimals) {
  if (decimals < 0) return text::append_shortest(line, v);
  text::append_fixed(line, v, decimals);
}

// ",sigma_a,sigma_b,sigma_c,r_a_b,r_a_c,r_b_c" for the coordinate names of "id,a,b,c".
std::string sigma_column_names(const std::string& names) {
  std::vector<std::string> axes;
  for (std::size_t from = names.find(',') + 1; from != 0;) {
    const std::size_t comma = names.find(',', from);
    axes.push_back(
        names.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    from = comma + 1;
  }
  std::string s;
  for (const std::string& a : axes) s += ",sigma_" + a;
  for (auto [i, j] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
    s += ",r_" + axes[static_cast<std::size_t>(i)] + "_" + axes[static_cast<std::size_t>(j)];
  }
  return s;
}

// The three standard deviations and correlations of a covariance: shortest round trip, or with
// fixed decimals (--decimals) 4 significant digits and 4 decimals, so that neither a small sigma
// nor a correlation near 1 rounds to a value the reader refuses (0, |r| = 1).
void append_sigmas(std::string& line, const Eigen::Matrix3d& c, int decimals) {
  const Eigen::Vector3d sd = c.diagonal().cwiseMax(0.0).cwiseSqrt();
  for (int a = 0; a < 3; ++a) {
    line += ',';
    if (decimals < 0) {
      text::append_shortest(line, sd(a));
    } else {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.4g", sd(a));
      line += buf;
    }
  }
  for (auto [i, j] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
    const double d = sd(i) * sd(j);
    const double r = d > 0.0 ? std::clamp(c(i, j) / d, -1.0, 1.0) : 0.0;
    line += ',';
    if (decimals < 0) {
      text::append_shortest(line, r);
    } else {
      text::append_fixed(line, std::clamp(r, -0.9999, 0.9999), 4);
    }
  }
}

double wrap180(double deg) {
  double d = std::fmod(deg + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

}  // namespace

UtmZoneCheck::UtmZoneCheck(const Frame& frame) : frame_(frame) {
  if (frame.kind == FrameKind::kUtmUps && frame.zone > 0) {
    central_meridian_ = -183.0 + 6.0 * frame.zone;
  }
}

void UtmZoneCheck::add(const std::string& id, double lat, double lon) {
  if (frame_.kind != FrameKind::kUtmUps || frame_.zone == 0) return;
  const double d = std::abs(wrap180(lon - central_meridian_));
  if (d > kUtmZoneTolerance) {
    ++far_;
    if (d > farthest_) {
      farthest_ = d;
      farthest_lon_ = lon;
      farthest_id_ = id;
    }
  }
  if (frame_.north ? lat < 0.0 : lat > 0.0) {
    if (other_hemisphere_++ == 0) {
      other_id_ = id;
      other_lat_ = lat;
    }
  }
}

std::optional<std::string> UtmZoneCheck::warning(const std::string& what) const {
  if (far_ == 0 && other_hemisphere_ == 0) return std::nullopt;
  char buf[512];
  std::string out;
  const std::string frame = "UTM zone " + std::to_string(frame_.zone) + (frame_.north ? "N" : "S");
  if (far_ > 0) {
    const int right = static_cast<int>(std::floor((wrap180(farthest_lon_) + 180.0) / 6.0)) % 60 + 1;
    std::snprintf(buf, sizeof buf,
                  "points of %s lie up to %.2f deg from the central meridian of %s (%.0f deg), "
                  "beyond the zone's +-3 deg (farthest: '%s' at longitude %.4f, which is in "
                  "zone %d): is the zone right?",
                  what.c_str(), farthest_, frame.c_str(), central_meridian_, farthest_id_.c_str(),
                  farthest_lon_, right);
    out = buf;
  }
  if (other_hemisphere_ > 0) {
    std::snprintf(buf, sizeof buf,
                  "points of %s lie in the %s hemisphere, but the frame is %s (first: '%s' at "
                  "latitude %.4f): is the hemisphere right?",
                  what.c_str(), frame_.north ? "southern" : "northern", frame.c_str(),
                  other_id_.c_str(), other_lat_);
    out += (out.empty() ? "" : "; ") + std::string(buf);
  }
  return out;
}

bool looks_geodetic(const Eigen::Matrix3Xd& c) {
  if (c.cols() < 3 || !c.allFinite()) return false;
  const Eigen::Vector3d lo = c.rowwise().minCoeff(), hi = c.rowwise().maxCoeff();
  const Eigen::Vector3d extent = hi - lo;
  auto in = [&](int k, double a, double b) { return lo(k) >= a && hi(k) <= b; };
  const bool ranges =
      in(0, -180.0, 360.0) && in(1, -180.0, 360.0) && (in(0, -90.0, 90.0) || in(1, -90.0, 90.0));
  const double horizontal = std::max(extent(0), extent(1));
  return ranges && horizontal > 0.0 && horizontal < 1.0 && extent(2) > 10.0 * horizontal;
}

CoordinateApplyResult apply_to_coordinate_file(const TransformFile& transform,
                                               const Frame& output_frame, const std::string& input,
                                               std::ostream& out,
                                               const CoordinateApplyOptions& options) {
  if (options.decimals && (*options.decimals < 0 || *options.decimals > kMaxOutputDecimals)) {
    throw Error("decimals must be in 0.." + std::to_string(kMaxOutputDecimals));
  }
  if (options.sigma && !transform.covariance) {
    throw Error(
        "--sigma: the transform file has no covariance (it was written by a solve without an "
        "adjustment: solve --refine writes one)");
  }
  const Frame source_frame = parse_frame(transform.source_frame);
  ReadOptions read = options.read;
  read.keep_descriptions = true;
  CoordinateReader reader(input, source_frame, read);
  const std::size_t n = std::max<std::size_t>(1, options.chunk_points);
  std::vector<CoordinateRecord> chunk(n);
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(n));
  bool angular = output_frame.kind == FrameKind::kGeodetic;
  if (output_frame.kind == FrameKind::kCrs) {  // degrees on the CRS's first two axes
    angular = describe_frame(output_frame).axes[0].unit.find("degree") != std::string::npos;
  }
  const int length_decimals = options.decimals ? *options.decimals : -1;
  const int angle_decimals = options.decimals ? *options.decimals + 5 : -1;
  const bool utm = output_frame.kind == FrameKind::kUtmUps && output_frame.zone > 0;
  UtmZoneCheck zone(output_frame);
  CoordinateApplyResult result;
  bool header = false;
  std::string text;
  for (;;) {
    std::size_t k = 0;
    while (k < n && reader.next(chunk[k])) ++k;
    if (!header) {  // the reader knows the descriptive columns after its first record
      if (!options.comment.empty()) out << "# " << options.comment << '\n';
      std::string names = column_names(output_frame);
      if (options.sigma) names += sigma_column_names(names);
      for (const std::string& d : reader.format().description_names) {
        names += ',';
        append_text(names, d);
      }
      out << names << '\n';
      header = true;
    }
    if (k == 0) break;
    for (std::size_t i = 0; i < k; ++i) {
      if (chunk[i].known != KnownComponents::kAll) {  // NaN coordinates: nothing to transform
        throw Error(reader.name() + ":" + std::to_string(chunk[i].line) + ": point '" +
                    chunk[i].id + "' is typed " + known_components_name(chunk[i].known) +
                    ": apply transforms 3-D points only");
      }
      points.col(static_cast<Eigen::Index>(i)) = chunk[i].coords;
    }
    Eigen::Matrix3Xd mapped;
    try {
      mapped =
          apply_transform(transform, output_frame, points.leftCols(static_cast<Eigen::Index>(k)));
    } catch (const Error& e) {
      // Name the point: map the chunk's points one by one until the failing one.
      for (std::size_t i = 0; i < k; ++i) {
        try {
          apply_transform(transform, output_frame, points.col(static_cast<Eigen::Index>(i)));
        } catch (const Error& one) {
          throw Error(input + ":" + std::to_string(chunk[i].line) + ": point '" + chunk[i].id +
                      "': " + one.what());
        }
      }
      throw;
    }
    std::vector<Eigen::Matrix3d> covariances;
    if (options.sigma) {
      covariances = apply_covariance(transform, output_frame,
                                     points.leftCols(static_cast<Eigen::Index>(k)), mapped);
    }
    text.clear();
    for (std::size_t i = 0; i < k; ++i) {
      const auto c = mapped.col(static_cast<Eigen::Index>(i));
      append_text(text, chunk[i].id);
      for (int a = 0; a < 3; ++a) {
        text += ',';
        append_number(text, c(a), angular && a < 2 ? angle_decimals : length_decimals);
      }
      if (options.sigma) append_sigmas(text, covariances[i], length_decimals);
      for (const std::string& d : chunk[i].descriptions) {
        text += ',';
        append_text(text, d);
      }
      text += '\n';
    }
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (utm) {
      // The zone check on the chunk's extreme eastings and northings (the geodetic conversion of
      // every point would double the cost; the extremes are where a wrong zone shows).
      Eigen::Index lo = 0, hi = 0, south = 0, north = 0;
      mapped.row(0).minCoeff(&lo);
      mapped.row(0).maxCoeff(&hi);
      mapped.row(1).minCoeff(&south);
      mapped.row(1).maxCoeff(&north);
      for (Eigen::Index i : {lo, hi, south, north}) {
        try {
          const Eigen::Vector3d g = from_ecef(Frame::geodetic(output_frame.ellipsoid),
                                              to_ecef(output_frame, mapped.col(i)));
          zone.add(chunk[static_cast<std::size_t>(i)].id, g(0), g(1));
        } catch (const Error&) {  // mapped above, so convertible; never stop a run for a hint
        }
      }
    }
    result.points += static_cast<std::int64_t>(k);
    if (k < n) break;
  }
  if (const auto w = zone.warning("the output")) result.warnings.push_back(*w);
  return result;
}

}  // namespace georient
