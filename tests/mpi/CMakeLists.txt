# The MPI pipeline (issue 20; scripts/mpi_check.sh, docs/cluster.md) at CI size: a collection
# and an eval on 2 ranks against one process, byte for byte, and a failing item on a rank. Skipped
# (exit 77) without mpirun or without MPI in the build.
add_test(NAME mpi.small COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/mpi_check.sh --build ${PROJECT_BINARY_DIR})
set_tests_properties(mpi.small PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
