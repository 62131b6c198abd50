find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per library module: georient_add_test(NAME SOURCE...)
function(georient_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE georient georient_warnings GTest::gmock GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

georient_add_test(transform_test transform_test.cpp)
georient_add_test(moments_test moments_test.cpp)
georient_add_test(closed_form_test closed_form_test.cpp)
