find_package(GTest REQUIRED)
include(GoogleTest)

# The headers every test parses (GoogleTest, GMock, Eigen, the standard library) are compiled once
# into georient_test_pch and reused by all tests (GEORIENT_PCH, top CMakeLists.txt): the reusing
# targets must get the same compile flags, so the PCH target links exactly what a test links.
if(GEORIENT_PCH)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/georient_test_pch.cpp "// precompiled headers only\n")
  add_library(georient_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/georient_test_pch.cpp)
  target_link_libraries(georient_test_pch PRIVATE georient georient_warnings GTest::gmock
    GTest::gtest_main)
  target_precompile_headers(georient_test_pch PRIVATE <gmock/gmock.h> <gtest/gtest.h>
    <Eigen/Dense> <algorithm> <cmath> <cstdio> <filesystem> <fstream> <random> <sstream>
    <string> <vector>)
endif()

# All unit tests link into ONE program, georient_unit_tests: each module's sources compile as an
# object library named after the module (georient_add_test(NAME SOURCE...); per-module compile
# definitions and link libraries go on NAME), and the program links them all. One link instead of
# one per module: a sanitized link with Ceres, PROJ and GeographicLib takes ~2 s, and CI builds
# twice. Suite names are unique across modules (test_suite_names), so the CTest names are
# unchanged: SUITE.TEST, run one at a time with --gtest_filter.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/georient_unit_tests.cpp
  "// main() is GoogleTest's (GTest::gtest_main); the tests are the modules' object libraries\n")
add_executable(georient_unit_tests ${CMAKE_CURRENT_BINARY_DIR}/georient_unit_tests.cpp)
target_link_libraries(georient_unit_tests PRIVATE georient georient_warnings GTest::gmock
  GTest::gtest_main)
function(georient_add_test name)
  add_library(${name} OBJECT ${ARGN})
  target_link_libraries(${name} PRIVATE georient georient_warnings GTest::gmock GTest::gtest_main)
  if(GEORIENT_PCH)
    target_precompile_headers(${name} REUSE_FROM georient_test_pch)
  endif()
  target_link_libraries(georient_unit_tests PRIVATE ${name})
endfunction()

