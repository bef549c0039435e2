add_executable(bench_policies bench_policies.cc)
target_link_libraries(bench_policies PRIVATE fdb::learned benchmark::benchmark)
