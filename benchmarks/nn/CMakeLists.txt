add_executable(bench_nn bench_nn.cc)
target_link_libraries(bench_nn PRIVATE fdb::nn benchmark::benchmark)
add_executable(bench_layers bench_layers.cc)
target_link_libraries(bench_layers PRIVATE fdb::nn benchmark::benchmark)
