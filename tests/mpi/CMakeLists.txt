# The MPI pipeline (issue 20; scripts/mpi_check.sh, docs/cluster.md) at CI size. Skipped (exit 77)
# without mpirun or without MPI in the build.
# mpi.small: a collection, an eval and a closed loop on 2 ranks against one process, byte for
# byte (the failing item is mpi.paper's).
add_test(NAME mpi.small COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/mpi_check.sh --build ${PROJECT_BINARY_DIR})
fdb_timeout(mpi_timeout 900)
# COST: it starts beside Paper.Tiny, not after mpi.paper at the end of the run
set_tests_properties(mpi.small PROPERTIES TIMEOUT ${mpi_timeout} SKIP_RETURN_CODE 77 COST 80000)
# mpi.paper: the tiny paper preset on 2 ranks (a failing item first, then the resumed run)
# against the one-process run that the Paper.Tiny test keeps (the paper_tiny fixture,
# tests/bench/CMakeLists.txt): every dataset array, score export, table and figure.
if(FDB_BUILD_TESTS)
  add_test(NAME mpi.paper COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/mpi_check.sh --build ${PROJECT_BINARY_DIR}
           --paper-against ${PROJECT_BINARY_DIR}/paper_tiny)
  set_tests_properties(mpi.paper PROPERTIES TIMEOUT ${mpi_timeout} SKIP_RETURN_CODE 77 FIXTURES_REQUIRED paper_tiny COST 90000)
endif()
