// georient fuzz harnesses: what every harness shares.
//
// Contract under test: a reader either returns a result or throws georient::Error (a malformed
// input is the expected outcome); it never crashes, hangs, leaks, triggers undefined behaviour, or
// throws anything else. So each harness catches georient::Error only: any other exception escapes
// LLVMFuzzerTestOneInput and libFuzzer (or replay_main.cpp) reports it as a crash with the input.
// An invariant the harness checks itself (a round trip, a point count) fails through
// fuzz_invariant(), which prints the cause and aborts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace georient::fuzz {

/// Aborts with `what` when `ok` is false (libFuzzer then saves the input as a crash).
inline void fuzz_invariant(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "georient fuzz invariant violated: %s\n", what);
    std::abort();
  }
}

}  // namespace georient::fuzz
