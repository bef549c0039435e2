add_executable(bench_baselines bench_baselines.cc)
target_link_libraries(bench_baselines PRIVATE fdb::baselines benchmark::benchmark)
add_executable(knn_index_eval knn_index_eval.cc)
target_link_libraries(knn_index_eval PRIVATE fdb::baselines)
