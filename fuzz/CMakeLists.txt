# Fuzz harnesses for the file readers (docs/HARDENING.md):
#   coordinate_file  read_coordinates() for every frame kind (coordinate_file.hpp)
#   transform_file   parse_transform_file() and its write/read round trip (transform_file.hpp)
#   point_cloud      read_point_cloud_xyz() and transform_point_cloud() (point_cloud.hpp)
# Each harness is built twice:
#   - with GEORIENT_BUILD_TESTS: fuzz_<name>_replay, the harness with replay_main.cpp, built with
#     the normal compiler and registered as CTest test fuzz.<name>.replay (label `fuzz`), which
#     feeds every file of corpus/<name>/ (seeds and past reproducers) to the harness;
#   - with GEORIENT_BUILD_FUZZERS (clang only): fuzz_<name>, a libFuzzer binary. Configure the
#     library with -DGEORIENT_SANITIZE=fuzzer-no-link,address,undefined so it is instrumented
#     too; scripts/fuzz.sh does all this.
set(_georient_fuzz_harnesses coordinate_file transform_file point_cloud)
# Each harness links only the module it tests, so a fuzz build compiles a fraction of the library.
set(_georient_fuzz_lib_coordinate_file georient_geodesy)
set(_georient_fuzz_lib_transform_file georient_io)
set(_georient_fuzz_lib_point_cloud georient_io)

if(GEORIENT_BUILD_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GEORIENT_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

# libFuzzer needs coverage feedback from the code under test: instrument the fuzzed modules (and
# core, which both use) with -fsanitize=fuzzer-no-link, and only them, so that a tree which also
# builds the test suite (scripts/sanitize.sh with GEORIENT_SANITIZE_FUZZERS=1) does not pay the
# ~40% extra compile time of the coverage hooks on every file; in the test programs the hooks are
# the sanitizer runtime's no-op defaults. (scripts/fuzz.sh's own tree instruments everything via
# GEORIENT_SANITIZE, which makes this redundant there.)
if(GEORIENT_BUILD_FUZZERS)
  foreach(_m georient_core georient_geodesy georient_io)
    target_compile_options(${_m} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()

foreach(_h IN LISTS _georient_fuzz_harnesses)
  if(GEORIENT_BUILD_FUZZERS)
    add_executable(fuzz_${_h} ${_h}_fuzzer.cpp)
    target_link_libraries(fuzz_${_h} PRIVATE ${_georient_fuzz_lib_${_h}} georient_warnings)
    target_compile_options(fuzz_${_h} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${_h} PRIVATE -fsanitize=fuzzer)
  endif()
  if(GEORIENT_BUILD_TESTS)
    add_executable(fuzz_${_h}_replay ${_h}_fuzzer.cpp replay_main.cpp)
    target_link_libraries(fuzz_${_h}_replay PRIVATE ${_georient_fuzz_lib_${_h}} georient_warnings)
    add_test(NAME fuzz.${_h}.replay
      COMMAND fuzz_${_h}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_h})
    set_tests_properties(fuzz.${_h}.replay PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
endforeach()
