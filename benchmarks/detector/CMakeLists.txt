add_executable(bench_detector bench_detector.cc)
target_link_libraries(bench_detector PRIVATE fdb::detector benchmark::benchmark)

# the Monitor soak (issue 21; docs/reliability.md): run by hand, not by ctest (10 million steps)
add_executable(monitor_soak monitor_soak.cc)
target_link_libraries(monitor_soak PRIVATE fdb::detector)
