# Benchmarks and the experiments of the two reference papers. These are programs run by command
# (see docs/EXPERIMENTS.md and docs/PERFORMANCE.md), not unit tests; only a tiny smoke run of each
# experiment is registered with CTest, under the label `smoke`.
find_package(benchmark REQUIRED)

add_executable(closed_form_bench closed_form_bench.cpp)
target_link_libraries(closed_form_bench PRIVATE georient_core georient_warnings benchmark::benchmark)

add_executable(lorusso_accuracy lorusso_accuracy.cpp)
target_link_libraries(lorusso_accuracy PRIVATE georient_core georient_warnings)

add_executable(lorusso_stability lorusso_stability.cpp)
target_link_libraries(lorusso_stability PRIVATE georient_core georient_warnings)

add_executable(makovetskii_icp makovetskii_icp.cpp)
target_link_libraries(makovetskii_icp PRIVATE georient_icp georient_warnings)

if(GEORIENT_BUILD_TESTS)
  add_test(NAME smoke_lorusso_accuracy
    COMMAND lorusso_accuracy --trials 3 --sizes 4,100 --sigmas 0,1e-2)
  add_test(NAME smoke_lorusso_stability
    COMMAND lorusso_stability --trials 2 --sizes 10 --sigmas 0 --max-log-ratio 4)
  set_tests_properties(smoke_lorusso_accuracy smoke_lorusso_stability PROPERTIES
    LABELS smoke TIMEOUT 10 PASS_REGULAR_EXPRESSION "arun_svd")
  # The Stanford clouds are not in the repository; the ICP smoke run needs their path.
  set(GEORIENT_REFERENCE_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory holding stanford/bunny.xyz (reference data, not in the repository)")
  if(EXISTS "${GEORIENT_REFERENCE_DATA}/stanford/bunny.xyz")
    add_test(NAME smoke_makovetskii_icp
      COMMAND makovetskii_icp --clouds "${GEORIENT_REFERENCE_DATA}/stanford/bunny.xyz"
              --trials 2 --angles 0,30 --points 256)
    set_tests_properties(smoke_makovetskii_icp PROPERTIES
      LABELS smoke TIMEOUT 10 PASS_REGULAR_EXPRESSION "bunny,30,PtP_pr")
  endif()
endif()

# Batch throughput (docs/BATCH.md): 10,000 generated jobs of 20 points at 1 and 2 threads.
add_executable(batch_bench batch_bench.cpp)
target_link_libraries(batch_bench PRIVATE georient_batch georient_warnings)
