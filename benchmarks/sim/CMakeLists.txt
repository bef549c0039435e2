add_executable(bench_sim bench_sim.cc)
target_link_libraries(bench_sim PRIVATE fdb::bench benchmark::benchmark)
target_compile_definitions(bench_sim PRIVATE FDB_SOURCE_ASSETS_DIR="${FDB_SOURCE_ASSETS}")
