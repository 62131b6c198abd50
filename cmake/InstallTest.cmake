# CTest script (label `install`): installs the build tree into a prefix inside the build
# directory, builds examples/consumer against it with find_package(georient CONFIG), runs it, and
# checks that georient.pc resolves and links (when pkg-config is available).
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DCXX=... [-DPKG_CONFIG=...]
#         -P cmake/InstallTest.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR CXX)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "InstallTest.cmake: -D${var}= is required")
  endif()
endforeach()

function(run_checked what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix "${WORK_DIR}/prefix")
file(REMOVE_RECURSE "${WORK_DIR}")
run_checked("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")

# What the package must contain. LIBDIR is lib for a non-/usr prefix (GNUInstallDirs).
foreach(f lib/cmake/georient/georientConfig.cmake lib/cmake/georient/georientConfigVersion.cmake
          lib/cmake/georient/georientTargets.cmake lib/pkgconfig/georient.pc
          include/georient/version.hpp include/georient/transform.hpp include/georient/batch.hpp
          include/georient/workflow.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()

# The consumer, configured against the prefix only.
run_checked("configuring the consumer" ${CMAKE_COMMAND} -S "${SOURCE_DIR}/examples/consumer"
  -B "${WORK_DIR}/consumer" -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_COMPILER=${CXX}"
  "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
run_checked("building the consumer" ${CMAKE_COMMAND} --build "${WORK_DIR}/consumer")
run_checked("running the consumer" "${WORK_DIR}/consumer/georient_consumer")
message(STATUS "consumer output:\n${run_output}")
if(NOT run_output MATCHES "recovered the known transform")
  message(FATAL_ERROR "the consumer did not recover its transform:\n${run_output}")
endif()

# A version the package does not satisfy (SameMajorVersion) must be refused.
file(WRITE "${WORK_DIR}/badversion/CMakeLists.txt"
  "cmake_minimum_required(VERSION 3.16)\nproject(v LANGUAGES CXX)\n"
  "find_package(georient 1.0 CONFIG REQUIRED)\n")
execute_process(COMMAND ${CMAKE_COMMAND} -S "${WORK_DIR}/badversion" -B "${WORK_DIR}/badversion/b"
  "-DCMAKE_PREFIX_PATH=${prefix}" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(rc EQUAL 0)
  message(FATAL_ERROR "find_package(georient 1.0) accepted version 0.x")
endif()

# pkg-config: the file resolves, and a program built from its flags alone links and runs.
if(PKG_CONFIG)
  set(ENV{PKG_CONFIG_PATH} "${prefix}/lib/pkgconfig")
  run_checked("pkg-config --cflags --libs georient" ${PKG_CONFIG} --cflags --libs georient)
  string(STRIP "${run_output}" flags)
  message(STATUS "pkg-config: ${flags}")
  separate_arguments(flags UNIX_COMMAND "${flags}")
  run_checked("building with the pkg-config flags" ${CXX} -std=c++17 -O1
    "${SOURCE_DIR}/examples/consumer/pkgconfig_main.cpp" -o "${WORK_DIR}/pkgconfig_consumer"
    ${flags})
  run_checked("running the pkg-config consumer" "${WORK_DIR}/pkgconfig_consumer")
  message(STATUS "${run_output}")
  if(NOT run_output MATCHES "via pkg-config: shard 2/3, status ok")
    message(FATAL_ERROR "unexpected pkg-config consumer output:\n${run_output}")
  endif()
else()
  message(STATUS "pkg-config not found: georient.pc not checked")
endif()
