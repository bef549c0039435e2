# bench_replay: loading a paper-scale real-rollout dataset (FDB_REPLAY_BENCH_SHAPE for smaller)
add_executable(bench_replay bench_replay.cc)
target_link_libraries(bench_replay PRIVATE fdb::replay benchmark::benchmark)
