add_executable(bench_nn bench_nn.cc)
target_link_libraries(bench_nn PRIVATE fdb::nn benchmark::benchmark)
