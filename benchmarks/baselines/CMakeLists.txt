add_executable(bench_baselines bench_baselines.cc)
target_link_libraries(bench_baselines PRIVATE fdb::baselines benchmark::benchmark)
