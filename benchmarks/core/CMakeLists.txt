add_executable(bench_core bench_core.cc)
target_link_libraries(bench_core PRIVATE fdb::core benchmark::benchmark_main)
