# the figure tests decode the PNGs they wrote with OpenCV
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(HDF5 REQUIRED COMPONENTS C)
add_executable(bench_test cluster_test.cc collect_test.cc closed_loop_test.cc demos_test.cc latent_test.cc learned_standins_test.cc learned_rollout_test.cc shard_test.cc plan_test.cc export_hdf5_test.cc cli_test.cc sweep_test.cc standin_test.cc
  table_test.cc plot_test.cc report_test.cc protocol_test.cc paper_test.cc)
target_link_libraries(bench_test PRIVATE fdb::bench GTest::gtest_main GTest::gmock ${OpenCV_LIBS} HDF5::HDF5)
fdb_test_pch(bench_test)
target_include_directories(bench_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(bench_test PRIVATE FDBENCH_BINARY="$<TARGET_FILE:fdbench>"
  FDB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(bench_test fdbench)
fdb_timeout(bench_timeout 1800)
gtest_discover_tests(bench_test DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "FDB_ASSETS=${FDB_SOURCE_ASSETS}" TIMEOUT ${bench_timeout})
# The tiny paper run keeps its folder for mpi.paper (tests/mpi: the same preset on 2 MPI ranks
# against it, byte for byte) and starts first, since mpi.paper waits for it. Its name exists
# only once the tests are discovered, so the properties are set by a file ctest reads after
# the discovered tests' own.
set(paper_tiny "Paper.TinyPresetWritesEveryTableFigureAndACheckedReport")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/paper_tiny_fixture.cmake
  "set_tests_properties(${paper_tiny} PROPERTIES FIXTURES_SETUP paper_tiny COST 100000 TIMEOUT ${bench_timeout}\n"
  "  ENVIRONMENT \"FDB_ASSETS=${FDB_SOURCE_ASSETS};FDB_KEEP_PAPER_TINY=${PROJECT_BINARY_DIR}/paper_tiny\")\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/paper_tiny_fixture.cmake)
