add_executable(bench_detector bench_detector.cc)
target_link_libraries(bench_detector PRIVATE fdb::detector benchmark::benchmark)
