// georient: the one exception type for caller errors.
//
// Two kinds of failure are kept apart throughout the library:
//  - a caller bug (mismatched array sizes, a negative weight, an unknown option value) throws
//    georient::Error;
//  - data that cannot determine a transform (collinear points, too few points, NaN coordinates)
//    is a normal result carrying a georient::Status and a human-readable reason.
// Input/output code (file readers) also throws georient::Error, with the file name, line number
// and the cause in the message, because for a file the caller cannot check beforehand.
// Layer: core (target georient_core, sources in lib/src/core/; docs/ARCHITECTURE.md).
#pragma once

#include <stdexcept>
#include <string>

namespace georient {

/// Thrown for caller errors and for unreadable or malformed input files.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A request that does not fit its input, e.g. a check point id that is not in both files: the
/// data is fine, the request is wrong. The command line reports it as a usage error (exit 2).
class RequestError : public Error {
 public:
  using Error::Error;
};

}  // namespace georient