georient_add_test(text_test text_test.cpp)
georient_add_test(transform_test transform_test.cpp)
georient_add_test(names_test names_test.cpp)
georient_add_test(moments_test moments_test.cpp)
georient_add_test(closed_form_test closed_form_test.cpp)
georient_add_test(icp_test icp_test.cpp)
georient_add_test(geodesy_test geodesy_test.cpp)
georient_add_test(crs_test crs_test.cpp)  # needs proj-bin (cs2cs, projinfo)
georient_add_test(atomic_file_test atomic_file_test.cpp)
georient_add_test(point_cloud_test point_cloud_test.cpp)
# The reference clouds beside the checkout (../shared/data; never copied into the repository).
target_compile_definitions(point_cloud_test PRIVATE
  GEORIENT_REFERENCE_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
georient_add_test(transform_file_test transform_file_test.cpp)
georient_add_test(helmert_test helmert_test.cpp)
georient_add_test(transform_matrix_test transform_matrix_test.cpp)
georient_add_test(transform_exchange_test transform_exchange_test.cpp)
georient_add_test(refine_test refine_test.cpp)
georient_add_test(workflow_test workflow_test.cpp)
target_compile_definitions(workflow_test PRIVATE GEORIENT_SAMPLE_DATA_DIR="${PROJECT_SOURCE_DIR}/sample_data")
# The stages of run_solve: a private header of the workflow layer (lib/src/workflow/).
georient_add_test(solve_pipeline_test solve_pipeline_test.cpp)
target_include_directories(solve_pipeline_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
georient_add_test(coordinate_file_test coordinate_file_test.cpp)
georient_add_test(apply_coordinates_test apply_coordinates_test.cpp)
georient_add_test(observations_test observations_test.cpp)
georient_add_test(adjustment_statistics_test adjustment_statistics_test.cpp)
georient_add_test(robust_test robust_test.cpp)
georient_add_test(parameter_constraints_test parameter_constraints_test.cpp)
georient_add_test(batch_test batch_test.cpp)
target_link_libraries(batch_test PRIVATE nlohmann_json::nlohmann_json)
georient_add_test(camera_model_test camera_model_test.cpp)
target_link_libraries(camera_model_test PRIVATE GeographicLib::GeographicLib)
georient_add_test(qa_report_test qa_report_test.cpp)
georient_add_test(accuracy_test accuracy_test.cpp)
target_compile_definitions(qa_report_test PRIVATE GEORIENT_SAMPLE_DATA_DIR="${PROJECT_SOURCE_DIR}/sample_data")
target_link_libraries(qa_report_test PRIVATE nlohmann_json::nlohmann_json)
gtest_discover_tests(georient_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
# The installed package: install into a prefix in the build tree, build examples/consumer
# against it, run it; check georient.pc (cmake/InstallTest.cmake).
find_program(GEORIENT_PKG_CONFIG pkg-config)
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_test -DCXX=${CMAKE_CXX_COMPILER}
          -DPKG_CONFIG=${GEORIENT_PKG_CONFIG} -P ${PROJECT_SOURCE_DIR}/cmake/InstallTest.cmake)
set_tests_properties(install_consumer PROPERTIES LABELS install TIMEOUT 900 RUN_SERIAL ON)
# `georient batch` end to end on sample_data/: three control frames of the same block, and a
# manifest with a missing file (exit code 1, the other jobs still done).
if(TARGET georient_cli)
  set(_batch_dir ${CMAKE_CURRENT_BINARY_DIR}/batch_cli)
  file(WRITE ${_batch_dir}/sample.csv
    "id,model,control,control_frame,check\n"
    "geodetic,${PROJECT_SOURCE_DIR}/sample_data/model.csv,${PROJECT_SOURCE_DIR}/sample_data/control_geodetic.csv,geodetic,CP1;CP2;CP3\n"
    "utm,${PROJECT_SOURCE_DIR}/sample_data/model.csv,${PROJECT_SOURCE_DIR}/sample_data/control_utm32n.csv,utm:32N,CP1;CP2;CP3\n"
    "ecef,${PROJECT_SOURCE_DIR}/sample_data/model.csv,${PROJECT_SOURCE_DIR}/sample_data/control_ecef.csv,ecef,CP1;CP2;CP3\n")
  file(WRITE ${_batch_dir}/missing.csv
    "id,model,control\n"
    "gone,${PROJECT_SOURCE_DIR}/sample_data/model.csv,no_such_control.csv\n"
    "fine,${PROJECT_SOURCE_DIR}/sample_data/model.csv,${PROJECT_SOURCE_DIR}/sample_data/model.csv\n")
  file(WRITE ${_batch_dir}/bad_manifest.csv "id,model,control\nx,m.csv\n")
  add_test(NAME batch_cli_sample COMMAND georient_cli batch ${_batch_dir}/sample.csv --jobs 2)
  set_tests_properties(batch_cli_sample PROPERTIES LABELS app
    PASS_REGULAR_EXPRESSION "3 jobs: 3 solved, 0 undetermined, 0 error")
  file(WRITE ${_batch_dir}/line.csv "id,x,y,z\na,0,0,0\nb,1,1,1\nc,2,2,2\nd,3,3,3\n")
  file(WRITE ${_batch_dir}/undetermined.csv
    "id,model,control\n"
    "line,line.csv,line.csv\n"
    "fine,${PROJECT_SOURCE_DIR}/sample_data/model.csv,${PROJECT_SOURCE_DIR}/sample_data/model.csv\n")
  # Exit codes: 1 when any job had bad input, else 3 when any was undetermined.
  add_test(NAME batch_cli_missing_file_exit_1
    COMMAND sh -c "\"$<TARGET_FILE:georient_cli>\" batch --quiet ${_batch_dir}/missing.csv; test $? -eq 1")
  add_test(NAME batch_cli_undetermined_exit_3
    COMMAND sh -c "\"$<TARGET_FILE:georient_cli>\" batch --quiet ${_batch_dir}/undetermined.csv; test $? -eq 3")
  set_tests_properties(batch_cli_missing_file_exit_1 batch_cli_undetermined_exit_3 PROPERTIES
    LABELS app)
  add_test(NAME batch_cli_missing_file_reported
    COMMAND georient_cli batch ${_batch_dir}/missing.csv --summary ${_batch_dir}/missing-reported)
  set_tests_properties(batch_cli_missing_file_reported PROPERTIES LABELS app
    PASS_REGULAR_EXPRESSION "gone error: .*no_such_control.csv")
  # These three write the same reports (out/fine): a batch run locks them, so a concurrent second
  # run would be refused (exit 2, docs/BATCH.md); ctest -j must not run them at the same time.
  set_tests_properties(batch_cli_missing_file_exit_1 batch_cli_undetermined_exit_3
    batch_cli_missing_file_reported PROPERTIES RESOURCE_LOCK batch_cli_out)
  add_test(NAME batch_cli_bad_manifest COMMAND georient_cli batch ${_batch_dir}/bad_manifest.csv)
  set_tests_properties(batch_cli_bad_manifest PROPERTIES LABELS app
    PASS_REGULAR_EXPRESSION "bad_manifest.csv:2: 2 fields, but the header on line 1 has 3")
endif()
add_subdirectory(cli)

# Suites are named after their module (tests/suite_names.sh).
find_program(GEORIENT_BASH bash REQUIRED)
add_test(NAME test_suite_names COMMAND ${GEORIENT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/suite_names.sh
  ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(test_suite_names PROPERTIES LABELS unit)
