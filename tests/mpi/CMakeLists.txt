# The MPI pipeline (issue 20; scripts/mpi_check.sh, docs/cluster.md) at CI size. Skipped (exit 77)
# without mpirun or without MPI in the build. Both use the tiny paper run that the Paper.Tiny test
# keeps (the paper_tiny fixture, tests/bench/CMakeLists.txt), so they start after it.
fdb_timeout(mpi_timeout 900)
# mpi.paper: the tiny paper preset on 2 ranks (a failing item first, then the resumed run)
# against that one-process run: every dataset array, score export, table and figure.
add_test(NAME mpi.paper COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/mpi_check.sh --build ${PROJECT_BINARY_DIR}
         --paper-against ${PROJECT_BINARY_DIR}/paper_tiny)
set_tests_properties(mpi.paper PROPERTIES TIMEOUT ${mpi_timeout} SKIP_RETURN_CODE 77 FIXTURES_REQUIRED paper_tiny COST 90000)
# mpi.small: the collect and closed-loop commands on 2 ranks against one process, byte for byte;
# the closed loop's detector is fitted on that run's libero10-openvla-bc dataset
add_test(NAME mpi.small COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/mpi_check.sh --build ${PROJECT_BINARY_DIR}
         --train-data ${PROJECT_BINARY_DIR}/paper_tiny/run/data/libero10-openvla-bc)
set_tests_properties(mpi.small PROPERTIES TIMEOUT ${mpi_timeout} SKIP_RETURN_CODE 77 FIXTURES_REQUIRED paper_tiny COST 80000)
