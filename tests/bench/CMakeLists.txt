add_executable(bench_test collect_test.cc cli_test.cc sweep_test.cc standin_test.cc)
target_link_libraries(bench_test PRIVATE fdb::bench GTest::gtest_main GTest::gmock)
target_compile_definitions(bench_test PRIVATE FDBENCH_BINARY="$<TARGET_FILE:fdbench>")
add_dependencies(bench_test fdbench)
gtest_discover_tests(bench_test DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "FDB_ASSETS=${FDB_SOURCE_ASSETS}" TIMEOUT 600)
