# `solve` holds a few hundred bytes per point (issue 13 item 7): 250 000 points under
# `ulimit -v 180000` (kB of address space, binary and libraries included). Measured on AMD EPYC,
# Release: the columnar pipeline (solve_pipeline.hpp) needs 110-120 MB, the code before it
# (two CoordinateFile objects and a Matched copy, ~690 bytes per point) 250-260 MB and fails
# with std::bad_alloc. With --refine (a Ceres problem of 250 000 residual blocks) under
# `ulimit -v 350000`: now 250-300 MB, before 400-450 MB (the reading above, a heap-allocated
# functor of three 3x3 matrices per block, the whole sparse Jacobian for the column norms).
# Not under sanitizers: ASan reserves terabytes of address space.
if(NOT GEORIENT_SANITIZE)
  add_test(NAME cli.solve_memory_250k
    COMMAND ${GEORIENT_BASH} ${_src}/solve_memory.sh ${_bin} ${_work}/solve_memory 180000)
  set_tests_properties(cli.solve_memory_250k PROPERTIES LABELS cli TIMEOUT 120
    FIXTURES_REQUIRED cli_inputs)
  add_test(NAME cli.solve_memory_250k_refine
    COMMAND ${GEORIENT_BASH} ${_src}/solve_memory.sh ${_bin} ${_work}/solve_memory_refine 350000
      --refine)
  set_tests_properties(cli.solve_memory_250k_refine PROPERTIES LABELS cli TIMEOUT 180
    FIXTURES_REQUIRED cli_inputs)
endif()
