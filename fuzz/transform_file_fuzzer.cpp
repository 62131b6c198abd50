// Fuzz harness: the transform-file reader (transform_file.hpp, parse_transform_file).
//
// The whole input is the JSON text. On success the documented round trip is checked: the file is
// written back (transform_file_to_json must accept whatever parse_transform_file accepted) and
// read again, and every number must come back with the same value (the header promises bit for
// bit; -0.0 is the one known exception, see same_values); fit_from_source() must be finite.
#include <string>
#include <string_view>

#include "fuzz_common.hpp"
#include "georient/error.hpp"
#include "georient/transform_file.hpp"

namespace {

// Value equality of two Eigen objects of the same shape. Not bit-wise: the writer prints -0.0 as
// "-0", which JSON readers take for the integer 0, so -0.0 comes back as +0.0 (a known,
// numerically harmless difference, reported; see docs/HARDENING.md). All values are finite here.
template <typename A, typename B>
bool same_values(const A& a, const B& b) {
  return (a.array() == b.array()).all();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using georient::fuzz::fuzz_invariant;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  georient::TransformFile file;
  try {
    file = georient::parse_transform_file(text, "fuzz.json");
  } catch (const georient::Error&) {
    return 0;  // Malformed input: the expected outcome.
  }
  const georient::AffineTransform fit = file.fit_from_source();
  fuzz_invariant(fit.linear.allFinite() && fit.translation.allFinite(),
                 "fit_from_source() of an accepted file is not finite");
  std::string json;
  try {
    json = georient::transform_file_to_json(file);
  } catch (const georient::Error& e) {
    std::fprintf(stderr, "transform_file_to_json: %s\n", e.what());
    fuzz_invariant(false, "an accepted transform file cannot be written back");
  }
  georient::TransformFile again;
  try {
    again = georient::parse_transform_file(json, "roundtrip.json");
  } catch (const georient::Error& e) {
    std::fprintf(stderr, "re-reading the written file: %s\n", e.what());
    fuzz_invariant(false, "a written transform file cannot be read back");
  }
  // On a failed comparison below, the two serialisations show which value changed.
  const auto explain = [&](bool ok, const char* what) {
    if (!ok) {
      std::fprintf(stderr, "written:\n%s\nre-read and written again:\n%s\n", json.c_str(),
                   georient::transform_file_to_json(again).c_str());
    }
    fuzz_invariant(ok, what);
  };
  explain(again.type == file.type && again.reflection == file.reflection &&
              again.source_frame == file.source_frame && again.target_frame == file.target_frame &&
              again.effective_fit_frame() == file.effective_fit_frame() &&
              again.fit_origin.has_value() == file.fit_origin.has_value(),
          "round trip changed a field");
  if (file.type == georient::TransformType::kAffine) {
    explain(same_values(again.affine.linear, file.affine.linear) &&
                same_values(again.affine.translation, file.affine.translation),
            "round trip changed the affine map");
  } else {
    const double s0 = file.similarity.scale, s1 = again.similarity.scale;
    explain(s0 == s1, "round trip changed the scale");
    explain(same_values(again.similarity.rotation, file.similarity.rotation) &&
                same_values(again.similarity.translation, file.similarity.translation),
            "round trip changed the rotation or translation");
  }
  if (file.fit_origin) {
    explain(same_values(*again.fit_origin, *file.fit_origin), "round trip changed fit_origin");
  }
  return 0;
}
