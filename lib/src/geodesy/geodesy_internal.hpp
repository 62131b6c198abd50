// Shared by the geodesy sources (geodesy.cpp: conversions; frame_text.cpp: frames as text).
#pragma once

#include <cmath>
#include <string>

#include "text/text.hpp"

namespace georient::geodesy_internal {

inline std::string fmt_num(double v) {
  // Shortest representation that reads back to the same double (std::to_chars guarantees it);
  // fixed notation for readable metres (1000000, not 1e+06) unless the value is extreme.
  const bool fixed = std::isfinite(v) && (v == 0.0 || (std::abs(v) < 1e16 && std::abs(v) > 1e-6));
  return fixed ? text::shortest_fixed(v) : text::shortest(v);
}

}  // namespace georient::geodesy_internal
