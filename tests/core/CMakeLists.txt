add_executable(core_test
  dataset_test.cc
  episode_test.cc
  npy_test.cc
  progress_test.cc
  random_test.cc
  thread_pool_test.cc
)
target_link_libraries(core_test PRIVATE fdb::core GTest::gtest GTest::gmock GTest::gtest_main)
fdb_test_pch(core_test PLAIN)
gtest_discover_tests(core_test TEST_PREFIX "core." DISCOVERY_TIMEOUT 60)
# the docs test runs the numpy snippet of docs/rollout-format.md
target_compile_definitions(core_test PRIVATE FDB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
